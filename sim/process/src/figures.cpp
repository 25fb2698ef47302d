#include "dextwin/sim/process/figures.h"

#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/surface/cluster_lod.h"
#include "dextwin/sim/surface/removed_volume.h"
#include "dextwin/sim/surface/surface_mesher.h"

#include <boost/json/array.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string_view>
#include <utility>

namespace dextwin::sim {
namespace {

boost::json::array vec3(const Vec3& v) {
  return {v.x, v.y, v.z};
}

boost::json::object byGrid(const std::array<double, 3>& v) {
  return {{"x", v[0]}, {"y", v[1]}, {"z", v[2]}};
}

// Area per surface: stock faces by name, cuts by tool and tooth.
boost::json::array areaReport(const TriDexel& model,
                              const std::map<std::uint32_t, double>& by_tag) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> cut_area;
  boost::json::array areas;
  for (const auto& [tag, area] : by_tag) {
    if (const CutRecord* r = model.cutRecord(tag)) {
      cut_area[{r->tool_id, r->tooth_id}] += area;
    } else {
      areas.push_back(boost::json::object{{"surface", stockFaceName(tag)}, {"area_mm2", area}});
    }
  }
  for (const auto& [key, area] : cut_area) {
    areas.push_back(boost::json::object{
        {"surface", "cut"}, {"tool_id", key.first}, {"tooth_id", key.second}, {"area_mm2", area}});
  }
  return areas;
}

boost::json::object measuredMesh(const TriDexel& model, const MeasuredMesh& m) {
  return {{"triangles", m.mesh.triangleCount()},
          {"vertices", m.mesh.vertexCount()},
          {"watertight", m.topology.watertight},
          {"boundary_edges", m.topology.boundary_edges},
          {"non_manifold_edges", m.topology.non_manifold_edges},
          {"misoriented_edges", m.topology.misoriented_edges},
          {"degenerate_triangles", m.topology.degenerate_triangles},
          {"volume_mm3", m.volume_mm3},
          {"area_mm2", areaReport(model, m.area_by_tag_mm2)}};
}

boost::json::object meshReport(const TriDexel& model, const MeshFigures& run) {
  boost::json::object m = measuredMesh(model, run.full);
  const MeshUpdateStats& st = run.stats;
  m["chunks"] = run.snapshot->chunks.size();
  m["chunk_cells"] = run.snapshot->chunk_cells;
  m["render_vertices"] = run.snapshot->vertexCount();  // split at sharp edges and chunk seams
  m["dual_cells"] = st.contour.cells;
  m["ambiguous_nodes"] = st.contour.ambiguous_nodes;
  m["borrowed_crossings"] = st.contour.borrowed_crossings;
  m["synthetic_crossings"] = st.contour.synthetic_crossings;
  m["lost_ends"] = st.contour.lost_ends;
  if (run.lod) {
    boost::json::object lod = measuredMesh(model, *run.lod);
    lod["target_error_mm"] = *run.lod_error_mm;
    lod["estimated_error_mm"] = run.lod_estimated_error_mm;
    lod["triangle_ratio"] =
        static_cast<double>(run.lod->mesh.triangleCount()) /
        static_cast<double>(std::max<std::size_t>(1, run.full.mesh.triangleCount()));
    if (!run.snapshot->cluster_chunks.empty()) {
      // Per tier: its chunks per side, clusters and their finest level's triangles.
      boost::json::array tiers;
      for (int k : run.snapshot->cluster_chunks) {
        std::size_t clusters = 0, triangles = 0;
        for (const auto& c : run.snapshot->clusters) {
          if (c->chunks_per_side != k) continue;
          ++clusters;
          triangles += c->mesh.triangleCount();
        }
        tiers.push_back(boost::json::object{
            {"chunks_per_side", k}, {"clusters", clusters}, {"triangles", triangles}});
      }
      lod["clusters"] = std::move(tiers);
    }
    m["lod"] = std::move(lod);
  }
  return m;
}

// Each profile's figures, by the label its trace has in --patches' CSV.
boost::json::array perProfile(const std::vector<ProfileTrace>& traces,
                              const std::vector<ProfileRoughness>& figures) {
  boost::json::array out;
  for (std::size_t i = 0; i < figures.size(); ++i) {
    const ProfileRoughness& r = figures[i];
    boost::json::object e{
        {"Ra_um", r.Ra_um}, {"Rq_um", r.Rq_um}, {"Rz_um", r.Rz_um}, {"Rt_um", r.Rt_um}};
    if (i < traces.size()) {
      e["label"] = traces[i].label;
      e["angle_rad"] = traces[i].angle_rad;
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace

boost::json::object figures(const Scene& scene, const Simulation& run, const MeshFigures* mesh,
                            const ProcessAnalyses& analyses, int threads,
                            const FigureTimings& timings, const MeshSnapshot* surface,
                            PristineChunkCache* pristine) {
  const std::vector<RevolvingRun>& turning = analyses.revolving;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const TriDexel& model = run.model;
  const GridFrame& frame = model.frame();

  const VolumeEstimate& stock = run.stock_volume;
  const VolumeEstimate final = measureVolume(model);
  std::array<double, 3> removed;
  for (int k = 0; k < 3; ++k) removed[k] = stock.grid_mm3[k] - final.grid_mm3[k];
  // The reported removed volume: second order wherever the part sits (removed_volume.h).
  const RemovedVolume mesh_removed = measureRemovedVolume(
      model, {}, threads, mesh != nullptr ? mesh->snapshot.get() : surface, pristine);
  const double stock_mm3 = scene.stock.volumeMm3();

  std::size_t stored = 0;
  for (int k = 0; k < 3; ++k) stored += model.grid(k).storedIntervals();

  // Surface areas the same way: the stock's exact faces, changed where the cuts changed the mesh.
  std::map<std::uint32_t, double> area_by_tag = scene.stock.faceAreasMm2();
  for (const auto& [tag, change] : mesh_removed.area_change_mm2) area_by_tag[tag] += change;
  std::erase_if(area_by_tag, [](const auto& a) { return std::abs(a.second) < 1e-9; });
  boost::json::array areas = areaReport(model, area_by_tag);

  // Measuring: the stock's volume before the cut (in simulate) and the queries above.
  const double report_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const double measure_ms = run.timings.measure_ms + report_ms;

  boost::json::object r;
  r["scene"] = scene.name;
  r["resolution_mm"] = run.resolution_mm;
  r["threads"] = threads;
  r["moves"] = run.plan.source_moves;
  r["moves_applied"] = run.plan.planned_moves;
  r["merged_moves"] = run.plan.merged_moves;
  r["merge_tolerance_mm"] = run.merge_tolerance_mm;
  r["axis_tolerance_mm"] = run.axis_tolerance_mm;
  r["axis_split_moves"] = run.plan.split_moves;
  r["axis_deviation_mm"] = run.plan.axis_deviation_mm;
  r["stock_volume_mm3"] = stock_mm3;
  r["stock_volume_exact_mm3"] = stock_mm3;
  r["removed_volume_mm3"] = mesh_removed.removed_mm3;
  r["final_volume_mm3"] = stock_mm3 - mesh_removed.removed_mm3;
  r["volume_estimator"] =
      boost::json::object{{"name", kRemovedVolumeEstimator},
                          {"removed_error_bound_mm3", mesh_removed.error_bound_mm3},
                          {"changed_chunks", mesh_removed.chunks},
                          {"reused_chunks", mesh_removed.reused_chunks},
                          {"cached_chunks", mesh_removed.cached_chunks},
                          {"ms", mesh_removed.ms},
                          {"dexel_mean_removed_mm3", stock.mean_mm3 - final.mean_mm3},
                          {"dexel_stock_mm3", stock.mean_mm3}};
  r["removed_volume_by_grid_mm3"] = byGrid(removed);
  r["final_volume_by_grid_mm3"] = byGrid(final.grid_mm3);
  r["dexels"] = model.dexelCount();
  r["intervals"] = final.intervals;
  r["stored_intervals"] = stored;
  r["model_bytes"] = model.bytes();
  r["bytes_per_dexel"] =
      static_cast<double>(model.bytes()) / static_cast<double>(model.dexelCount());
  r["position_quantum_mm"] = vec3(frame.quantum_mm);
  r["grid"] = boost::json::object{
      {"origin_mm", vec3(frame.origin_mm)},
      {"cells", boost::json::array{frame.cells.x, frame.cells.y, frame.cells.z}},
      {"chunk_cells", model.chunks().chunkCells()},
      {"chunks", model.chunks().size()},
      {"dirty_chunks", model.chunks().dirtyCount()}};
  r["cut"] = boost::json::object{{"sweeps", run.cut.sweeps},
                                 {"ray_tests", run.cut.ray_tests},
                                 {"ray_hits", run.cut.ray_hits},
                                 {"interval_updates", run.cut.interval_updates},
                                 {"general_method_rays", run.cut.general_rays},
                                 {"general_method_searched", run.cut.general_searched}};
  r["surface_area_mm2"] = std::move(areas);
  boost::json::object t{{"load", timings.load_ms},     {"setup", run.timings.setup_ms},
                        {"plan", run.timings.plan_ms}, {"cut", run.timings.cut_ms},
                        {"measure", measure_ms},       {"total", timings.total_ms + report_ms}};
  if (mesh) {
    r["mesh"] = meshReport(model, *mesh);
    t["mesh"] = mesh->stats.wall_ms;
    t["mesh_contour_work"] = mesh->stats.contour_ms;
    t["mesh_lod_work"] = mesh->stats.lod_ms;
    t["mesh_clusters"] = mesh->stats.cluster_ms;
    t["mesh_merge"] = mesh->merge_ms;
    t["mesh_measure"] = mesh->measure_ms;
    t["mesh_export"] = timings.export_ms;
  }
  if (!turning.empty() || !analyses.broaching.empty()) {
    boost::json::array roughness, turning_passes, grinding_passes, broaching_passes;
    double topography_ms = 0;
    for (const RevolvingRun& tr : turning) {
      const TurningAnalysis& a = tr.analysis;
      const bool grinding = std::string_view(tr.kind) == "grinding";
      boost::json::object e{{"patch", a.patch_name},
                            {"process", tr.process},
                            {"process_kind", tr.kind},
                            {"Ra_um", a.roughness.Ra_um},
                            {"Rq_um", a.roughness.Rq_um},
                            {"Rz_um", a.roughness.Rz_um},
                            {"Rt_um", a.roughness.Rt_um},
                            {"Sa_um", a.areal.Sa_um},
                            {"Sq_um", a.areal.Sq_um},
                            {"Sz_um", a.areal.Sz_um},
                            {"cutoff_mm", a.cutoff_mm},
                            {"evaluation_length_mm", a.roughness.evaluation_length_mm},
                            {"profiles", a.profiles},
                            {"profile_spacing_mm", a.profile_spacing_mm},
                            {"patch_rows", a.patch.rows},
                            {"patch_cols", a.patch.cols},
                            {"patch_samples_per_feed", a.sampling.samples_per_feed},
                            {"patch_aliases_feed_marks", a.sampling.aliased}};
      e["per_profile"] = perProfile(a.profile_traces, a.profile_roughness);
      if (!a.ra_map.ra_um.empty()) {
        // Where the face is rough: the local Ra map's size and range (the roughness view shows
        // it region by region).
        const auto [lo, hi] = std::minmax_element(a.ra_map.ra_um.begin(), a.ra_map.ra_um.end());
        e["local_ra"] = boost::json::object{{"rows", a.ra_map.rows},   {"cols", a.ra_map.cols},
                                            {"u0_mm", a.ra_map.u0_mm}, {"u1_mm", a.ra_map.u1_mm},
                                            {"min_um", *lo},           {"max_um", *hi}};
      }
      if (a.chatter) {
        e["chatter_frequency_hz"] = a.chatter->frequency;
        e["chatter_amplitude_um"] = a.chatter->amplitude;
        e["chatter_wavelength_mm"] = a.chatter_wavelength_mm;
      }
      roughness.push_back(std::move(e));
      (grinding ? grinding_passes : turning_passes)
          .push_back(boost::json::object{
              {"process", tr.process},
              {"name", scene.processes[tr.process].name},
              {"dexel_form", grinding ? "revolved wheel profile" : "revolved profile"},
              {"form_error_bound_um", a.form_error_bound_um},
              {"revolutions", a.revolutions},
              {"cutting_time_s", a.cutting_time_s}});
      topography_ms += a.patch_ms + a.roughness_ms;
    }
    for (const BroachingRun& br : analyses.broaching) {
      const BroachingAnalysis& a = br.analysis;
      boost::json::object e{{"patch", a.patch_name},
                            {"process", br.process},
                            {"process_kind", "broaching"},
                            {"cutoff_mm", a.cutoff_mm},
                            {"profiles", a.profiles},
                            {"profile_spacing_mm", a.profile_spacing_mm},
                            {"patch_rows", a.patch.rows},
                            {"patch_cols", a.patch.cols},
                            {"patch_samples_per_mark", a.patch_samples_per_mark}};
      if (a.roughness) {
        e["Ra_um"] = a.roughness->Ra_um;
        e["Rq_um"] = a.roughness->Rq_um;
        e["Rz_um"] = a.roughness->Rz_um;
        e["Rt_um"] = a.roughness->Rt_um;
        e["evaluation_length_mm"] = a.roughness->evaluation_length_mm;
        e["per_profile"] = perProfile(a.profile_traces, a.profile_roughness);
      } else {
        e["roughness_note"] = a.roughness_note;
      }
      if (a.areal) {
        e["Sa_um"] = a.areal->Sa_um;
        e["Sq_um"] = a.areal->Sq_um;
        e["Sz_um"] = a.areal->Sz_um;
      } else {
        e["areal_note"] = a.areal_note;
      }
      if (a.dominant) {
        e["chatter_frequency_hz"] = a.dominant_frequency_hz;
        e["chatter_amplitude_um"] = a.dominant->amplitude;
        e["chatter_wavelength_mm"] = a.dominant_wavelength_mm;
      }
      roughness.push_back(std::move(e));
      boost::json::array shares;
      for (const ToothShare& ts : a.tooth_shares) {
        shares.push_back({{"tooth_id", ts.tooth_id}, {"share", ts.share}});
      }
      broaching_passes.push_back(
          boost::json::object{{"process", br.process},
                              {"name", scene.processes[br.process].name},
                              {"dexel_form", "each tooth a prism swept along its shifted stroke"},
                              {"form_error_bound_um", a.form_error_bound_um},
                              {"cutting_time_s", a.cutting_time_s},
                              {"contour_length_mm", a.contour_length_mm},
                              {"patch_tooth_shares", std::move(shares)}});
      topography_ms += a.setup_ms + a.patch_ms + a.roughness_ms;
    }
    r["roughness"] = std::move(roughness);
    if (!broaching_passes.empty()) r["broaching"] = std::move(broaching_passes);
    if (!turning_passes.empty()) r["turning"] = std::move(turning_passes);
    if (!grinding_passes.empty()) r["grinding"] = std::move(grinding_passes);
    t["topography"] = topography_ms;
  }
  r["timings_ms"] = std::move(t);
  return r;
}

}  // namespace dextwin::sim
