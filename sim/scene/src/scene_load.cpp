#include "dextwin/sim/scene/scene_load.h"

#include "dextwin/sim/core/format.h"
#include "dextwin/sim/kernel/grid_frame.h"
#include "dextwin/sim/kernel/polygon.h"
#include "dextwin/v1/scene.pb.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

namespace dextwin::sim {
namespace {

namespace pb = dextwin::v1;

// Collects the first problem found, with the path of the field it concerns.
class Checker {
 public:
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }

  void fail(const std::string& path, const std::string& what) {
    if (error_.empty()) error_ = path + ": " + what;
  }

  // A finite number within +-kMaxLengthMm.
  bool finite(const std::string& path, double v) {
    if (!std::isfinite(v)) {
      fail(path, formatNumber(v) + " is not a finite number");
      return false;
    }
    if (std::abs(v) > kMaxLengthMm) {
      fail(path, formatNumber(v) + " is out of range (at most " + formatNumber(kMaxLengthMm) +
                     " in size)");
      return false;
    }
    return true;
  }
  bool positive(const std::string& path, double v) {
    if (!finite(path, v)) return false;
    if (!(v > 0.0)) {
      fail(path, formatNumber(v) + " must be > 0");
      return false;
    }
    return true;
  }
  // A dimension: > 0 and not below kMinLengthMm.
  bool length(const std::string& path, double v) {
    if (!positive(path, v)) return false;
    if (v < kMinLengthMm) {
      fail(path, formatNumber(v) + " is below the smallest length, " + formatNumber(kMinLengthMm) +
                     " mm");
      return false;
    }
    return true;
  }
  bool nonNegative(const std::string& path, double v) {
    if (!finite(path, v)) return false;
    if (v < 0.0) {
      fail(path, formatNumber(v) + " must be >= 0");
      return false;
    }
    return true;
  }
  bool formatVector(const std::string& path, const pb::Vec3& v, Vec3& out) {
    out = Vec3(v.x(), v.y(), v.z());
    return finite(path + ".x", v.x()) && finite(path + ".y", v.y()) && finite(path + ".z", v.z());
  }
  bool direction(const std::string& path, const pb::Vec3& v, Vec3& out) {
    if (!formatVector(path, v, out)) return false;
    const double l = glm::length(out);
    if (!(l > 1e-12)) {
      fail(path, "(" + formatNumber(out.x) + ", " + formatNumber(out.y) + ", " +
                     formatNumber(out.z) + ") is not a direction (zero length)");
      return false;
    }
    out /= l;
    return true;
  }

 private:
  std::string error_;
};

bool checkStock(Checker& c, const pb::Stock& s, Stock& out) {
  Vec3 shift(0.0);
  if (s.has_placement() &&
      !c.formatVector("stock.placement.translation_mm", s.placement().translation_mm(), shift)) {
    return false;
  }
  switch (s.shape_case()) {
    case pb::Stock::kBox: {
      BoxShape box;
      if (!c.formatVector("stock.box.min_mm", s.box().min_mm(), box.min_mm)) return false;
      if (!c.formatVector("stock.box.max_mm", s.box().max_mm(), box.max_mm)) return false;
      for (int k = 0; k < 3; ++k) {
        if (!(box.max_mm[k] - box.min_mm[k] >= kMinLengthMm)) {
          const std::string axis(1, "xyz"[k]);
          c.fail("stock.box.max_mm." + axis, formatNumber(box.max_mm[k]) +
                                                 " must be greater than min_mm." + axis + " (" +
                                                 formatNumber(box.min_mm[k]) + ")");
          return false;
        }
      }
      out = Stock(box).translated(shift);
      return true;
    }
    case pb::Stock::kCylinder: {
      const auto& m = s.cylinder();
      CylinderShape cyl;
      if (!c.formatVector("stock.cylinder.base_center_mm", m.base_center_mm(),
                          cyl.base_center_mm) ||
          !c.direction("stock.cylinder.axis", m.axis(), cyl.axis) ||
          !c.length("stock.cylinder.radius_mm", m.radius_mm()) ||
          !c.length("stock.cylinder.length_mm", m.length_mm())) {
        return false;
      }
      cyl.radius_mm = m.radius_mm();
      cyl.length_mm = m.length_mm();
      out = Stock(cyl).translated(shift);
      return true;
    }
    case pb::Stock::kTube: {
      const auto& m = s.tube();
      CylinderShape cyl;
      if (!c.formatVector("stock.tube.base_center_mm", m.base_center_mm(), cyl.base_center_mm) ||
          !c.direction("stock.tube.axis", m.axis(), cyl.axis) ||
          !c.length("stock.tube.outer_radius_mm", m.outer_radius_mm()) ||
          !c.length("stock.tube.inner_radius_mm", m.inner_radius_mm()) ||
          !c.length("stock.tube.length_mm", m.length_mm())) {
        return false;
      }
      if (!(m.inner_radius_mm() < m.outer_radius_mm())) {
        c.fail("stock.tube.inner_radius_mm", formatNumber(m.inner_radius_mm()) +
                                                 " must be less than outer_radius_mm (" +
                                                 formatNumber(m.outer_radius_mm()) + ")");
        return false;
      }
      cyl.radius_mm = m.outer_radius_mm();
      cyl.inner_radius_mm = m.inner_radius_mm();
      cyl.length_mm = m.length_mm();
      out = Stock(cyl).translated(shift);
      return true;
    }
    case pb::Stock::SHAPE_NOT_SET:
      break;
  }
  c.fail("stock", "has no shape (set box, cylinder or tube)");
  return false;
}

bool checkTool(Checker& c, const std::string& at, const pb::Tool& t, Tool& out) {
  const std::uint32_t id = t.id();
  switch (t.shape_case()) {
    case pb::Tool::kFlatEndMill: {
      const auto& m = t.flat_end_mill();
      const std::string p = at + ".flat_end_mill.";
      if (!c.length(p + "radius_mm", m.radius_mm()) || !c.length(p + "length_mm", m.length_mm()))
        return false;
      out = makeFlatEndMill(id, m.radius_mm(), m.length_mm());
      break;
    }
    case pb::Tool::kBallEndMill: {
      const auto& m = t.ball_end_mill();
      const std::string p = at + ".ball_end_mill.";
      if (!c.length(p + "radius_mm", m.radius_mm()) || !c.length(p + "length_mm", m.length_mm()))
        return false;
      out = makeBallEndMill(id, m.radius_mm(), m.length_mm());
      break;
    }
    case pb::Tool::kBullNoseEndMill: {
      const auto& m = t.bull_nose_end_mill();
      const std::string p = at + ".bull_nose_end_mill.";
      if (!c.length(p + "radius_mm", m.radius_mm()) ||
          !c.length(p + "corner_radius_mm", m.corner_radius_mm()) ||
          !c.length(p + "length_mm", m.length_mm()))
        return false;
      if (m.corner_radius_mm() > m.radius_mm()) {
        c.fail(p + "corner_radius_mm", formatNumber(m.corner_radius_mm()) +
                                           " must not exceed radius_mm (" +
                                           formatNumber(m.radius_mm()) + ")");
        return false;
      }
      out = makeBullNoseEndMill(id, m.radius_mm(), m.corner_radius_mm(), m.length_mm());
      break;
    }
    case pb::Tool::kTaperedEndMill: {
      const auto& m = t.tapered_end_mill();
      const std::string p = at + ".tapered_end_mill.";
      if (!c.length(p + "tip_radius_mm", m.tip_radius_mm()) ||
          !c.nonNegative(p + "half_angle_rad", m.half_angle_rad()) ||
          !c.length(p + "length_mm", m.length_mm()))
        return false;
      if (!(m.half_angle_rad() < 1.5)) {
        c.fail(p + "half_angle_rad",
               formatNumber(m.half_angle_rad()) + " must be below 1.5 (86 degrees)");
        return false;
      }
      out = makeTaperedEndMill(id, m.tip_radius_mm(), m.half_angle_rad(), m.length_mm());
      if (!c.finite(p + "length_mm", out.reachMm())) return false;
      break;
    }
    case pb::Tool::kTurningInsert: {
      const auto& m = t.turning_insert();
      const std::string p = at + ".turning_insert.";
      if (!c.length(p + "nose_radius_mm", m.nose_radius_mm()) ||
          !c.positive(p + "included_angle_rad", m.included_angle_rad()) ||
          !c.length(p + "edge_length_mm", m.edge_length_mm()) ||
          !c.length(p + "thickness_mm", m.thickness_mm()) ||
          !c.finite(p + "orientation_rad", m.orientation_rad()))
        return false;
      if (!(m.included_angle_rad() >= 0.01 && m.included_angle_rad() < std::numbers::pi)) {
        c.fail(p + "included_angle_rad",
               formatNumber(m.included_angle_rad()) + " must be in [0.01, pi)");
        return false;
      }
      out = makeTurningInsert(id, m.nose_radius_mm(), m.included_angle_rad(), m.edge_length_mm(),
                              m.thickness_mm(), m.orientation_rad());
      break;
    }
    case pb::Tool::kGrindingWheel: {
      const auto& m = t.grinding_wheel();
      const std::string p = at + ".grinding_wheel.";
      if (!c.length(p + "radius_mm", m.radius_mm()) || !c.length(p + "width_mm", m.width_mm()) ||
          !c.nonNegative(p + "edge_radius_mm", m.edge_radius_mm()))
        return false;
      if (m.edge_radius_mm() > 0.5 * m.width_mm() || m.edge_radius_mm() > m.radius_mm()) {
        c.fail(p + "edge_radius_mm", formatNumber(m.edge_radius_mm()) +
                                         " must not exceed half the width_mm nor the radius_mm");
        return false;
      }
      out = makeGrindingWheel(id, m.radius_mm(), m.width_mm(), m.edge_radius_mm());
      break;
    }
    case pb::Tool::kBroach: {
      const auto& m = t.broach();
      const std::string p = at + ".broach.teeth";
      if (m.teeth_size() == 0) {
        c.fail(p, "empty; a broach needs at least one tooth");
        return false;
      }
      std::vector<BroachToothShape> teeth;
      std::map<std::uint32_t, int> seen;
      for (int i = 0; i < m.teeth_size(); ++i) {
        const auto& tm = m.teeth(i);
        const std::string tp = p + "[" + std::to_string(i) + "]";
        if (auto [it, fresh] = seen.emplace(tm.tooth_id(), i); !fresh) {
          c.fail(tp + ".tooth_id", std::to_string(tm.tooth_id()) + " is already used by teeth[" +
                                       std::to_string(it->second) + "]");
          return false;
        }
        BroachToothShape tooth;
        tooth.tooth_id = tm.tooth_id();
        for (int j = 0; j < tm.profile_mm_size(); ++j) {
          const std::string vp = tp + ".profile_mm[" + std::to_string(j) + "]";
          if (!c.finite(vp + ".x", tm.profile_mm(j).x()) ||
              !c.finite(vp + ".y", tm.profile_mm(j).y()))
            return false;
          tooth.profile_mm.emplace_back(tm.profile_mm(j).x(), tm.profile_mm(j).y());
        }
        if (const std::string problem = simplePolygonProblem(tooth.profile_mm); !problem.empty()) {
          c.fail(tp + ".profile_mm", "is not a simple polygon: " + problem);
          return false;
        }
        if (!c.finite(tp + ".offset_along_cut_mm", tm.offset_along_cut_mm()) ||
            !c.length(tp + ".width_mm", tm.width_mm()))
          return false;
        tooth.offset_along_cut_mm = tm.offset_along_cut_mm();
        tooth.width_mm = tm.width_mm();
        teeth.push_back(std::move(tooth));
      }
      out = makeBroach(id, teeth);
      break;
    }
    case pb::Tool::SHAPE_NOT_SET:
      c.fail(at,
             "has no shape (set one of flat_end_mill, ball_end_mill, bull_nose_end_mill, "
             "tapered_end_mill, turning_insert, grinding_wheel, broach)");
      return false;
  }
  out.name = t.name();
  return true;
}

// The spindle axis of a revolving process: along a lattice axis (the revolved cut needs one).
Result<int> checkSpindleAxis(Checker& c, const std::string& at, bool has_axis,
                             const pb::Vec3& spindle_axis) {
  Vec3 axis(0.0);
  if (!has_axis) return Error{at + ".spindle_axis: missing"};
  if (!c.direction(at + ".spindle_axis", spindle_axis, axis)) return Error{c.error()};
  for (int k = 0; k < 3; ++k) {
    if (std::abs(std::abs(axis[k]) - 1.0) < 1e-12) return k;
  }
  return Error{at + ".spindle_axis: (" + formatNumber(axis.x) + ", " + formatNumber(axis.y) + ", " +
               formatNumber(axis.z) +
               ") is not along x, y or z (the revolved cut needs a lattice axis)"};
}

// A vibration: modes and samples, each checked by the kernel's own constructors.
Result<Vibration> checkVibration(const std::string& at, const pb::Vibration& v) {
  std::vector<VibrationMode> modes;
  for (int i = 0; i < v.modes_size(); ++i) {
    const pb::VibrationMode& m = v.modes(i);
    if (m.axis() > 2) {
      return Error{at + ".modes[" + std::to_string(i) + "].axis: " + std::to_string(m.axis()) +
                   " is not 0, 1 or 2 (x, y, z)"};
    }
    modes.push_back(
        {static_cast<int>(m.axis()), m.frequency_hz(), m.amplitude_um(), m.phase_rad()});
  }
  auto with_modes = Vibration::fromModes(std::move(modes));
  if (!with_modes) return Error{at + "." + with_modes.error().message};
  if (v.displacement_um_size() == 0) return with_modes;
  std::vector<Vec3> samples;
  for (const pb::Vec3& d : v.displacement_um()) samples.emplace_back(d.x(), d.y(), d.z());
  auto sampled = Vibration::fromDisplacement(std::move(samples), v.sample_rate_hz(), v.start_s());
  if (!sampled) return Error{at + "." + sampled.error().message};
  return Vibration::combined(*with_modes, *sampled);
}

// A patch's resolution, within the work bound; 0 keeps the default.
std::string checkPatch(const std::string& at, const pb::PatchSettings& patch, int& rows,
                       int& cols) {
  const std::uint64_t cells =
      std::uint64_t{std::max(patch.angles(), 1u)} * std::max(patch.axial_points(), 1u);
  if (patch.angles() > 100000 || patch.axial_points() > 1000000 || cells > 50000000) {
    return at + ".patch: " + std::to_string(patch.angles()) + " x " +
           std::to_string(patch.axial_points()) +
           " is larger than the limit (100000 angles, 1000000 axial points, 5e7 in all)";
  }
  if (patch.angles() > 0) rows = static_cast<int>(patch.angles());
  if (patch.axial_points() > 0) cols = static_cast<int>(patch.axial_points());
  return {};
}

// The tool a process names, which must be of one kind.
Result<const pb::Tool*> namedTool(const std::string& at, std::uint32_t id, const pb::Scene& msg,
                                  const std::map<std::uint32_t, int>& ids, pb::Tool::ShapeCase kind,
                                  const char* kind_name) {
  const auto tool = ids.find(id);
  if (tool == ids.end()) {
    return Error{at + ".tool_id: " + std::to_string(id) + " names no tool"};
  }
  const pb::Tool& t = msg.tools(tool->second);
  if (t.shape_case() != kind) {
    return Error{at + ".tool_id: " + std::to_string(id) + " is not a " + kind_name + " (tools[" +
                 std::to_string(tool->second) + "])"};
  }
  return &t;
}

// The pass of a revolving process (turning, grinding): the spindle along a lattice axis, rpm,
// feed (the schema's `feed_name`), radius, travel and time in range, the vibration's modes and
// samples valid, the patch within the work bound.
template <typename Message>
Result<RevolvingPass> checkRevolvingPass(Checker& c, const std::string& at, const Message& m,
                                         double feed, const char* feed_name) {
  RevolvingPass out;
  auto axis = checkSpindleAxis(c, at, m.has_spindle_axis(), m.spindle_axis());
  if (!axis) return axis.error();
  out.axis = *axis;
  if (!c.formatVector(at + ".spindle_axis_point_mm", m.spindle_axis_point_mm(),
                      out.axis_point_mm)) {
    return Error{c.error()};
  }
  const double rpm = m.spindle_rpm(), radius = m.finished_radius_mm();
  const double start = m.start_mm(), end = m.end_mm(), start_s = m.start_s();
  if (!c.positive(at + ".spindle_rpm", rpm) || !c.length(at + "." + feed_name, feed) ||
      !c.length(at + ".finished_radius_mm", radius) || !c.finite(at + ".start_mm", start) ||
      !c.finite(at + ".end_mm", end) || !c.finite(at + ".start_s", start_s)) {
    return Error{c.error()};
  }
  if (rpm > 1e6) return Error{at + ".spindle_rpm: " + formatNumber(rpm) + " is above 1e6"};
  if (start == end) {
    return Error{at + ".end_mm: " + formatNumber(end) + " equals start_mm: the pass has no length"};
  }
  if (std::abs(end - start) / feed > 1e7) {
    return Error{at + "." + feed_name + ": " + formatNumber(feed) +
                 " makes more than 1e7 revolutions over the pass"};
  }
  out.spindle_rpm = rpm;
  out.feed_mm_per_rev = feed;
  out.finished_radius_mm = radius;
  out.start_mm = start;
  out.end_mm = end;
  out.start_s = start_s;
  auto vibration = checkVibration(at + ".vibration", m.vibration());
  if (!vibration) return vibration.error();
  out.vibration = std::move(vibration).value();
  if (std::string p = checkPatch(at, m.patch(), out.patch_angles, out.patch_axial_points);
      !p.empty()) {
    return Error{p};
  }
  return out;
}

// A turning process: the tool a turning insert, the spindle along a lattice axis, the numbers in
// range, the vibration's modes and samples valid.
Result<TurningProcess> checkTurning(Checker& c, const std::string& at, const pb::Turning& t,
                                    const pb::Scene& msg, const std::map<std::uint32_t, int>& ids) {
  TurningProcess out;
  auto insert = namedTool(at, t.tool_id(), msg, ids, pb::Tool::kTurningInsert, "turning insert");
  if (!insert) return insert.error();
  out.tool_id = t.tool_id();
  out.nose_radius_mm = (*insert)->turning_insert().nose_radius_mm();
  auto pass = checkRevolvingPass(c, at, t, t.feed_mm_per_rev(), "feed_mm_per_rev");
  if (!pass) return pass.error();
  out.pass = std::move(pass).value();
  return out;
}

// A grinding traverse: the tool a grinding wheel (its width, edge radius and grit), otherwise
// as a turning pass.
Result<GrindingProcess> checkGrinding(Checker& c, const std::string& at, const pb::Grinding& g,
                                      const pb::Scene& msg,
                                      const std::map<std::uint32_t, int>& ids) {
  GrindingProcess out;
  auto wheel = namedTool(at, g.tool_id(), msg, ids, pb::Tool::kGrindingWheel, "grinding wheel");
  if (!wheel) return wheel.error();
  const pb::GrindingWheel& w = (*wheel)->grinding_wheel();
  out.tool_id = g.tool_id();
  out.wheel_width_mm = w.width_mm();
  out.edge_radius_mm = w.edge_radius_mm();
  const std::string gp = "tools[" + std::to_string(ids.at(g.tool_id())) + "].grinding_wheel.grit";
  const pb::GritTopography& grit = w.grit();
  if (!c.nonNegative(gp + ".rms_um", grit.rms_um()) ||
      !c.nonNegative(gp + ".axial_correlation_mm", grit.axial_correlation_mm()) ||
      !c.nonNegative(gp + ".circumferential_correlation_mm",
                     grit.circumferential_correlation_mm())) {
    return Error{c.error()};
  }
  if (grit.rms_um() > 1000)
    return Error{gp + ".rms_um: " + formatNumber(grit.rms_um()) + " is above 1000"};
  out.grit.seed = grit.seed();
  out.grit.rms_um = grit.rms_um();
  if (grit.axial_correlation_mm() > 0) {
    if (!c.length(gp + ".axial_correlation_mm", grit.axial_correlation_mm())) {
      return Error{c.error()};
    }
    out.grit.axial_correlation_mm = grit.axial_correlation_mm();
  }
  if (grit.circumferential_correlation_mm() > 0) {
    if (!c.length(gp + ".circumferential_correlation_mm", grit.circumferential_correlation_mm())) {
      return Error{c.error()};
    }
    out.grit.circumferential_correlation_mm = grit.circumferential_correlation_mm();
  }
  auto pass = checkRevolvingPass(c, at, g, g.traverse_mm_per_rev(), "traverse_mm_per_rev");
  if (!pass) return pass.error();
  out.pass = std::move(pass).value();
  return out;
}

// A broaching stroke: the tool a broach, the stroke and speed in range, each tooth's offset
// given (by tooth id, once) or drawn from the seed.
Result<BroachingProcess> checkBroaching(Checker& c, const std::string& at, const pb::Broaching& b,
                                        const pb::Scene& msg,
                                        const std::map<std::uint32_t, int>& ids) {
  BroachingProcess out;
  auto broach = namedTool(at, b.tool_id(), msg, ids, pb::Tool::kBroach, "broach");
  if (!broach) return broach.error();
  out.tool_id = b.tool_id();
  if (!b.has_start() || !b.start().has_position_mm())
    return Error{at + ".start.position_mm: missing"};
  if (!c.formatVector(at + ".start.position_mm", b.start().position_mm(),
                      out.motion.start.position_mm)) {
    return Error{c.error()};
  }
  if (b.start().has_axis() &&
      !c.direction(at + ".start.axis", b.start().axis(), out.motion.start.axis)) {
    return Error{c.error()};
  }
  if (!c.length(at + ".stroke_mm", b.stroke_mm()) ||
      !c.positive(at + ".speed_mm_per_s", b.speed_mm_per_s()) ||
      !c.finite(at + ".start_s", b.start_s()) ||
      !c.nonNegative(at + ".tooth_jitter_um", b.tooth_jitter_um())) {
    return Error{c.error()};
  }
  if (b.tooth_jitter_um() > 1000) {
    return Error{at + ".tooth_jitter_um: " + formatNumber(b.tooth_jitter_um()) +
                 " is above 1000 (offsets model micro vibrations)"};
  }
  out.motion.stroke_mm = b.stroke_mm();
  out.motion.speed_mm_per_s = b.speed_mm_per_s();
  out.motion.start_s = b.start_s();
  for (const pb::BroachTooth& t : (*broach)->broach().teeth()) {
    BroachToothShape shape;
    shape.tooth_id = t.tooth_id();
    for (const pb::Vec2& v : t.profile_mm()) shape.profile_mm.emplace_back(v.x(), v.y());
    shape.offset_along_cut_mm = t.offset_along_cut_mm();
    shape.width_mm = t.width_mm();
    out.teeth.push_back(std::move(shape));
  }
  // Offsets: explicit ones by tooth id, the rest drawn in tooth order (normal, Box-Muller on
  // mt19937_64's raw output, so every platform draws the same).
  std::map<std::uint32_t, Vec2> given;
  for (int i = 0; i < b.tooth_offsets_size(); ++i) {
    const pb::ToothOffset& o = b.tooth_offsets(i);
    const std::string op = at + ".tooth_offsets[" + std::to_string(i) + "]";
    const bool known =
        std::any_of(out.teeth.begin(), out.teeth.end(),
                    [&](const BroachToothShape& t) { return t.tooth_id == o.tooth_id(); });
    if (!known) {
      return Error{op + ".tooth_id: " + std::to_string(o.tooth_id()) +
                   " is no tooth of the broach"};
    }
    Vec2 v(o.offset_um().x(), o.offset_um().y());
    if (!c.finite(op + ".offset_um.x", v.x) || !c.finite(op + ".offset_um.y", v.y)) {
      return Error{c.error()};
    }
    if (std::abs(v.x) > 1000 || std::abs(v.y) > 1000) {
      return Error{op + ".offset_um: (" + formatNumber(v.x) + ", " + formatNumber(v.y) +
                   ") is above 1000 µm"};
    }
    if (!given.emplace(o.tooth_id(), v).second) {
      return Error{op + ".tooth_id: " + std::to_string(o.tooth_id()) + " is given twice"};
    }
  }
  std::mt19937_64 rng(b.jitter_seed());
  const auto uniform = [&rng] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  for (const BroachToothShape& t : out.teeth) {
    const double r = std::sqrt(-2.0 * std::log(uniform())), phi = 2 * std::numbers::pi * uniform();
    Vec2 drawn = b.tooth_jitter_um() * r * Vec2(std::cos(phi), std::sin(phi));
    const auto it = given.find(t.tooth_id);
    out.motion.tooth_offsets.push_back({t.tooth_id, it != given.end() ? it->second : drawn});
  }
  auto vibration = checkVibration(at + ".vibration", b.vibration());
  if (!vibration) return vibration.error();
  out.motion.vibration = std::move(vibration).value();
  if (std::string p = checkPatch(at, b.patch(), out.patch_rows, out.patch_cols); !p.empty()) {
    return Error{p};
  }
  return out;
}

}  // namespace

Result<Scene> sceneFromProto(const pb::Scene& msg) {
  Checker c;
  Scene scene;
  scene.name = msg.name();
  scene.description = msg.description();
  if (!msg.has_stock()) return Error{"stock: missing (a scene needs a box, cylinder or tube)"};
  if (!checkStock(c, msg.stock(), scene.stock)) return Error{c.error()};

  std::map<std::uint32_t, int> ids;
  for (int i = 0; i < msg.tools_size(); ++i) {
    const std::string at = "tools[" + std::to_string(i) + "]";
    const pb::Tool& t = msg.tools(i);
    if (t.id() == 0) return Error{at + ".id: 0 is reserved; give each tool an id of 1 or more"};
    if (auto [it, fresh] = ids.emplace(t.id(), i); !fresh) {
      return Error{at + ".id: " + std::to_string(t.id()) + " is already used by tools[" +
                   std::to_string(it->second) + "]"};
    }
    Tool tool;
    if (!checkTool(c, at, t, tool)) return Error{c.error()};
    scene.tools.push_back(std::move(tool));
  }

  for (int i = 0; i < msg.processes_size(); ++i) {
    const std::string at = "processes[" + std::to_string(i) + "]";
    const pb::Process& p = msg.processes(i);
    Process proc;
    proc.name = p.name();
    if (p.kind_case() == pb::Process::kTurning) {
      auto turning = checkTurning(c, at + ".turning", p.turning(), msg, ids);
      if (!turning) return turning.error();
      turning->pass.patch_name =
          p.turning().patch().name().empty() ? p.name() : p.turning().patch().name();
      proc.turning = std::move(turning).value();
      scene.processes.push_back(std::move(proc));
      continue;
    }
    if (p.kind_case() == pb::Process::kGrinding) {
      auto grinding = checkGrinding(c, at + ".grinding", p.grinding(), msg, ids);
      if (!grinding) return grinding.error();
      grinding->pass.patch_name =
          p.grinding().patch().name().empty() ? p.name() : p.grinding().patch().name();
      proc.grinding = std::move(grinding).value();
      scene.processes.push_back(std::move(proc));
      continue;
    }
    if (p.kind_case() == pb::Process::kBroaching) {
      auto broaching = checkBroaching(c, at + ".broaching", p.broaching(), msg, ids);
      if (!broaching) return broaching.error();
      broaching->patch_name =
          p.broaching().patch().name().empty() ? p.name() : p.broaching().patch().name();
      proc.broaching = std::move(broaching).value();
      scene.processes.push_back(std::move(proc));
      continue;
    }
    if (p.kind_case() != pb::Process::kToolpath) {
      return Error{at + ": has no kind (set toolpath, turning, broaching or grinding)"};
    }
    const pb::Toolpath& tp = p.toolpath();
    if (!ids.contains(tp.tool_id())) {
      std::string known;
      for (const auto& [id, index] : ids) known += (known.empty() ? "" : ", ") + std::to_string(id);
      return Error{at + ".toolpath.tool_id: " + std::to_string(tp.tool_id()) +
                   " names no tool (tool ids: " + (known.empty() ? "none" : known) + ")"};
    }
    proc.toolpath.tool_id = tp.tool_id();
    if (tp.poses_size() == 0) {
      return Error{at + ".toolpath.poses: empty; a toolpath needs at least one pose"};
    }
    Vec3 axis(0, 0, 1);
    proc.toolpath.poses.reserve(static_cast<std::size_t>(tp.poses_size()));
    for (int j = 0; j < tp.poses_size(); ++j) {
      const std::string pp = at + ".toolpath.poses[" + std::to_string(j) + "]";
      const pb::Pose& pose = tp.poses(j);
      if (!pose.has_position_mm()) return Error{pp + ".position_mm: missing"};
      Pose out;
      if (!c.formatVector(pp + ".position_mm", pose.position_mm(), out.position_mm))
        return Error{c.error()};
      if (pose.has_axis() && !c.direction(pp + ".axis", pose.axis(), axis)) return Error{c.error()};
      out.axis = axis;
      proc.toolpath.poses.push_back(out);
    }
    scene.processes.push_back(std::move(proc));
  }

  const pb::SimulationSettings& s = msg.settings();
  if (s.resolution_mm() != 0.0) {
    if (!c.positive("settings.resolution_mm", s.resolution_mm())) return Error{c.error()};
    if (const std::string problem = resolutionProblem(s.resolution_mm()); !problem.empty()) {
      return Error{"settings.resolution_mm: " + problem};
    }
    scene.settings.resolution_mm = s.resolution_mm();
  }
  if (!c.formatVector("settings.grid_offset_cells", s.grid_offset_cells(),
                      scene.settings.grid_offset_cells))
    return Error{c.error()};
  for (int k = 0; k < 3; ++k) {
    const double o = scene.settings.grid_offset_cells[k];
    if (!(o >= 0.0 && o < 1.0)) {
      return Error{"settings.grid_offset_cells." + std::string(1, "xyz"[k]) + ": " +
                   formatNumber(o) + " is outside [0, 1)"};
    }
  }
  if (!c.finite("settings.merge_tolerance_mm", s.merge_tolerance_mm()) ||
      !c.nonNegative("settings.axis_tolerance_mm", s.axis_tolerance_mm()))
    return Error{c.error()};
  scene.settings.merge_tolerance_mm = s.merge_tolerance_mm();
  scene.settings.axis_tolerance_mm = s.axis_tolerance_mm();
  return scene;
}

Result<Scene> loadSceneJson(std::string_view json) {
  pb::Scene msg;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &msg, options);
  if (!status.ok()) {
    return Error{"scene JSON does not match dextwin.v1.Scene: " + std::string(status.message())};
  }
  return sceneFromProto(msg);
}

Result<Scene> loadSceneFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open the scene file"};
  std::ostringstream text;
  text << in.rdbuf();
  auto scene = loadSceneJson(text.str());
  if (!scene) return Error{path + ": " + scene.error().message};
  return scene;
}

}  // namespace dextwin::sim
