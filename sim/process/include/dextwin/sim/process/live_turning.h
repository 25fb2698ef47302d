// LiveTurning: a turning pass that arrives as measured samples (the nose centre's machine
// position and the spindle angle) rather than as a process description — the dexels get each
// batch's exact cheap form, the micro-topography every sample.
//
// A batch of samples (a video frame's worth, usually under a revolution) sweeps a helix segment.
// Its cheap form is the nose profile revolved over the workpiece angles the batch covered and
// swept along the feed from where the tool was one revolution before the batch (RevolvedCut with
// a sector), on the deepest radius the batch reached: between consecutive revolutions at an
// angle, everything down to the groove bottoms goes, as the process description's full revolved
// cut does, so the finished surface is the same and the feed scallop bounds its deviation from
// the helix. What it adds beyond that is bounded by the radial spread inside a batch
// (vibrations, below h: a batch is split where the radius moves more than radial_tolerance_mm)
// and, at the nose's leading flank only, by the axial travel of one batch (gone once the next
// batch has cut). The feed scallops and everything below
// h are the micro-topography's (TurningTopography::createFromSamples over all samples).
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/kernel/revolved_cut.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/topography/turning_topography.h"

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace dextwin::sim {

struct LiveTurningSetup {
  std::uint32_t tool_id = 0;
  std::uint32_t process = 0;  // the cut record's process index
  double nose_radius_mm = 0;
  // A grinding wheel's flat rim between its edge arcs (nose_radius_mm: the edge radius): the cut
  // is widened by half of it at each end, as the offline grinding pass is; 0 for an insert.
  double flat_width_mm = 0;
  int axis = 2;  // the spindle axis' lattice axis
  Vec3 axis_point_mm{0.0};
  double radial_tolerance_mm = 0.005;  // a batch is split where its radius moves more
};

struct LiveTurningStats {
  std::uint64_t samples = 0, cuts = 0;
  double radial_spread_mm = 0;  // the largest radius spread inside one cut
  double axial_travel_mm = 0;   // the largest axial travel of one cut
  RevolvedCutStats revolved;
};

class LiveTurning {
 public:
  static Result<LiveTurning> create(const LiveTurningSetup& setup);

  // Validates the batch against the samples before it (times increasing, the tool turning one
  // way on the workpiece, less than half a revolution between samples), then cuts it. A bad
  // batch is refused whole, with the index of the sample at fault; what was accepted stays.
  Result<LiveTurningStats> append(TriDexel& model, std::span<const TurningSample> batch,
                                  int threads = 1);
  // The validation of append() alone, changing nothing. Errors name sample i as
  // `what[index[i]]` (index empty: what[samples so far + i]).
  Status check(std::span<const TurningSample> batch, std::string_view what = "samples",
               std::span<const std::size_t> index = {}) const;

  const std::vector<TurningSample>& samples() const { return samples_; }
  const LiveTurningStats& stats() const { return stats_; }

  // The micro-topography of every sample so far (see TurningTopography::createFromSamples).
  Result<TurningTopography> topography(const TurningCut& nominal, const Vibration& vibration) const;

 private:
  explicit LiveTurning(const LiveTurningSetup& setup) : setup_(setup) {}
  // Each sample's unwrapped workpiece angle, radius and axial position, and the sense of turning.
  struct Placed {
    std::vector<double> angle, radius, axial;
    double sense = 0;
  };
  Result<Placed> validate(std::span<const TurningSample> batch, std::string_view what,
                          std::span<const std::size_t> index) const;
  // The tool's workpiece angle (unwrapped against `previous`), radius and axial position.
  void place(const TurningSample& s, double previous, double& angle, double& radius,
             double& axial) const;
  Result<RevolvedCutStats> cut(TriDexel& model, double a0, double a1, double z0, double z1,
                               double radius, int threads);

  LiveTurningSetup setup_;
  // Where the tool was on the workpiece one revolution before it reached `angle` (the first
  // sample's position before the first revolution is complete), mm along the axis.
  double axialOneTurnBefore(double angle, double fallback_mm) const;

  std::vector<TurningSample> samples_;
  std::vector<double> angles_, axial_mm_;  // per accepted sample: unwrapped angle, axial position
  double last_angle_ = 0;                  // of the last accepted sample, unwrapped
  double sense_ = 0;  // -1 or +1 once known (the tool's angle decreases for a positive spindle)
  std::uint32_t tag_ = 0;
  LiveTurningStats stats_;
};

}  // namespace dextwin::sim
