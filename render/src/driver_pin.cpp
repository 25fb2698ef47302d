#include "dextwin/render/driver_pin.h"

#include <dlfcn.h>
#include <link.h>

#include <string>
#include <string_view>
#include <vector>

namespace dextwin::render {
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

int keepGlDriversLoaded() {
  std::vector<std::string> paths;
  dl_iterate_phdr(collectDriver, &paths);
  int marked = 0;
  for (const std::string& path : paths) {
    // RTLD_NOLOAD | RTLD_NODELETE marks the loaded module as never unloaded; the reference
    // dlopen adds is dropped again at once.
    if (void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE)) {
      dlclose(handle);
      ++marked;
    }
  }
  return marked;
}

}  // namespace dextwin::render
