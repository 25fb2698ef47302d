// EnvironmentSource: which environment lights and is reflected by a scene — the procedural
// studio, an HDRI installed by name, or an equirectangular image file — resolved from what a
// user gives (`dextwin simulate --environment NAME|FILE`, the service's "environment"
// parameter). Plain values and file-system lookups only: nothing is fetched, no GL.
//
// Names are the stems of the *.exr and *.hdr files in the directories searched, by default
// Debian's blender-data folder of CC0 light probes from Poly Haven (city, courtyard, forest,
// interior, night, studio, sunrise, sunset; its license.txt). "procedural" is the built-in
// studio (environment_settings.h's StudioSettings), there whatever is installed.
#pragma once

#include "dextwin/render/error.h"

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dextwin::render {

inline constexpr std::string_view kProceduralEnvironment = "procedural";
// The metal views' default where it is installed (a room with windows: broad bright and dark
// areas, which is what turned and ground surfaces show best); else kProceduralEnvironment.
inline constexpr std::string_view kDefaultEnvironment = "interior";

// Debian's blender-data HDRIs: /usr/share/blender/datafiles/studiolights/world.
std::filesystem::path blenderStudioLightsDirectory();
// What SceneResourcesOptions searches unless told otherwise: blenderStudioLightsDirectory().
std::vector<std::filesystem::path> defaultEnvironmentDirectories();

struct EnvironmentSource {
  std::string name;            // kProceduralEnvironment, a file's stem, or the path as given
  std::filesystem::path file;  // empty for the procedural studio

  bool procedural() const { return file.empty(); }
  bool operator==(const EnvironmentSource&) const = default;
};

// kProceduralEnvironment first, then every *.exr and *.hdr in `directories` by stem, sorted
// (where two directories hold a stem, the first one's). Missing directories are skipped.
std::vector<EnvironmentSource> installedEnvironments(
    std::span<const std::filesystem::path> directories);

// `value`: kProceduralEnvironment, a name installedEnvironments lists, or the path of an image
// file (told apart from a name by a '/' or a '.'). Errors name the value and list the names
// ("environment \"indoor\": no such environment; installed: procedural, city, ...").
Result<EnvironmentSource> resolveEnvironment(std::string_view value,
                                             std::span<const std::filesystem::path> directories);

// kDefaultEnvironment where it is installed, else the procedural studio.
EnvironmentSource defaultEnvironment(std::span<const std::filesystem::path> directories);

}  // namespace dextwin::render
