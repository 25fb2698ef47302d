// gl_test.h: what the render tests share: a logger whose output a test can read, and a fixture
// that gives each test its own EGL context (current on the test's thread).
#pragma once

#include "dextwin/render/egl_context.h"

#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/ostream_sink.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

namespace dextwin::render::test {

// A logger that writes into a string (every level), so tests can check what was logged.
class CapturedLog {
 public:
  CapturedLog()
      : stream_(std::make_shared<std::ostringstream>()),
        logger_(std::make_shared<spdlog::logger>(
            "render-test", std::make_shared<spdlog::sinks::ostream_sink_mt>(*stream_))) {
    logger_->set_level(spdlog::level::trace);
    logger_->set_pattern("[%l] %v");
  }
  const std::shared_ptr<spdlog::logger>& logger() const { return logger_; }
  std::string text() const {
    logger_->flush();
    return stream_->str();
  }
  bool contains(const std::string& s) const { return text().find(s) != std::string::npos; }

 private:
  std::shared_ptr<std::ostringstream> stream_;
  std::shared_ptr<spdlog::logger> logger_;
};

// EglContext::create, then keepGlDriversLoaded() (driver_pin.h, which says why): how every render
// test makes a context.
Result<EglContext> createContext(const ContextOptions& options, const CapturedLog& log);

// A vertex shader drawing one triangle that covers the whole target (glDrawArrays(GL_TRIANGLES,
// 0, 3) with any vertex array bound).
inline constexpr const char* kFullScreenTriangleVertex = R"(#version 430 core
const vec2 corners[3] = vec2[3](vec2(-1.0, -1.0), vec2(3.0, -1.0), vec2(-1.0, 3.0));
void main() { gl_Position = vec4(corners[gl_VertexID], 0.0, 1.0); }
)";

// "#version 430 core" and the built-in copies of the named library files (shaders/*.glsl), their
// includes expanded by ShaderLibrary, for a test's own fragment shader to follow. A file that
// does not expand is a test failure (and left out).
std::string builtinLibrarySource(std::initializer_list<const char*> names);

// Each test gets a fresh context on the automatically chosen device.
class GlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<EglContext> made = createContext({}, log_);
    ASSERT_TRUE(made.ok()) << made.error().message << "\nlog:\n" << log_.text();
    context_.emplace(std::move(made).value());
  }
  void TearDown() override { context_.reset(); }

  const EglContext& context() const { return *context_; }
  const CapturedLog& log() const { return log_; }

 private:
  CapturedLog log_;
  std::optional<EglContext> context_;
};

}  // namespace dextwin::render::test
