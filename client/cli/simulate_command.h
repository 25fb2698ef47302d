// `dextwin simulate`: runs a scene offline in-process and writes its JSON report.
#pragma once

#include "image_run.h"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace dextwin::cli {

struct SimulateArgs {
  std::string scene_path;
  std::string report_path;
  std::optional<double> resolution_mm;
  std::optional<double> grid_offset_cells;
  std::optional<double> merge_tolerance_mm;
  std::string mesh_path;               // .stl or .ply
  bool mesh_report = false;            // measure the mesh for the report without writing it
  std::optional<double> lod_error_mm;  // export the simplified mesh within this error
  std::string patches_dir;             // height patches (images) and profiles (CSV)
  std::string patch_format = "exr";    // of the patch images: exr or tiff
  ImageArgs image;                     // --image and its options; path empty: no image
  int chunk_cells = 48;
  // With --lod: tiers of clusters, chunks per side ({0}: none).
  std::vector<int> cluster_chunks{4, 16};
  int threads = 1;
  bool print = false;
};

// Adds the subcommand to `app`; it runs when parsed.
void addSimulateCommand(CLI::App& app, SimulateArgs& args, int& exit_code);

// Meshes only where something asks for the surface: --mesh, --mesh-report, --lod or --image.
int runSimulate(const SimulateArgs& args);

}  // namespace dextwin::cli
