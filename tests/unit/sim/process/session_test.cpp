// Session: live samples cut the model as the offline run of the same samples does, a refused
// batch changes nothing, sequences are applied once, and the version rises with every change.
#include "dextwin/sim/process/session.h"
#include "dextwin/sim/process/recording.h"

#include "dextwin/sim/kernel/volume.h"
#include "exact_solid.h"
#include "scene_runs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

namespace dextwin::sim {
namespace {

constexpr double kH = 0.25;  // mm: coarse enough for a fast test, fine enough for the pocket

SessionOptions options(double h = kH) {
  SessionOptions o;
  o.resolution_mm = h;
  return o;
}

double removedMm3(const Session& s) {
  return s.simulation().stock_volume.mean_mm3 - measureVolume(s.model()).mean_mm3;
}

std::vector<SampleBatch> record(const Scene& scene, std::size_t batch_samples) {
  RecordOptions o;
  o.batch_samples = batch_samples;
  auto batches = recordScene(scene, o);
  EXPECT_TRUE(batches.ok()) << (batches.ok() ? "" : batches.error().message);
  return std::move(batches).value();
}

// The scene whose toolpath is the recorded samples: what `dextwin simulate` makes of them.
Scene offlineSceneOf(const Scene& scene, const std::vector<SampleBatch>& batches) {
  Scene offline = scene;
  offline.processes.clear();
  Process p;
  p.name = "recorded";
  p.toolpath.tool_id = batches.front().trajectory.front().tool_id;
  for (const SampleBatch& b : batches)
    for (const TrajectorySample& s : b.trajectory)
      p.toolpath.poses.push_back({s.position_mm, s.axis.value_or(Vec3(0, 0, 1))});
  offline.processes.push_back(p);
  return offline;
}

Session stream(const Scene& scene, const std::vector<SampleBatch>& batches) {
  auto session = Session::create(scene, options());
  EXPECT_TRUE(session.ok()) << (session.ok() ? "" : session.error().message);
  for (const SampleBatch& b : batches) {
    const BatchOutcome o = session->apply(b);
    EXPECT_TRUE(o.accepted) << o.field << ": " << o.reason;
  }
  session->finishPaths();
  return std::move(session).value();
}

TEST(Recording, SamplesThePathAtTheFeedAndEndsOnItsLastPose) {
  const Scene scene = loadScene("pocket.json");
  RecordOptions o;
  o.rate_hz = 2000;
  o.feed_mm_per_min = 3000;  // 50 mm/s: 0.025 mm between samples
  o.batch_samples = 100;
  auto batches = recordScene(scene, o);
  ASSERT_TRUE(batches.ok()) << batches.error().message;
  const std::vector<Pose>& poses = scene.processes[0].toolpath.poses;
  double length = 0;
  for (std::size_t i = 1; i < poses.size(); ++i)
    length += glm::length(poses[i].position_mm - poses[i - 1].position_mm);
  std::size_t n = 0;
  for (const SampleBatch& b : *batches) n += b.trajectory.size();
  // One sample every 0.025 mm of the path, and the last pose.
  EXPECT_NEAR(static_cast<double>(n), length / 0.025 + 1, 1.0);
  EXPECT_EQ(batches->size(), (n + 99) / 100);
  EXPECT_EQ(batches->front().sequence, 1u);
  EXPECT_EQ(batches->back().sequence, batches->size());
  const TrajectorySample& last = batches->back().trajectory.back();
  EXPECT_EQ(last.position_mm, poses.back().position_mm);
  EXPECT_EQ(last.time_ns, static_cast<std::int64_t>(n - 1) * 500000);  // 0.5 ms apart
  // Consecutive samples are 0.025 mm apart along a segment.
  const auto& t = batches->front().trajectory;
  EXPECT_NEAR(glm::length(t[1].position_mm - t[0].position_mm), 0.025, 1e-12);

  o.rate_hz = 0;
  auto bad = recordScene(scene, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("rate_hz: 0"), std::string::npos);
}

// A turning pass is recorded at its own spindle speed and feed: the nose centre on the finished
// radius plus the nose radius, the spindle angle rising 2 pi a revolution, and its vibration as
// displacement series that tile the batches' time without gaps; streamed, it removes what the
// offline pass removes (to 1e-12 relative: the same revolved cuts, measured equal here).
TEST(Recording, TurningPassesCarryTheSpindleAngleAndTheirVibration) {
  const Scene scene = loadScene("turning.json");
  const TurningProcess& t = *scene.processes[0].turning;
  RecordOptions o;
  o.rate_hz = 2000;
  o.vibration_rate_hz = 10000;
  auto batches = recordScene(scene, o);
  ASSERT_TRUE(batches.ok()) << batches.error().message;
  const double rev_s = 60.0 / t.pass.spindle_rpm;
  // A revolution of dwell, the feed, a revolution of dwell.
  const double duration_s =
      rev_s + std::abs(t.pass.end_mm - t.pass.start_mm) / t.pass.feed_mm_per_rev * rev_s + rev_s;
  std::size_t n = 0;
  for (const SampleBatch& b : *batches) n += b.trajectory.size();
  EXPECT_EQ(n, static_cast<std::size_t>(std::ceil(duration_s * 2000)) + 1);
  const TrajectorySample& first = batches->front().trajectory.front();
  const TrajectorySample& later = batches->at(1).trajectory[50];  // 75 ms in: feeding
  ASSERT_TRUE(first.spindle_angle_rad && later.spindle_angle_rad);
  EXPECT_NEAR(*later.spindle_angle_rad - *first.spindle_angle_rad,
              2 * std::numbers::pi * 0.075 / rev_s, 1e-9);
  EXPECT_NEAR(first.position_mm.x, t.pass.finished_radius_mm + t.nose_radius_mm, 1e-12);
  EXPECT_NEAR(
      later.position_mm.z - first.position_mm.z,
      (t.pass.end_mm > t.pass.start_mm ? 1 : -1) * t.pass.feed_mm_per_rev * (0.075 - rev_s) / rev_s,
      1e-9);

  // The scene's two modes are radial (x): one series a batch, 5 values per trajectory sample, each
  // the pass's displacement at its time, the blocks back to back.
  std::int64_t next_ns = 0;
  for (const SampleBatch& b : *batches) {
    ASSERT_EQ(b.vibration.size(), 1u);
    const VibrationSeries& v = b.vibration[0];
    EXPECT_EQ(v.axis, 0);
    EXPECT_EQ(v.kind, VibrationQuantity::DisplacementUm);
    EXPECT_EQ(v.start_time_ns, b.trajectory.front().time_ns);
    EXPECT_EQ(v.start_time_ns, next_ns);
    next_ns =
        v.start_time_ns + std::llround(1e9 * static_cast<double>(v.values.size()) / v.rate_hz);
    const double t_s = 1e-9 * static_cast<double>(v.start_time_ns) + 3 / v.rate_hz - rev_s;
    EXPECT_NEAR(v.values[3], t.pass.vibration.displacementUm(t.pass.start_s + t_s).x, 1e-9);
  }
  // The last block ends a sample interval after the last sample (the pass ends inside it).
  EXPECT_NEAR(static_cast<double>(next_ns),
              static_cast<double>(batches->back().trajectory.back().time_ns + 500000), 500000.0);

  // Streamed into a session, the pass removes what the offline pass removes.
  auto live = Session::create(scene, options());
  ASSERT_TRUE(live.ok());
  for (const SampleBatch& b : *batches) {
    const BatchOutcome outcome = live->apply(b);
    ASSERT_TRUE(outcome.accepted) << outcome.field << ": " << outcome.reason;
  }
  EXPECT_NEAR(static_cast<double>(live->vibrationValues()), static_cast<double>(n * 5), 5.0);
  const Simulation offline = run(scene, kH);
  const double offline_mm3 = offline.stock_volume.mean_mm3 - measureVolume(offline.model).mean_mm3;
  EXPECT_NEAR(removedMm3(*live) / offline_mm3, 1.0, 1e-12);
}

// The grinding scene's traverses (three wheels on three zones, 5 mm a revolution) recorded and
// streamed remove what the offline passes remove (with the recording's dwell revolutions; equal
// to 1e-12 relative at h = 0.25).
TEST(Recording, GrindingTraversesStreamAsTheOfflinePasses) {
  const Scene scene = loadScene("grinding.json");
  auto batches = recordScene(scene, RecordOptions{});
  ASSERT_TRUE(batches.ok()) << batches.error().message;
  auto live = Session::create(scene, options());
  ASSERT_TRUE(live.ok());
  for (const SampleBatch& b : *batches) {
    const BatchOutcome outcome = live->apply(b);
    ASSERT_TRUE(outcome.accepted) << outcome.field << ": " << outcome.reason;
  }
  const Simulation offline = run(scene, kH);
  const double offline_mm3 = offline.stock_volume.mean_mm3 - measureVolume(offline.model).mean_mm3;
  ASSERT_GT(offline_mm3, 0.0);
  EXPECT_NEAR(removedMm3(*live) / offline_mm3, 1.0, 1e-12);
}

// The pocket streamed as 2 kHz samples in batches of 100 cuts what the offline run of the same
// samples cuts (volume to 1e-9 relative), within the kernel's error of the exact answer.
TEST(Session, StreamedSamplesCutWhatTheOfflineRunOfThemCuts) {
  const Scene scene = loadScene("pocket.json");
  const std::vector<SampleBatch> batches = record(scene, 100);
  const Session live = stream(scene, batches);
  const Simulation offline = run(offlineSceneOf(scene, batches), kH);
  const double offline_mm3 = offline.stock_volume.mean_mm3 - measureVolume(offline.model).mean_mm3;
  EXPECT_NEAR(removedMm3(live) / offline_mm3, 1.0, 1e-9);
  // The pocket's exact answer to the kernel's accuracy at h = 0.25 (the path's corners are
  // sampled, not exact: within a sample spacing).
  EXPECT_NEAR(removedMm3(live) / kPocketRemovedMm3, 1.0, 2e-4);
  // Records: one per final chord (merged as offline), not one per batch.
  EXPECT_LE(live.model().cutRecords().size(), offline.model.cutRecords().size() + 2);
}

// How samples are cut into batches does not change the model.
TEST(Session, BatchSizeDoesNotChangeTheModel) {
  const Scene scene = loadScene("pocket.json");
  const double seven = removedMm3(stream(scene, record(scene, 7)));
  const double hundred = removedMm3(stream(scene, record(scene, 100)));
  const double big = removedMm3(stream(scene, record(scene, 10000)));
  EXPECT_NEAR(seven / hundred, 1.0, 1e-9);
  EXPECT_NEAR(big / hundred, 1.0, 1e-9);
}

// The model keeps up with the tool: after each batch the open chord is cut to the newest sample.
TEST(Session, EveryBatchCutsUpToItsNewestSample) {
  const Scene scene = loadScene("pocket.json");
  const std::vector<SampleBatch> batches = record(scene, 100);
  auto session = Session::create(scene, options());
  ASSERT_TRUE(session.ok());
  std::uint64_t version = session->version();
  double removed = 0;
  for (std::size_t i = 0; i < 40; ++i) {  // the first straight pass, x 20 -> 80 on y = 20
    const BatchOutcome o = session->apply(batches[i]);
    ASSERT_TRUE(o.accepted) << o.reason;
    EXPECT_EQ(o.version, version + 1);
    version = o.version;
    const double now = removedMm3(*session);
    EXPECT_GT(now, removed) << "batch " << i;
    removed = now;
  }
  // 40 batches of 100 samples at 0.025 mm: the tool is at x = 20 + 99.975 mm ... past the end of
  // the first pass (60 mm), so the whole pass is cut: 10 mm deep, the slot of a 10 mm cutter
  // over 60 mm plus its round ends (pi 25), as the exact answer has it per pass.
  const double pass_mm3 = 10.0 * (10.0 * 60.0 + std::numbers::pi * 25.0);
  EXPECT_GT(removed, pass_mm3 * 0.99);
}

TEST(Session, ARefusedBatchChangesNothingAndNamesTheSample) {
  const Scene scene = loadScene("pocket.json");
  std::vector<SampleBatch> batches = record(scene, 100);
  auto session = Session::create(scene, options());
  ASSERT_TRUE(session.ok());
  ASSERT_TRUE(session->apply(batches[0]).accepted);
  const double removed = removedMm3(*session);
  const std::uint64_t version = session->version();
  const std::size_t records = session->model().cutRecords().size();

  struct Case {
    const char* what;
    std::function<void(SampleBatch&)> spoil;
    std::int64_t index;
    const char* field;
    const char* reason;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {"unknown tool", [](SampleBatch& b) { b.trajectory[7].tool_id = 9; }, 7,
       "trajectory[7].tool_id", "9 names no tool"},
      {"NaN position", [&](SampleBatch& b) { b.trajectory[3].position_mm.y = nan; }, 3,
       "trajectory[3].position_mm", "is not finite"},
      {"beyond reach", [](SampleBatch& b) { b.trajectory[5].position_mm.x = 1e6; }, 5,
       "trajectory[5].position_mm", "beyond the stock's reach"},
      {"time backwards", [](SampleBatch& b) { b.trajectory[9].time_ns = 0; }, 9,
       "trajectory[9].time_ns", "before the previous sample of tool 1"},
      {"not a unit axis", [](SampleBatch& b) { b.trajectory[2].axis = Vec3(0, 0, 2); }, 2,
       "trajectory[2].axis", "(0, 0, 2) is not a unit vector"},
      {"vibration rate",
       [](SampleBatch& b) {
         b.vibration.push_back({1, 0, VibrationQuantity::DisplacementUm, 0, 0.0, {1.0}});
       },
       -1, "vibration[0].rate_hz", "0 must be > 0"},
      {"vibration value",
       [&](SampleBatch& b) {
         b.vibration.push_back({1, 2, VibrationQuantity::DisplacementUm, 0, 50000, {1.0, nan}});
       },
       -1, "vibration[0].values[1]", "nan is not finite"},
      {"vibration axis",
       [](SampleBatch& b) {
         b.vibration.push_back({1, 3, VibrationQuantity::AccelerationMS2, 0, 50000, {1.0}});
       },
       -1, "vibration[0].axis", "3 is not 0, 1 or 2"},
      {"sequence gap", [](SampleBatch& b) { b.sequence = 5; }, -1, "sequence",
       "5 leaves a gap: producer \"recording\" is at 1, so 2 comes next"},
  };
  for (const Case& c : cases) {
    SampleBatch b = batches[1];
    c.spoil(b);
    const BatchOutcome o = session->apply(b);
    EXPECT_FALSE(o.accepted) << c.what;
    EXPECT_EQ(o.first_rejected_index, c.index) << c.what;
    EXPECT_EQ(o.field, c.field) << c.what;
    EXPECT_NE(o.reason.find(c.reason), std::string::npos) << c.what << ": " << o.reason;
    EXPECT_EQ(o.version, version) << c.what;
    EXPECT_EQ(removedMm3(*session), removed) << c.what;
    EXPECT_EQ(session->model().cutRecords().size(), records) << c.what;
  }
  // The good batch still goes in after the refusals.
  const BatchOutcome ok = session->apply(batches[1]);
  EXPECT_TRUE(ok.accepted) << ok.reason;
  EXPECT_EQ(ok.version, version + 1);
  EXPECT_GT(removedMm3(*session), removed);
}

TEST(Session, ABatchSeenBeforeIsAcknowledgedAndNotAppliedAgain) {
  const Scene scene = loadScene("pocket.json");
  const std::vector<SampleBatch> batches = record(scene, 100);
  auto session = Session::create(scene, options());
  ASSERT_TRUE(session.ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(session->apply(batches[i]).accepted);
  const std::uint64_t version = session->version();
  const std::uint64_t samples = session->trajectorySamples();
  for (int i = 0; i < 3; ++i) {
    const BatchOutcome again = session->apply(batches[i]);
    EXPECT_TRUE(again.accepted);
    EXPECT_TRUE(again.duplicate);
    EXPECT_EQ(again.sequence, batches[i].sequence);
    EXPECT_EQ(again.version, version);
  }
  EXPECT_EQ(session->trajectorySamples(), samples);
  EXPECT_EQ(session->producerSequences().at("recording"), 3u);
  // A second producer has its own sequence.
  SampleBatch other = batches[3];
  other.producer_id = "second";
  other.sequence = 40;
  EXPECT_TRUE(session->apply(other).accepted);
  EXPECT_EQ(session->producerSequences().at("second"), 40u);
}

// The scene's own processes run through the same session: what simulate() reports.
TEST(Session, RunsTheScenesProcessesAsSimulateDoes) {
  const Scene scene = loadScene("pocket.json");
  auto session = Session::create(scene, options());
  ASSERT_TRUE(session.ok());
  ASSERT_TRUE(session->runProcesses().ok());
  EXPECT_EQ(session->version(), 1u);
  const Simulation offline = run(scene, kH);
  EXPECT_EQ(measureVolume(session->model()).mean_mm3, measureVolume(offline.model).mean_mm3);
  EXPECT_FALSE(session->runProcesses().ok());  // once
  const MeshUpdateStats mesh = session->updateMesh();
  EXPECT_GT(mesh.chunks_visited, 0u);
  EXPECT_FALSE(session->snapshot()->chunks.empty());
}

// Samples of the turning scene's insert for turns [turn0, turn1] at 200 a revolution, the nose
// on the finished radius, feeding along the pass.
SampleBatch turningSamples(const TurningProcess& t, double turn0, double turn1,
                           std::uint64_t sequence) {
  SampleBatch batch;
  batch.producer_id = "lathe";
  batch.sequence = sequence;
  const double rev_s = 60.0 / t.pass.spindle_rpm;
  const double r = t.pass.finished_radius_mm + t.nose_radius_mm;
  for (int i = static_cast<int>(std::lround(turn0 * 200)); i <= std::lround(turn1 * 200); ++i) {
    const double turns = i / 200.0;
    const double z = t.pass.start_mm - t.pass.feed_mm_per_rev * turns;
    batch.trajectory.push_back({static_cast<std::int64_t>(std::llround(turns * rev_s * 1e9)),
                                t.tool_id, Vec3(r, 0, z), std::nullopt,
                                2 * std::numbers::pi * turns});
  }
  return batch;
}

// A turning insert's samples with spindle angles cut the live revolved path on the scene's
// spindle axis; without a turning process for the tool the spindle axis is unknown: refused.
TEST(Session, SpindleSamplesTurnOnTheScenesSpindleAxis) {
  const Scene scene = loadScene("turning.json");
  const TurningProcess& t = *scene.processes[0].turning;
  auto session = Session::create(scene, options(0.2));
  ASSERT_TRUE(session.ok());
  const BatchOutcome o = session->apply(turningSamples(t, 0, 2, 1));
  ASSERT_TRUE(o.accepted) << o.field << ": " << o.reason;
  EXPECT_GT(o.cut.interval_updates, 0u);
  // Two turns at 0.14 mm a turn take the stock's 0.5 mm allowance off a ring of the face.
  EXPECT_GT(removedMm3(*session), 0.0);

  // Without its angle a spindle tool's sample is refused, and so is a sample at the same time.
  SampleBatch angleless = turningSamples(t, 2.005, 2.1, 2);
  angleless.trajectory[4].spindle_angle_rad.reset();
  const BatchOutcome missing = session->apply(angleless);
  EXPECT_FALSE(missing.accepted);
  EXPECT_EQ(missing.first_rejected_index, 4);
  EXPECT_EQ(missing.field, "trajectory[4].spindle_angle_rad");
  SampleBatch again = turningSamples(t, 2.005, 2.1, 2);
  again.trajectory[3].time_ns = again.trajectory[2].time_ns;
  const BatchOutcome same_time = session->apply(again);
  EXPECT_FALSE(same_time.accepted);
  EXPECT_EQ(same_time.field, "trajectory[3].time_ns");
  EXPECT_TRUE(session->apply(turningSamples(t, 2.005, 2.1, 2)).accepted);

  Scene no_process = scene;
  no_process.processes.clear();
  auto bare = Session::create(no_process, options(0.2));
  ASSERT_TRUE(bare.ok());
  const BatchOutcome refused = bare->apply(turningSamples(t, 0, 1, 1));
  EXPECT_FALSE(refused.accepted);
  EXPECT_EQ(refused.first_rejected_index, 0);
  EXPECT_EQ(refused.field, "trajectory[0].tool_id");
  EXPECT_NE(refused.reason.find("no turning or grinding process"), std::string::npos);
}

}  // namespace
}  // namespace dextwin::sim
