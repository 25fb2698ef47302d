#include "gl_test.h"

#include "dextwin/render/shader_library.h"

#include <dlfcn.h>
#include <link.h>

#include <string>
#include <string_view>
#include <vector>

namespace dextwin::render::test {
namespace {

int collectDriver(dl_phdr_info* info, std::size_t /*size*/, void* out) {
  const std::string_view path = info->dlpi_name != nullptr ? info->dlpi_name : "";
  if (path.find("/dri/") != std::string_view::npos ||
      path.find("libgallium") != std::string_view::npos) {
    static_cast<std::vector<std::string>*>(out)->emplace_back(path);
  }
  return 0;
}

}  // namespace

void pinLoadedGlDrivers() {
  std::vector<std::string> paths;
  dl_iterate_phdr(collectDriver, &paths);
  for (const std::string& path : paths) {
    // RTLD_NOLOAD | RTLD_NODELETE marks the loaded module as never unloaded; the reference
    // dlopen adds is dropped again at once.
    if (void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE)) {
      dlclose(handle);
    }
  }
}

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
  if (made.ok()) pinLoadedGlDrivers();
  return made;
}

}  // namespace dextwin::render::test
