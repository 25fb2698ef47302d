// Patch output (`dextwin simulate --patches DIR`): each analysed surface's height patch as an
// image, DIR/<patch name>.exr or .tif, and its roughness profiles as DIR/<patch name>_profiles.csv.
// Any process kind that makes a HeightPatch (and profiles) adds a sim::PatchSource.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/process/patch_source.h"
#include "dextwin/sim/topography/height_patch.h"
#include "dextwin/sim/topography/patch_export.h"
#include "dextwin/sim/topography/profile_trace.h"

#include <boost/json/array.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace dextwin::cli {

// What was written for one source.
struct PatchFiles {
  std::size_t process = 0;
  std::string patch_name;
  std::string image_path;
  sim::PatchImageFormat format = sim::PatchImageFormat::Exr;
  std::string profiles_path;  // empty when the source has no profiles
  std::size_t profile_rows = 0;
};

// The file name a patch name gives: the name with '/', '\\', control characters and
// `:*?"<>|` replaced by '_', a leading '.' too (no hidden files, no "..", no empty name:
// "patch"), at most 200 bytes; `taken` holds the names used so far, and a name used already gets
// "_2", "_3", ...
std::string patchFileStem(const std::string& patch_name, std::vector<std::string>& taken);

// The report's `patch_files`: per file its process, patch, image, format and profiles.
boost::json::array patchFilesReport(const std::vector<PatchFiles>& files);

// Creates `dir` if it is missing and writes every source's files; the first failure is an error
// naming the path.
sim::Result<std::vector<PatchFiles>> writePatchFiles(const std::vector<sim::PatchSource>& sources,
                                                     const std::string& dir,
                                                     sim::PatchImageFormat format);

}  // namespace dextwin::cli
