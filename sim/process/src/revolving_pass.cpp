#include "dextwin/sim/process/revolving_pass.h"

namespace dextwin::sim {

RevolvedCut revolvedCut(const RevolvingPass& pass, const RevolvingProfile& profile,
                        std::uint32_t tag) {
  const double half_flat = 0.5 * profile.flat_width_mm;
  const double dir = pass.end_mm > pass.start_mm ? 1.0 : -1.0;
  RevolvedCut cut;
  cut.axis = pass.axis;
  cut.axis_point_mm = pass.axis_point_mm;
  cut.radius_mm = pass.finished_radius_mm;
  cut.nose_radius_mm = profile.corner_radius_mm;
  cut.start_mm = pass.start_mm - dir * half_flat;
  cut.end_mm = pass.end_mm + dir * half_flat;
  cut.tag = tag;
  return cut;
}

TurningCut turningCut(const RevolvingPass& pass, const RevolvingProfile& profile) {
  TurningCut cut;
  cut.spindle_rpm = pass.spindle_rpm;
  cut.feed_mm_per_rev = pass.feed_mm_per_rev;
  cut.nose_radius_mm = profile.corner_radius_mm;
  cut.flat_width_mm = profile.flat_width_mm;
  cut.radius_mm = pass.finished_radius_mm;
  cut.z_start_mm = pass.start_mm;
  cut.z_end_mm = pass.end_mm;
  cut.start_s = pass.start_s;
  cut.axial_axis = pass.axis;
  cut.radial_axis = pass.axis == 0 ? 1 : 0;
  return cut;
}

}  // namespace dextwin::sim
