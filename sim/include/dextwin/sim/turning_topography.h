// TurningTopography: the micro-topography a turning (or plunge-free cylindrical) pass leaves —
// every point's height is the lower envelope of the tool nose arcs of the revolutions that passed
// it, each arc shifted by the tool's displacement at the moment it passed.
//
// Frame: the workpiece turns at spindle_rpm; the tool's nose centre travels axially from
// z_start_mm towards z_end_mm by feed_mm_per_rev per revolution, its lowest point on the nominal
// radius. A point at workpiece angle theta comes under the tool at
// t_k = start_s + (frac((theta - start_angle_rad) / 2 pi) + k) / f_s, k = 0, 1, ...
// (f_s = rpm / 60). The tool's displacement (Vibration, µm) along its radial machine axis moves
// the arc outward (more material: a positive offset), along its axial machine axis moves the arc
// along z. Where no revolution's nose reached, the height is the stock allowance.
#pragma once

#include "dextwin/sim/error.h"
#include "dextwin/sim/height_patch.h"
#include "dextwin/sim/vibration.h"

#include <vector>

namespace dextwin::sim {

struct TurningCut {
  double spindle_rpm = 1400;
  double feed_mm_per_rev = 0.14;
  double nose_radius_mm = 0.8;
  double radius_mm = 50;  // nominal finished radius
  double z_start_mm = 0, z_end_mm = 100;
  double start_s = 0;
  double start_angle_rad = 0;
  double stock_allowance_mm = 0.5;  // height of the surface no revolution reached
  int radial_axis = 0;              // machine axis of the tool's radial displacement (outward +)
  int axial_axis = 2;               // machine axis of its axial displacement (+z)

  // Empty when valid; else what is wrong (field and value).
  std::string problem() const;
  double revolutionsPerSecond() const { return spindle_rpm / 60.0; }
  // Revolutions from start to end, and the machining time.
  double revolutions() const { return std::abs(z_end_mm - z_start_mm) / feed_mm_per_rev; }
  double cuttingTimeS() const { return revolutions() / revolutionsPerSecond(); }
};

// How finely a patch samples the feed marks.
struct PatchSampling {
  double samples_per_feed = 0;     // axial samples per feed mark
  bool aliased = false;            // fewer than 2: the display patch cannot show the feed marks
  bool fit_for_roughness = false;  // at least 50 (roughness is computed on finer profiles anyway)
};

class TurningTopography {
 public:
  static Result<TurningTopography> create(const TurningCut& cut, const Vibration& vibration);

  const TurningCut& cut() const { return cut_; }

  // Height offset in µm at workpiece angle theta_rad and axial position z_mm.
  double heightUm(double theta_rad, double z_mm) const;

  // An axial profile at one angle: `count` heights from z0_mm every spacing_mm, µm.
  std::vector<double> axialProfileUm(double theta_rad, double z0_mm, double spacing_mm,
                                     int count) const;

  // The display patch: `angles` rows (angle row * 2 pi / angles) by `axial_points` columns over
  // [z0_mm, z1_mm], computed row by row.
  HeightPatch patch(const std::string& name, int angles, int axial_points, double z0_mm,
                    double z1_mm) const;
  PatchSampling sampling(const HeightPatch& patch) const;

  // Heights along the tool's own path (the groove bottoms, where the last revolution cut), a time
  // series of `samples_per_rev` samples per revolution over `revolutions` revolutions starting
  // at revolution `first_rev`: what a chatter analysis reads. The sample rate is
  // samples_per_rev * f_s.
  std::vector<double> grooveBottomsUm(double first_rev, double revolutions,
                                      int samples_per_rev) const;

 private:
  TurningTopography(const TurningCut& cut, const Vibration& vibration);

  // The arcs of the revolutions passing angle theta: their axial centres (mm) and radial offsets
  // (µm), for k = 0 ... count - 1.
  void arcsAt(double theta_rad, std::vector<double>& centre_mm, std::vector<double>& offset_um,
              double& min_offset_um) const;
  double envelopeUm(double z_mm, const std::vector<double>& centre_mm,
                    const std::vector<double>& offset_um, double min_offset_um, double phase) const;
  double phaseOf(double theta_rad) const;

  TurningCut cut_;
  Vibration vibration_;
  double dir_ = 1;       // +1 when z_end > z_start
  int revolutions_ = 0;  // passes of any one angle
};

}  // namespace dextwin::sim
