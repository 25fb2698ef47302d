// SurfaceData: what the browser monitor's plots read of a session's analysed surfaces (its
// turning, grinding and broaching faces) — the list of them, and one surface's roughness profiles
// and height map — as the JSON of GET /api/v1/sessions/{id}/surfaces[/N], thinned to what a plot
// can show: profiles to a min/max envelope, the height map to block means. Internal to
// dextwin_server.
#pragma once

#include "service_error.h"

#include "dextwin/sim/process/analyses.h"

#include <boost/json/object.hpp>

#include <cstddef>
#include <variant>

namespace dextwin::server {

// Bounds a request may set, and the defaults.
inline constexpr std::size_t kDefaultProfilePoints = 2000;  // per profile, after thinning
inline constexpr std::size_t kMaxProfilePoints = 100000;
inline constexpr std::size_t kDefaultHeightCells = 256 * 256;
inline constexpr std::size_t kMaxHeightCells = 2048 * 2048;

// {"surfaces": [{"index", "process", "kind", "name", "ra_um", "profiles", "rows", "cols"}]}.
boost::json::object surfaceList(const sim::ProcessAnalyses& analyses);

// Surface `index` of surfaceList: {"index", "process", "kind", "name", "ra_um",
//  "profiles": {"u_mm": [...], "series": [{"label", "angle_rad", "heights_um": [...]}]},
//  "heights": {"rows", "cols", "u0_mm", "u1_mm", "v0", "v1", "v_unit": "rad"|"mm",
//              "min_um", "max_um", "values_um": [rows x cols, row-major]}}.
// Every profile shares "u_mm": where they have more than `max_points` samples, each of
// max_points / 2 equal runs gives its two extremes, in the order they occur (at the run's first
// and middle position), so that peaks and valleys survive. The height map is averaged over blocks
// until it has at most `max_cells` cells. Errors: 404 for an index beyond the list.
std::variant<boost::json::object, ServiceError> surfaceData(const sim::ProcessAnalyses& analyses,
                                                            std::size_t index,
                                                            std::size_t max_points,
                                                            std::size_t max_cells);

}  // namespace dextwin::server
