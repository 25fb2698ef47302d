// Loading and simulating the standard scenes in GoogleTest tests (failures are test failures).
#pragma once

#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"

#include <gtest/gtest.h>

#include <string>

namespace dextwin::sim {

// A scene file of server/scenes/ by name, e.g. "pocket.json".
inline Scene loadScene(const char* name) {
  auto scene = loadSceneFile(std::string(DEXTWIN_SCENES_DIR) + "/" + name);
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
  return std::move(scene).value();
}

inline Simulation run(const Scene& scene, double h, int threads = 1, Vec3 offset = Vec3(0.0)) {
  SimulationOptions o;
  o.resolution_mm = h;
  o.threads = threads;
  o.grid_offset_cells = offset;
  auto sim = simulate(scene, o);
  EXPECT_TRUE(sim.ok()) << (sim.ok() ? "" : sim.error().message);
  return std::move(sim).value();
}

}  // namespace dextwin::sim
