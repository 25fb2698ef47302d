// ViewArgs: how `snapshot` and `watch` ask the server to look at a session — --width, --height,
// --view, --mode, --zoom, --azimuth-rad, --elevation-rad — checked here against the renderer's
// names and the server's ranges (so a wrong one is refused before any request, exit 2) and sent
// as the query keys of /snapshot and /ws. Options left out are left to the server's defaults.
#pragma once

#include "dextwin/sim/core/error.h"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace dextwin::cli {

// The image sides the server draws, pixels.
inline constexpr int kMinViewPx = 16;
inline constexpr int kMaxViewPx = 4096;

struct ViewArgs {
  std::optional<int> width_px, height_px;
  std::string view;  // render::ViewPreset name ("": the server's, iso)
  std::string mode;  // render::ViewMode name ("": the server's, metal)
  std::optional<double> zoom;
  std::optional<double> azimuth_rad, elevation_rad;
};

void addViewOptions(CLI::App& cmd, ViewArgs& args);

// "&width=320&height=180&view=top" (each key given), or an error naming the option and value.
sim::Result<std::string> viewQuery(const ViewArgs& args);

}  // namespace dextwin::cli
