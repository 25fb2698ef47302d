// EglContext: device enumeration and selection, versions, fallback, threads, ownership.
#include "dextwin/render/egl_context.h"

#include "gl.h"
#include "gl_object.h"
#include "gl_test.h"

#include <gtest/gtest.h>

#include <future>
#include <string>
#include <thread>

namespace dextwin::render {
namespace {

using test::CapturedLog;

Result<EglContext> make(const CapturedLog& log, const ContextOptions& options = {}) {
  return test::createContext(options, log);
}

TEST(EglContext, MakesACoreContextOfAtLeast43AndLogsTheDevice) {
  const CapturedLog log;
  Result<EglContext> context = make(log);
  ASSERT_TRUE(context.ok()) << context.error().message << "\nlog:\n" << log.text();
  const GlInfo& gl = context->gl();
  EXPECT_GE(gl.major * 10 + gl.minor, 43) << gl.version;
  EXPECT_TRUE(gl.core_profile);
  EXPECT_FALSE(gl.renderer.empty());
  EXPECT_FALSE(gl.vendor.empty());
  EXPECT_FALSE(gl.version.empty());
  EXPECT_TRUE(context->isCurrent());
  EXPECT_TRUE(context->device().matched_option);

  // What GL itself says agrees with what the context reports.
  GLint major = 0;
  GLint minor = 0;
  GLint profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_EQ(major, gl.major);
  EXPECT_EQ(minor, gl.minor);
  EXPECT_NE(profile & GL_CONTEXT_CORE_PROFILE_BIT, 0);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));

  // The log lists the devices with their extensions and DRM files, and the chosen one's GL strings.
  EXPECT_TRUE(log.contains("device(s)")) << log.text();
  if (context->device().platform == EglPlatform::Device) {
    EXPECT_TRUE(
        log.contains("EGL device " + std::to_string(context->device().index) + ": extensions: "))
        << log.text();
    EXPECT_TRUE(log.contains("DRM device file: ")) << log.text();
  }
  EXPECT_TRUE(log.contains("GL_RENDERER: " + gl.renderer)) << log.text();
  EXPECT_TRUE(log.contains("GL_VERSION: " + gl.version)) << log.text();
  EXPECT_TRUE(log.contains("EGL: using ")) << log.text();
  EXPECT_NE(context->describe().find(gl.renderer), std::string::npos) << context->describe();
}

TEST(EglContext, AskingFor46StepsDownAndSaysWhy) {
  const CapturedLog log;
  ContextOptions options;
  options.gl_major = 4;
  options.gl_minor = 6;
  Result<EglContext> context = make(log, options);
  ASSERT_TRUE(context.ok()) << context.error().message << "\nlog:\n" << log.text();
  if (context->gl().major * 10 + context->gl().minor < 46) {
    // llvmpipe (OpenGL 4.5) refuses 4.6: the log names the call and the EGL error.
    EXPECT_TRUE(log.contains("eglCreateContext(OpenGL 4.6 core) failed: EGL_")) << log.text();
  }
}

// hasGlExtension matches whole names of the current context's list: the first one listed, not
// a prefix of it, not a name no driver has.
TEST(EglContext, HasGlExtensionMatchesWholeNames) {
  const CapturedLog log;
  Result<EglContext> context = make(log, {});
  ASSERT_TRUE(context.ok()) << context.error().message;
  GLint count = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &count);
  ASSERT_GT(count, 0);
  const std::string first = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, 0));
  EXPECT_TRUE(hasGlExtension(first));
  EXPECT_FALSE(hasGlExtension(first.substr(0, first.size() - 1)));
  EXPECT_FALSE(hasGlExtension("GL_DEXTWIN_no_such_extension"));
}

TEST(EglContext, RefusesAVersionBelowTheMinimum) {
  const CapturedLog log;
  ContextOptions options;
  options.gl_major = 3;
  options.gl_minor = 3;
  Result<EglContext> context = make(log, options);
  ASSERT_FALSE(context.ok());
  EXPECT_NE(context.error().message.find("3.3"), std::string::npos) << context.error().message;
  EXPECT_NE(context.error().message.find("minimum is 4.3"), std::string::npos);
}

TEST(EglContext, SelectsADeviceByIndex) {
  const CapturedLog log;
  Result<EglContext> automatic = make(log);
  ASSERT_TRUE(automatic.ok()) << automatic.error().message;
  if (automatic->device().platform != EglPlatform::Device) GTEST_SKIP() << "no EGL device here";
  ContextOptions options;
  options.device = std::to_string(automatic->device().index);
  Result<EglContext> chosen = make(log, options);
  ASSERT_TRUE(chosen.ok()) << chosen.error().message;
  EXPECT_EQ(chosen->device().platform, EglPlatform::Device);
  EXPECT_EQ(chosen->device().index, automatic->device().index);
  EXPECT_TRUE(chosen->device().matched_option);
}

TEST(EglContext, SelectsADeviceByTheNameOfItsRenderer) {
  const CapturedLog log;
  Result<EglContext> automatic = make(log);
  ASSERT_TRUE(automatic.ok()) << automatic.error().message;
  // The renderer's first word, in other case ("LLVMPIPE" for "llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string word = automatic->gl().renderer.substr(0, automatic->gl().renderer.find(' '));
  for (char& c : word) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  ContextOptions options;
  options.device = word;
  Result<EglContext> chosen = make(log, options);
  ASSERT_TRUE(chosen.ok()) << chosen.error().message << "\nlog:\n" << log.text();
  EXPECT_TRUE(chosen->device().matched_option) << log.text();
  EXPECT_EQ(chosen->gl().renderer, automatic->gl().renderer);
}

TEST(EglContext, SelectsMesasSurfacelessPlatform) {
  const CapturedLog log;
  ContextOptions options;
  options.device = "surfaceless";
  Result<EglContext> context = make(log, options);
  ASSERT_TRUE(context.ok()) << context.error().message << "\nlog:\n" << log.text();
  if (!log.contains("EGL_MESA_platform_surfaceless")) GTEST_SKIP() << "no Mesa EGL here";
  EXPECT_EQ(context->device().platform, EglPlatform::Surfaceless);
  EXPECT_EQ(context->device().index, -1);
  EXPECT_TRUE(context->device().matched_option);
  EXPECT_STREQ(eglPlatformName(context->device().platform), "surfaceless");
  EXPECT_GE(context->gl().major * 10 + context->gl().minor, 43);
}

// Decided: a device option that matches nothing is not fatal by default. A service that must start
// gets the next device that works, and the log (a warning naming the option) and the context
// (matched_option = false, describe()) say so; require_device turns it into an Error.
TEST(EglContext, AnUnmatchedDeviceNameFallsBackAndSaysSo) {
  const CapturedLog log;
  ContextOptions options;
  options.device = "no-such-gpu-xyz";
  Result<EglContext> context = make(log, options);
  ASSERT_TRUE(context.ok()) << context.error().message << "\nlog:\n" << log.text();
  EXPECT_FALSE(context->device().matched_option);
  EXPECT_TRUE(log.contains("[warning] EGL: device option 'no-such-gpu-xyz' matches no device"))
      << log.text();
  EXPECT_NE(context->describe().find("fallback"), std::string::npos) << context->describe();
}

TEST(EglContext, AnUnmatchedIndexOrPathFallsBackAndSaysSo) {
  for (const char* device : {"97", "/dev/dri/renderD199"}) {
    const CapturedLog log;
    ContextOptions options;
    options.device = device;
    Result<EglContext> context = make(log, options);
    ASSERT_TRUE(context.ok()) << context.error().message << "\nlog:\n" << log.text();
    EXPECT_FALSE(context->device().matched_option) << device;
    EXPECT_TRUE(log.contains("[warning] EGL: device option '" + std::string(device) +
                             "' matches none of: "))
        << log.text();
  }
}

TEST(EglContext, RequireDeviceMakesAnUnmatchedOptionAnError) {
  // The name is tried against each device's GL strings, in contexts that are then destroyed: the
  // driver must stay loaded after the last of them, and a context made first pins it for the
  // process (driver_pin.h). Without one LeakSanitizer reported Mesa's unfreed caches, in a bare
  // Debian 12.
  {
    const CapturedLog log;
    ASSERT_TRUE(make(log).ok()) << log.text();
  }
  for (const char* device : {"no-such-gpu-xyz", "97", "/dev/dri/renderD199"}) {
    const CapturedLog log;
    ContextOptions options;
    options.device = device;
    options.require_device = true;
    Result<EglContext> context = make(log, options);
    ASSERT_FALSE(context.ok()) << device;
    EXPECT_NE(context.error().message.find(std::string("'") + device + "'"), std::string::npos)
        << context.error().message;
  }
}

TEST(EglContext, EglErrorNames) {
  EXPECT_EQ(eglErrorName(0x3009), "EGL_BAD_MATCH");
  EXPECT_EQ(eglErrorName(0x3001), "EGL_NOT_INITIALIZED");
  EXPECT_EQ(eglErrorName(0x322B), "EGL_BAD_DEVICE_EXT");
  EXPECT_EQ(eglErrorName(0x1234), "EGL error 0x1234");
}

TEST(EglContext, MovingLeavesTheSourceEmpty) {
  const CapturedLog log;
  Result<EglContext> made = make(log);
  ASSERT_TRUE(made.ok()) << made.error().message;
  EglContext a = std::move(made).value();
  void* const handle = a.eglContext();
  EglContext b = std::move(a);
  EXPECT_EQ(a.eglContext(), nullptr);  // NOLINT(bugprone-use-after-move): the point of the test
  EXPECT_EQ(a.eglDisplay(), nullptr);  // NOLINT(bugprone-use-after-move)
  EXPECT_FALSE(a.isCurrent());         // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(b.eglContext(), handle);
  EXPECT_TRUE(b.isCurrent());
}

// EGL has one display per device for the process: destroying one context must not end another
// on the same display.
TEST(EglContext, TwoContextsOnOneDisplayOutliveEachOther) {
  const CapturedLog log;
  Result<EglContext> first = make(log);
  ASSERT_TRUE(first.ok()) << first.error().message;
  {
    Result<EglContext> second = make(log);
    ASSERT_TRUE(second.ok()) << second.error().message;
    EXPECT_EQ(second->eglDisplay(), first->eglDisplay());
    EXPECT_TRUE(second->isCurrent());
    EXPECT_FALSE(first->isCurrent());
  }
  ASSERT_TRUE(first->makeCurrent().ok());
  Buffer buffer = Buffer::create();
  EXPECT_EQ(glIsBuffer(buffer.get()), GL_TRUE);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(EglContext, HandsOverToAnotherThread) {
  const CapturedLog log;
  Result<EglContext> context = make(log);
  ASSERT_TRUE(context.ok()) << context.error().message;
  ASSERT_TRUE(context->releaseCurrent().ok());
  EXPECT_FALSE(context->isCurrent());

  std::promise<void> current_there;
  std::promise<void> may_release;
  std::string thread_error;
  std::thread owner([&] {
    const Status made = context->makeCurrent();
    if (!made) thread_error = made.error().message;
    if (made && !context->isCurrent()) thread_error = "not current after makeCurrent";
    current_there.set_value();
    may_release.get_future().wait();
    const Status released = context->releaseCurrent();
    if (!released) thread_error += released.error().message;
  });
  current_there.get_future().wait();
  // While the other thread owns it, this one cannot make it current: EGL says EGL_BAD_ACCESS.
  const Status here = context->makeCurrent();
  may_release.set_value();
  owner.join();
  EXPECT_TRUE(thread_error.empty()) << thread_error;
  ASSERT_FALSE(here.ok());
  EXPECT_NE(here.error().message.find("EGL_BAD_ACCESS"), std::string::npos) << here.error().message;

  ASSERT_TRUE(context->makeCurrent().ok());
  EXPECT_TRUE(context->isCurrent());
}

}  // namespace
}  // namespace dextwin::render
