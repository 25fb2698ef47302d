// CutMaterials: cut records get their material as they appear, one per (process, tool, tooth).
// No GL: materials are plain values.
#include "dextwin/render/material.h"

#include <gtest/gtest.h>

#include <vector>

namespace dextwin::render {
namespace {

sim::Scene turningAndMilling() {
  sim::Scene scene;
  sim::Process turning;
  turning.name = "turn";
  turning.turning = sim::TurningProcess{};
  sim::Process milling;
  milling.name = "mill";
  scene.processes = {turning, milling};
  return scene;
}

TEST(CutMaterials, RecordsGetTheirMaterialAsTheyAppear) {
  const sim::Scene scene = turningAndMilling();
  MaterialTable table(stockMaterial());
  CutMaterials cuts({0, -1}, Metal::Steel);  // process 0 draws patch 0
  std::vector<sim::CutRecord> records = {{1, 0, 0, 0, 0}, {2, 0, 1, 1, 4}};
  cuts.assign(table, scene, records);
  EXPECT_EQ(cuts.assigned(), 2u);
  ASSERT_EQ(table.materials().size(), 3u);  // the stock's, then one per record
  const Material& turned = table.material(table.materialOf(sim::kFirstCutTag));
  EXPECT_EQ(turned.name, "turned tool 1 tooth 0");
  EXPECT_EQ(turned.patch, 0);
  const Material& milled = table.material(table.materialOf(sim::kFirstCutTag + 1));
  EXPECT_EQ(milled.name, "milled tool 2 tooth 0");
  EXPECT_EQ(milled.patch, -1);

  // A live session adds records: the same (process, tool, tooth) shares its material, a new one
  // (here a live path, process 7, beyond the scene's) gets its own, milled, with a new colour.
  records.push_back({2, 0, 1, 5, 9});
  records.push_back({3, 1, 7, 0, 3});
  cuts.assign(table, scene, records);
  EXPECT_EQ(cuts.assigned(), 4u);
  ASSERT_EQ(table.materials().size(), 4u);
  EXPECT_EQ(table.materialOf(sim::kFirstCutTag + 2), table.materialOf(sim::kFirstCutTag + 1));
  const Material& live = table.material(table.materialOf(sim::kFirstCutTag + 3));
  EXPECT_EQ(live.name, "milled tool 3 tooth 1");
  EXPECT_NE(live.tag_color, milled.tag_color);
  // Assigning again changes nothing; an unknown tag falls back to the stock's.
  cuts.assign(table, scene, records);
  EXPECT_EQ(table.materials().size(), 4u);
  EXPECT_EQ(table.materialOf(sim::kFirstCutTag + 99), 0u);
}

}  // namespace
}  // namespace dextwin::render
