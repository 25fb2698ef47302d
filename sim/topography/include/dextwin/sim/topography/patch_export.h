// Patch export: height patches as one-channel 32-bit float images (OpenEXR with lossless zip
// compression, or TIFF with deflate) through OpenImageIO, and profiles as long-format CSV; with
// readers that give back exactly what was written.
//
// Images: width = cols, height = rows, scanline 0 = row 0; the channel "Y" holds offsets_um as
// they are (no conversion, no clamping). The parametrisation travels as metadata named
// "dextwin:<field>" (name, kind, u0_mm, u1_mm, v0_mm, v1_mm, nominal_radius_mm, axis_point_mm,
// axis, contour_mm, origin_mm, profile_x, profile_y, sweep_dir, units = "um"): typed EXR
// attributes (double, vector of doubles, string), or "dextwin:<field>=<value>" lines of the TIFF
// ImageDescription (TIFF keeps no custom attributes). Numbers are written exactly (shortest
// round-trip text where they are text).
//
// CSV: the header `profile,angle_rad,u_mm,height_um`, then one row a sample, profile after
// profile; the label quoted as RFC 4180 does when it holds a comma, quote or line break.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/topography/height_patch.h"
#include "dextwin/sim/topography/profile_trace.h"

#include <cstddef>
#include <string>
#include <vector>

namespace dextwin::sim {

enum class PatchImageFormat { Exr, Tiff };

// The format a path's extension names (.exr; .tif or .tiff; any case), or an error naming the
// path and the extensions accepted.
Result<PatchImageFormat> patchImageFormatOf(const std::string& path);

// The extension written for a format: ".exr" or ".tif".
const char* patchImageExtension(PatchImageFormat format);

// Writes the patch to `path` in the format its extension names. A patch without samples is
// refused; errors name the path (and give OpenImageIO's reason).
Result<PatchImageFormat> writePatchImage(const HeightPatch& patch, const std::string& path);

// Reads a patch writePatchImage wrote: the same samples bit for bit and the same metadata. A
// file without the metadata, or with more than one channel, is refused.
Result<HeightPatch> readPatchImage(const std::string& path);

// The most rows a profiles CSV may have (both ways): 5e7, about 2.5 GB of text.
inline constexpr std::size_t kMaxProfileCsvRows = 50'000'000;

// Writes the traces to `path`; returns the number of data rows. Labels must be distinct (they
// separate the profiles in the long format); a trace without samples writes no rows.
Result<std::size_t> writeProfilesCsv(const std::vector<ProfileTrace>& traces,
                                     const std::string& path);

// Reads a CSV writeProfilesCsv wrote: a trace per run of rows with one label, the heights and
// angle exact, u0_mm the first row's u_mm, and spacing_mm the spacing that reproduces every row's
// u_mm (0 for a trace of one row); u_mm that are not equally spaced are refused.
Result<std::vector<ProfileTrace>> readProfilesCsv(const std::string& path);

}  // namespace dextwin::sim
