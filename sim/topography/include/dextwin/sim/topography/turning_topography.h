// TurningTopography: the micro-topography a turning or cylindrical grinding pass leaves —
// every point's height is the lower envelope of the tool profiles (a turning insert's nose arc,
// or a wheel's flat rim between its rounded edges) of the revolutions that passed it, each
// shifted by the tool's displacement at the moment it passed; a wheel adds its grit imprint
// (grit_field.h).
//
// Frame: the workpiece turns at spindle_rpm (positive about the spindle axis); the tool's nose
// centre travels axially from z_start_mm towards z_end_mm by feed_mm_per_rev per revolution, its
// lowest point on the nominal radius. In the workpiece frame the tool's angle is
// start_angle_rad - 2 pi f_s (t - start_s) (f_s = rpm / 60: the machine position turned by minus
// the spindle angle), so a point at workpiece angle theta comes under the tool at
// t_k = start_s + (frac((start_angle_rad - theta) / 2 pi) + k) / f_s, k = 0, 1, ...
//
// The motion may instead come as measured samples (createFromSamples): the nose centre's
// machine position and the spindle angle at a steady rate. Each revolution's pass at an angle is
// then found where the tool's workpiece angle crosses it (linear in the sample index between
// samples), its position interpolated by cubic convolution (cubic_convolution.h); the nominal
// cut (rpm, feed, travel) is the samples' mean motion. The tool's displacement (Vibration, µm)
// along its radial machine axis moves the arc outward (more material: a positive offset), along its
// axial machine axis moves the arc along z. Where no revolution's nose reached, the height is the
// stock allowance.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/topography/grit_field.h"
#include "dextwin/sim/topography/height_patch.h"
#include "dextwin/sim/topography/vibration.h"

#include <optional>
#include <vector>

namespace dextwin::sim {

// One measured instant of a turning motion.
struct TurningSample {
  double t_s = 0;
  Vec3 nose_mm{0.0};             // the nose centre, machine frame
  double spindle_angle_rad = 0;  // unwrapped: it keeps counting past 2 pi
};

struct TurningCut {
  double spindle_rpm = 1400;
  double feed_mm_per_rev = 0.14;
  double nose_radius_mm = 0.8;  // the profile's corner arcs (a wheel's edge radius; may be 0)
  double flat_width_mm = 0;     // between the arcs: 0 for an insert, width - 2 edge for a wheel
  double radius_mm = 50;        // nominal finished radius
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
  double samples_per_feed = 0;     // axial samples per feed mark (or grit correlation length)
  bool aliased = false;            // fewer than 2: the display patch cannot show the feed marks
  bool fit_for_roughness = false;  // at least 50 (roughness is computed on finer profiles anyway)
};

class TurningTopography {
 public:
  static Result<TurningTopography> create(const TurningCut& cut, const Vibration& vibration);
  // With a wheel's grit imprint added to every height.
  static Result<TurningTopography> create(const TurningCut& cut, const Vibration& vibration,
                                          GritField grit);
  // From measured samples (at least 4, times increasing at a steady rate, the spindle turning
  // one way, the tool's workpiece angle covering at least one revolution). `nominal` gives the
  // nose radius, the nominal radius, the stock allowance and the machine axes (axial_axis: the
  // spindle's, a lattice axis; radial_axis: the vibration's radial axis); the spindle axis
  // passes through axis_point_mm. Angles are right-handed about the spindle axis from the next
  // lattice axis (x for z, y for x, z for y), as in revolved_cut.h. The vibration is added to the
  // sampled positions (zero when measured positions already hold it).
  static Result<TurningTopography> createFromSamples(const TurningCut& nominal,
                                                     std::vector<TurningSample> samples,
                                                     const Vec3& axis_point_mm,
                                                     const Vibration& vibration);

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
  // samples_per_rev * f_s. Without the grit imprint: chatter is sought in what the motion
  // leaves, not in the wheel's random texture.
  std::vector<double> grooveBottomsUm(double first_rev, double revolutions,
                                      int samples_per_rev) const;

 private:
  TurningTopography(const TurningCut& cut, const Vibration& vibration);
  // The profile's height above its lowest point at axial distance dz from its centre, µm; false
  // beyond its reach.
  bool sagUm(double dz_mm, double& sag_um) const;

  // Where the tool was when its pass `revs` revolutions after the start came round: its axial
  // centre (mm) and radial offset (µm).
  void pass(double revs, double& centre_mm, double& offset_um) const;
  // The arcs of the revolutions passing angle theta: their axial centres (mm) and radial offsets
  // (µm), for k = 0 ... count - 1.
  void arcsAt(double theta_rad, std::vector<double>& centre_mm, std::vector<double>& offset_um,
              double& min_offset_um) const;
  double envelopeUm(double z_mm, const std::vector<double>& centre_mm,
                    const std::vector<double>& offset_um, double min_offset_um, double phase) const;
  double phaseOf(double theta_rad) const;

  TurningCut cut_;
  Vibration vibration_;
  std::optional<GritField> grit_;
  double dir_ = 1;       // +1 when z_end > z_start
  int revolutions_ = 0;  // passes of any one angle
  // Sampled motion (empty for the nominal one): per sample, revolutions since the first, the
  // time, the radial offset (µm) and the axial position (mm); the spindle's sense (+1 or -1).
  std::vector<double> sample_revs_, sample_t_, sample_offset_um_, sample_axial_mm_;
  double sense_ = 1;
};

}  // namespace dextwin::sim
