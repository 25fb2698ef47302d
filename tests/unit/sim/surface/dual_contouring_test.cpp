// Dual contouring where the three dexel grids disagree about a node: the majority decides, a
// crossing the deciding grids demand but the node's own ray lacks is borrowed from the next edge
// or synthesised, ends the states do not cross are counted as lost — and the mesh stays closed.
// Built by hand on a 4 mm cube at h = 1 (nodes at 0.5, 1.5, 2.5, 3.5 on each axis).
#include "dexel_editor.h"
#include "dextwin/sim/kernel/normal_codec.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <gtest/gtest.h>

namespace dextwin::sim {
namespace {

TriDexel cube() {
  TriDexelSettings s;
  s.resolution_mm = 1.0;
  s.chunk_cells = 4;
  return TriDexel::create(Stock(BoxShape{Vec3(0.0), Vec3(4.0)}), s).value();
}

// Removes (t0, t1) from the ray of grid k through the nodes (iu, iv) of its axes u, v.
void carve(TriDexel& m, int k, int iu, int iv, double t0, double t1) {
  const GridFrame& f = m.frame();
  Vec3 down(0.0), up(0.0);
  down[k] = 1.0;  // material below the gap faces up into it, material above faces down
  up[k] = -1.0;
  ASSERT_TRUE(DexelEditor(m).grid(k).subtract(iu, iv, f.quantize(k, t0), f.quantize(k, t1),
                                              encodeNormal(down), encodeNormal(up), kFirstCutTag));
}

struct Meshed {
  MeshUpdateStats stats;
  TriangleMesh mesh;
  MeshTopology topo;
};
Meshed mesh(TriDexel& m) {
  SurfaceMesher mesher;
  Meshed r;
  r.stats = mesher.rebuild(m);
  r.mesh = mergeChunks(*mesher.snapshot());
  r.topo = analyzeTopology(r.mesh);
  return r;
}

TEST(DualContouring, UntouchedCubeIsItsSixFacesExactly) {
  TriDexel m = cube();
  const Meshed r = mesh(m);
  EXPECT_TRUE(r.topo.watertight);
  EXPECT_NEAR(meshVolume(r.mesh), 64.0, 1e-12);
  EXPECT_EQ(r.stats.contour.ambiguous_nodes, 0u);
  // Each face is crossed by 4 x 4 rays: 16 quads, 32 triangles.
  EXPECT_EQ(r.mesh.triangleCount(), 6u * 16u * 2u);
}

TEST(DualContouring, AGapOneRaySeesIsOutvotedAndItsEndsCountAsLost) {
  // The z ray through (1.5, 1.5) loses (1.2, 1.8): it says node (1, 1, 1) is outside, the x and
  // y rays say inside. The majority keeps the node; the gap is thinner than h and its two ends
  // lie on edges the states do not cross.
  TriDexel m = cube();
  carve(m, 2, 1, 1, 1.2, 1.8);
  const Meshed r = mesh(m);
  EXPECT_EQ(r.stats.contour.ambiguous_nodes, 1u);
  EXPECT_EQ(r.stats.contour.lost_ends, 2u);
  EXPECT_EQ(r.stats.contour.borrowed_crossings, 0u);
  EXPECT_EQ(r.stats.contour.synthetic_crossings, 0u);
  EXPECT_TRUE(r.topo.watertight);
  EXPECT_NEAR(meshVolume(r.mesh), 64.0, 1e-12);  // the surface is the cube's
}

TEST(DualContouring, ANodeTwoRaysLeaveGetsACavityWithSynthesisedCrossings) {
  // The x and y rays through node (1, 1, 1) lose (1.2, 1.8) around it; the z ray keeps it. The
  // majority says outside, so the two z edges at the node change state without an end on the z
  // ray (nor a matching one within an edge more): their crossings are synthesised at the edge
  // midpoints. The result is a closed cavity inside the cube.
  TriDexel m = cube();
  carve(m, 0, 1, 1, 1.2, 1.8);  // x ray: u = y, v = z
  carve(m, 1, 1, 1, 1.2, 1.8);  // y ray: u = z, v = x
  const Meshed r = mesh(m);
  EXPECT_EQ(r.stats.contour.ambiguous_nodes, 1u);
  EXPECT_EQ(r.stats.contour.synthetic_crossings, 2u);
  EXPECT_EQ(r.stats.contour.borrowed_crossings, 0u);
  EXPECT_TRUE(r.topo.watertight);
  EXPECT_EQ(r.topo.non_manifold_edges, 0u);
  // The cube plus the node's dual cube facing inward: 6 quads.
  EXPECT_EQ(r.mesh.triangleCount(), 6u * 16u * 2u + 6u * 2u);
  const double v = meshVolume(r.mesh);
  EXPECT_LT(v, 64.0);
  EXPECT_GT(v, 64.0 - 1.0);  // the cavity lies within the node's dual cell
}

TEST(DualContouring, ACrossingMissingOnItsEdgeIsBorrowedFromTheNext) {
  // As above, but the z ray also loses (1.6, 2.4): its upper end of material at 1.6 lies one edge
  // above the node, so the edge below the node (inside -> outside) borrows it, clamped to the
  // node at z = 1.5, while the edge above finds its end at 2.4 in place.
  TriDexel m = cube();
  carve(m, 0, 1, 1, 1.2, 1.8);
  carve(m, 1, 1, 1, 1.2, 1.8);
  carve(m, 2, 1, 1, 1.6, 2.4);
  const Meshed r = mesh(m);
  EXPECT_EQ(r.stats.contour.borrowed_crossings, 1u);
  EXPECT_EQ(r.stats.contour.synthetic_crossings, 0u);
  EXPECT_TRUE(r.topo.watertight);
  EXPECT_EQ(r.topo.non_manifold_edges, 0u);
  // The borrowed crossing sits on the node: a cavity vertex lies at z = 1.5 exactly.
  bool on_node = false;
  for (const Vec3& p : r.mesh.positions_mm) {
    on_node |= std::abs(p.x - 1.5) < 0.5 && std::abs(p.y - 1.5) < 0.5 && p.z == 1.5;
  }
  EXPECT_TRUE(on_node);
}

}  // namespace
}  // namespace dextwin::sim
