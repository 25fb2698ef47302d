#include "dextwin/render/environment_source.h"

#include <algorithm>
#include <map>
#include <system_error>

namespace dextwin::render {

std::filesystem::path blenderStudioLightsDirectory() {
  return "/usr/share/blender/datafiles/studiolights/world";
}

std::vector<std::filesystem::path> defaultEnvironmentDirectories() {
  return {blenderStudioLightsDirectory()};
}

std::vector<EnvironmentSource> installedEnvironments(
    std::span<const std::filesystem::path> directories) {
  std::map<std::string, std::filesystem::path> found;
  for (const std::filesystem::path& dir : directories) {
    std::error_code ec;
    std::filesystem::directory_iterator it(dir, ec);
    if (ec) continue;
    for (const std::filesystem::directory_entry& entry : it) {
      const std::filesystem::path& p = entry.path();
      const std::string ext = p.extension().string();
      if (ext != ".exr" && ext != ".hdr") continue;
      if (!entry.is_regular_file(ec)) continue;
      const std::string stem = p.stem().string();
      if (stem == kProceduralEnvironment) continue;  // the built-in one keeps its name
      found.emplace(stem, p);                        // the first directory's wins
    }
  }
  std::vector<EnvironmentSource> list{{std::string(kProceduralEnvironment), {}}};
  for (const auto& [name, file] : found) list.push_back({name, file});
  return list;
}

Result<EnvironmentSource> resolveEnvironment(std::string_view value,
                                             std::span<const std::filesystem::path> directories) {
  const std::string quoted = "environment \"" + std::string(value) + "\"";
  if (value.empty()) return Error{"environment: empty; give a name or an image file"};
  const std::vector<EnvironmentSource> installed = installedEnvironments(directories);
  const auto named = std::find_if(installed.begin(), installed.end(),
                                  [&](const EnvironmentSource& e) { return e.name == value; });
  if (named != installed.end()) return *named;
  if (value.find('/') != std::string_view::npos || value.find('.') != std::string_view::npos) {
    const std::filesystem::path file{std::string(value)};
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) return Error{quoted + ": no such image file"};
    return EnvironmentSource{std::string(value), file};
  }
  std::string names;
  for (const EnvironmentSource& e : installed) names += (names.empty() ? "" : ", ") + e.name;
  return Error{quoted + ": no such environment; installed: " + names +
               " (or give the path of an equirectangular .exr or .hdr)"};
}

EnvironmentSource defaultEnvironment(std::span<const std::filesystem::path> directories) {
  Result<EnvironmentSource> preferred = resolveEnvironment(kDefaultEnvironment, directories);
  if (preferred) return *preferred;
  return {std::string(kProceduralEnvironment), {}};
}

}  // namespace dextwin::render
