// Figures: the JSON report of a session — volumes (stock, removed, final, per grid), the lattice,
// plan and cut statistics, surface areas per stock face and per tool and tooth, the roughness of
// every analysed surface, the surface mesh's figures when it was measured, and timings. The keys
// are those of `dextwin simulate --report` and of the server's figures; they are stable: later
// versions add keys, never rename them.
#pragma once

#include "dextwin/sim/process/analyses.h"
#include "dextwin/sim/process/mesh_figures.h"
#include "dextwin/sim/process/scene.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/surface/removed_volume.h"

#include <boost/json/object.hpp>

namespace dextwin::sim {

// Times the figures cannot see for themselves: loading the scene, exporting, everything up to
// the figures.
struct FigureTimings {
  double load_ms = 0;
  double export_ms = 0;  // writing the mesh
  double total_ms = 0;
};

// `mesh` may be null (no surface was measured); when given it was measured on the run's model as
// it is (measureMesh, default contour settings), and the removed volume reuses its chunks.
// `surface`, when given (and `mesh` is not), is the model's current mesh as a session's mesher
// published it (no chunk dirty since); the removed volume reuses its chunks the same way.
// `pristine`, when given, keeps the pristine lattice's chunk figures between calls (a session's).
boost::json::object figures(const Scene& scene, const Simulation& run, const MeshFigures* mesh,
                            const ProcessAnalyses& analyses, int threads,
                            const FigureTimings& timings, const MeshSnapshot* surface = nullptr,
                            PristineChunkCache* pristine = nullptr);

}  // namespace dextwin::sim
