#include "gl_test.h"

#include "dextwin/render/driver_pin.h"
#include "dextwin/render/shader_library.h"

#include <string>

namespace dextwin::render::test {

std::string builtinLibrarySource(std::initializer_list<const char*> names) {
  const ShaderLibrary builtin({}, nullptr);
  std::string out = "#version 430 core\n";
  for (const char* n : names) {
    Result<std::string> text = builtin.expandedSource(n, {});
    EXPECT_TRUE(text.ok()) << n << ": " << (text.ok() ? "" : text.error().message);
    if (text.ok()) out += *text;
  }
  return out;
}

Result<EglContext> createContext(const ContextOptions& options, const CapturedLog& log) {
  Result<EglContext> made = EglContext::create(options, log.logger());
  if (made.ok()) keepGlDriversLoaded();
  return made;
}

}  // namespace dextwin::render::test
