// Sample loading: batches survive binary and JSON field by field, the JSON mapping is protobuf's
// (camelCase, 64-bit integers as strings), each structural fault is refused with its field path,
// oversized and malformed input is refused with the sizes, and acknowledgements carry every field.
#include "dextwin/sim/scene/sample_load.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "dextwin/v1/samples.pb.h"

namespace dextwin::sim {
namespace {

// Three samples (axis and spindle angle each present and absent, a spindle angle of exactly 0
// and -0, extreme integers) and two series of each kind.
SampleBatch exampleBatch() {
  SampleBatch b;
  b.producer_id = "cell-7/lathe \xc3\xa9";  // UTF-8
  b.sequence = 18446744073709551615ull;
  TrajectorySample s0;
  s0.time_ns = 1'000'000;
  s0.tool_id = 1;
  s0.position_mm = Vec3(1.5, -2.25, 1e-300);
  s0.axis = Vec3(0.0, 0.6, 0.8);
  TrajectorySample s1;
  s1.time_ns = std::numeric_limits<std::int64_t>::min();
  s1.tool_id = 4294967295u;
  s1.position_mm = Vec3(-0.0, 123456.789, -7.0);
  s1.spindle_angle_rad = 0.0;  // present although zero
  TrajectorySample s2;
  s2.time_ns = std::numeric_limits<std::int64_t>::max();
  s2.tool_id = 5;
  s2.position_mm = Vec3(10.0, 0.0, 2.5);
  s2.axis = Vec3(1.0, 0.0, 0.0);
  s2.spindle_angle_rad = -12.566370614359172;
  b.trajectory = {s0, s1, s2};
  VibrationSeries v0;
  v0.sensor_id = 3;
  v0.axis = 0;
  v0.kind = VibrationQuantity::DisplacementUm;
  v0.start_time_ns = -5;
  v0.rate_hz = 25600.0;
  v0.values = {0.5, -1.25, 0.0, 3e-9};
  VibrationSeries v1;
  v1.sensor_id = 0;
  v1.axis = 2;
  v1.kind = VibrationQuantity::AccelerationMS2;
  v1.start_time_ns = 1'000'000'000;
  v1.rate_hz = 0.1;
  v1.values = {9.81};
  b.vibration = {v0, v1};
  return b;
}

// Exact equality, field by field (bit patterns for doubles, so -0 differs from 0).
void expectSameBits(double a, double b, const std::string& what) {
  EXPECT_EQ(a, b) << what;
  EXPECT_EQ(std::signbit(a), std::signbit(b)) << what;
}

void expectSameVec(const Vec3& a, const Vec3& b, const std::string& what) {
  for (int k = 0; k < 3; ++k) expectSameBits(a[k], b[k], what + "[" + std::to_string(k) + "]");
}

void expectSameBatch(const SampleBatch& a, const SampleBatch& b) {
  EXPECT_EQ(a.producer_id, b.producer_id);
  EXPECT_EQ(a.sequence, b.sequence);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    SCOPED_TRACE("trajectory[" + std::to_string(i) + "]");
    const TrajectorySample& x = a.trajectory[i];
    const TrajectorySample& y = b.trajectory[i];
    EXPECT_EQ(x.time_ns, y.time_ns);
    EXPECT_EQ(x.tool_id, y.tool_id);
    expectSameVec(x.position_mm, y.position_mm, "position_mm");
    ASSERT_EQ(x.axis.has_value(), y.axis.has_value());
    if (x.axis) expectSameVec(*x.axis, *y.axis, "axis");
    ASSERT_EQ(x.spindle_angle_rad.has_value(), y.spindle_angle_rad.has_value());
    if (x.spindle_angle_rad) {
      expectSameBits(*x.spindle_angle_rad, *y.spindle_angle_rad, "spindle_angle_rad");
    }
  }
  ASSERT_EQ(a.vibration.size(), b.vibration.size());
  for (std::size_t i = 0; i < a.vibration.size(); ++i) {
    SCOPED_TRACE("vibration[" + std::to_string(i) + "]");
    const VibrationSeries& x = a.vibration[i];
    const VibrationSeries& y = b.vibration[i];
    EXPECT_EQ(x.sensor_id, y.sensor_id);
    EXPECT_EQ(x.axis, y.axis);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.start_time_ns, y.start_time_ns);
    expectSameBits(x.rate_hz, y.rate_hz, "rate_hz");
    ASSERT_EQ(x.values.size(), y.values.size());
    for (std::size_t j = 0; j < x.values.size(); ++j) {
      expectSameBits(x.values[j], y.values[j], "values[" + std::to_string(j) + "]");
    }
  }
}

// Success when `r` failed with exactly `message`.
::testing::AssertionResult failsWith(const Result<SampleBatch>& r, const std::string& message) {
  if (r.ok()) return ::testing::AssertionFailure() << "accepted; expected \"" << message << "\"";
  if (r.error().message != message) {
    return ::testing::AssertionFailure()
           << "message \"" << r.error().message << "\"; expected \"" << message << "\"";
  }
  return ::testing::AssertionSuccess();
}

TEST(SampleLoad, BinaryRoundTripKeepsEveryField) {
  const SampleBatch batch = exampleBatch();
  const std::string bytes = serializeSampleBatch(batch);
  const auto back = parseSampleBatch(bytes);
  ASSERT_TRUE(back.ok()) << back.error().message;
  expectSameBatch(batch, *back);
  // The values as they stand, not just "equal to the input".
  EXPECT_EQ(back->producer_id, "cell-7/lathe \xc3\xa9");
  EXPECT_EQ(back->sequence, 18446744073709551615ull);
  EXPECT_EQ(back->trajectory[1].time_ns, std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(back->trajectory[1].tool_id, 4294967295u);
  EXPECT_FALSE(back->trajectory[1].axis.has_value());
  ASSERT_TRUE(back->trajectory[1].spindle_angle_rad.has_value());
  EXPECT_EQ(*back->trajectory[1].spindle_angle_rad, 0.0);
  EXPECT_FALSE(back->trajectory[0].spindle_angle_rad.has_value());
  ASSERT_TRUE(back->trajectory[0].axis.has_value());
  EXPECT_EQ(back->trajectory[0].axis->y, 0.6);
  EXPECT_EQ(back->trajectory[0].position_mm.z, 1e-300);
  EXPECT_EQ(back->trajectory[2].spindle_angle_rad.value_or(0.0), -12.566370614359172);
  EXPECT_EQ(back->vibration[0].kind, VibrationQuantity::DisplacementUm);
  EXPECT_EQ(back->vibration[1].kind, VibrationQuantity::AccelerationMS2);
  EXPECT_EQ(back->vibration[1].axis, 2);
  EXPECT_EQ(back->vibration[0].values[3], 3e-9);

  // Absent stays absent on the wire too (proto3 presence), present-but-zero stays present.
  dextwin::v1::SampleBatch msg;
  ASSERT_TRUE(msg.ParseFromString(bytes));
  ASSERT_EQ(msg.trajectory_size(), 3);
  EXPECT_TRUE(msg.trajectory(0).has_axis());
  EXPECT_FALSE(msg.trajectory(0).has_spindle_angle_rad());
  EXPECT_FALSE(msg.trajectory(1).has_axis());
  EXPECT_TRUE(msg.trajectory(1).has_spindle_angle_rad());
  EXPECT_TRUE(msg.trajectory(1).has_position_mm());
  EXPECT_EQ(msg.vibration(1).kind(), dextwin::v1::VibrationSeries::ACCELERATION_M_S2);

  // samplesFromProto on the message gives the same batch.
  const auto direct = samplesFromProto(msg);
  ASSERT_TRUE(direct.ok()) << direct.error().message;
  expectSameBatch(batch, *direct);
}

TEST(SampleLoad, EmptyBytesAreAnEmptyBatch) {
  const auto empty = parseSampleBatch("");
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  EXPECT_EQ(empty->producer_id, "");
  EXPECT_EQ(empty->sequence, 0u);
  EXPECT_TRUE(empty->trajectory.empty());
  EXPECT_TRUE(empty->vibration.empty());
  EXPECT_EQ(serializeSampleBatch(SampleBatch{}), "");
}

TEST(SampleLoad, JsonRoundTripKeepsEveryField) {
  SampleBatch batch = exampleBatch();
  batch.trajectory[1].position_mm.x = 0.0;  // JSON reads -0 as 0 (below)
  const std::string json = sampleBatchJson(batch);
  const auto back = loadSampleBatchJson(json);
  ASSERT_TRUE(back.ok()) << back.error().message << "\n" << json;
  expectSameBatch(batch, *back);
}

// Protobuf's JSON parser (3.21) reads -0 as 0, although its printer writes "-0": through JSON a
// zero loses its sign (binary keeps it). Nothing in the engine tells them apart.
TEST(SampleLoad, JsonTurnsMinusZeroIntoZero) {
  SampleBatch batch;
  TrajectorySample s;
  s.position_mm = Vec3(-0.0, 1.0, 2.0);
  s.spindle_angle_rad = -0.0;
  batch.trajectory = {s};
  const std::string json = sampleBatchJson(batch);
  EXPECT_EQ(json, R"({"trajectory":[{"positionMm":{"x":-0,"y":1,"z":2},"spindleAngleRad":-0}]})");
  const auto back = loadSampleBatchJson(json);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->trajectory.size(), 1u);
  EXPECT_FALSE(std::signbit(back->trajectory[0].position_mm.x));
  ASSERT_TRUE(back->trajectory[0].spindle_angle_rad.has_value());
  EXPECT_EQ(*back->trajectory[0].spindle_angle_rad, 0.0);
  EXPECT_FALSE(std::signbit(*back->trajectory[0].spindle_angle_rad));
  const auto binary = parseSampleBatch(serializeSampleBatch(batch));
  ASSERT_TRUE(binary.ok()) << binary.error().message;
  EXPECT_TRUE(std::signbit(binary->trajectory[0].position_mm.x));
  EXPECT_TRUE(std::signbit(binary->trajectory[0].spindle_angle_rad.value_or(1.0)));
}

// What a person writes: camelCase names, 64-bit integers as strings (or numbers), enums by name.
TEST(SampleLoad, HandWrittenJsonMapsOntoTheBatch) {
  const auto batch = loadSampleBatchJson(R"({
    "producerId": "lathe-2",
    "sequence": "18446744073709551615",
    "trajectory": [
      {"timeNs": "-9223372036854775808", "toolId": 5,
       "positionMm": {"x": 10, "y": 0, "z": 2.5}, "spindleAngleRad": 0},
      {"timeNs": 1500, "toolId": 4294967295, "positionMm": {"x": -1},
       "axis": {"z": 1}}],
    "vibration": [
      {"sensorId": 3, "axis": 1, "kind": "ACCELERATION_M_S2", "startTimeNs": "1000000000",
       "rateHz": 25600, "values": [0.5, -1.25, "NaN"]},
      {"kind": 1, "rateHz": 1e3, "values": [2]}]})");
  ASSERT_TRUE(batch.ok()) << batch.error().message;
  EXPECT_EQ(batch->producer_id, "lathe-2");
  EXPECT_EQ(batch->sequence, 18446744073709551615ull);
  ASSERT_EQ(batch->trajectory.size(), 2u);
  const TrajectorySample& t0 = batch->trajectory[0];
  EXPECT_EQ(t0.time_ns, std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(t0.tool_id, 5u);
  EXPECT_EQ(t0.position_mm, Vec3(10.0, 0.0, 2.5));
  EXPECT_FALSE(t0.axis.has_value());
  ASSERT_TRUE(t0.spindle_angle_rad.has_value());
  EXPECT_EQ(*t0.spindle_angle_rad, 0.0);
  const TrajectorySample& t1 = batch->trajectory[1];
  EXPECT_EQ(t1.time_ns, 1500);
  EXPECT_EQ(t1.tool_id, 4294967295u);
  EXPECT_EQ(t1.position_mm, Vec3(-1.0, 0.0, 0.0));
  ASSERT_TRUE(t1.axis.has_value());
  EXPECT_EQ(*t1.axis, Vec3(0.0, 0.0, 1.0));
  EXPECT_FALSE(t1.spindle_angle_rad.has_value());
  ASSERT_EQ(batch->vibration.size(), 2u);
  const VibrationSeries& v0 = batch->vibration[0];
  EXPECT_EQ(v0.sensor_id, 3u);
  EXPECT_EQ(v0.axis, 1);
  EXPECT_EQ(v0.kind, VibrationQuantity::AccelerationMS2);
  EXPECT_EQ(v0.start_time_ns, 1'000'000'000);
  EXPECT_EQ(v0.rate_hz, 25600.0);
  ASSERT_EQ(v0.values.size(), 3u);
  EXPECT_EQ(v0.values[0], 0.5);
  EXPECT_EQ(v0.values[1], -1.25);
  EXPECT_TRUE(std::isnan(v0.values[2]));  // a value check of Session::apply, not of the mapping
  const VibrationSeries& v1 = batch->vibration[1];
  EXPECT_EQ(v1.kind, VibrationQuantity::DisplacementUm);  // enum by number
  EXPECT_EQ(v1.axis, 0);
  EXPECT_EQ(v1.rate_hz, 1000.0);

  // The proto field names are accepted too.
  const auto snake = loadSampleBatchJson(
      R"({"producer_id": "p", "trajectory": [{"time_ns": "7", "tool_id": 2,
          "position_mm": {"x": 1, "y": 2, "z": 3}, "spindle_angle_rad": 0.25}]})");
  ASSERT_TRUE(snake.ok()) << snake.error().message;
  EXPECT_EQ(snake->producer_id, "p");
  ASSERT_EQ(snake->trajectory.size(), 1u);
  EXPECT_EQ(snake->trajectory[0].time_ns, 7);
  EXPECT_EQ(snake->trajectory[0].spindle_angle_rad.value_or(-1.0), 0.25);
}

TEST(SampleLoad, JsonTextIsProtobufsMapping) {
  SampleBatch b;
  b.producer_id = "p";
  b.sequence = 7;
  TrajectorySample s;
  s.time_ns = -1500;
  s.tool_id = 2;
  s.position_mm = Vec3(1.0, 0.0, -3.5);
  s.axis = Vec3(0.0, 0.0, 1.0);
  s.spindle_angle_rad = 0.0;
  b.trajectory = {s};
  VibrationSeries v;
  v.sensor_id = 4;
  v.axis = 2;
  v.kind = VibrationQuantity::AccelerationMS2;
  v.start_time_ns = 9007199254740993;  // 2^53 + 1: exact only as a string
  v.rate_hz = 0.5;
  v.values = {1.0, -2.5};
  b.vibration = {v};
  EXPECT_EQ(sampleBatchJson(b),
            R"({"producerId":"p","sequence":"7","trajectory":[{"timeNs":"-1500","toolId":2,)"
            R"("positionMm":{"x":1,"z":-3.5},"axis":{"z":1},"spindleAngleRad":0}],)"
            R"("vibration":[{"sensorId":4,"axis":2,"kind":"ACCELERATION_M_S2",)"
            R"("startTimeNs":"9007199254740993","rateHz":0.5,"values":[1,-2.5]}]})");
}

TEST(SampleLoad, StructuralFaultsNameTheFieldPath) {
  namespace pb = dextwin::v1;
  pb::SampleBatch msg;
  for (int i = 0; i < 4; ++i) {
    pb::TrajectorySample* s = msg.add_trajectory();
    s->set_time_ns(i);
    s->set_tool_id(1);
    if (i != 3) s->mutable_position_mm()->set_x(1.0);
  }
  EXPECT_TRUE(failsWith(samplesFromProto(msg), "trajectory[3].position_mm: missing"));
  EXPECT_TRUE(
      failsWith(parseSampleBatch(msg.SerializeAsString()), "trajectory[3].position_mm: missing"));
  // An empty position message is present: the origin.
  msg.mutable_trajectory(3)->mutable_position_mm();
  const auto origin = samplesFromProto(msg);
  ASSERT_TRUE(origin.ok()) << origin.error().message;
  EXPECT_EQ(origin->trajectory[3].position_mm, Vec3(0.0));

  pb::SampleBatch vib;
  pb::VibrationSeries* v0 = vib.add_vibration();
  v0->add_values(1.0);
  EXPECT_TRUE(
      failsWith(samplesFromProto(vib),
                "vibration[0].kind: KIND_UNSPECIFIED; DISPLACEMENT_UM or ACCELERATION_M_S2"));
  v0->set_kind(pb::VibrationSeries::DISPLACEMENT_UM);
  pb::VibrationSeries* v1 = vib.add_vibration();
  v1->set_kind(pb::VibrationSeries::ACCELERATION_M_S2);
  v1->set_axis(7);
  EXPECT_TRUE(failsWith(samplesFromProto(vib), "vibration[1].axis: 7 is not 0, 1 or 2"));
  v1->set_axis(4294967295u);  // would be -1 as the engine's int
  EXPECT_TRUE(failsWith(samplesFromProto(vib), "vibration[1].axis: 4294967295 is not 0, 1 or 2"));
  v1->set_axis(2);
  EXPECT_TRUE(samplesFromProto(vib).ok());

  // A kind no enumerator has (proto3 enums are open): field 4 (vibration) holding field 3 = 7.
  EXPECT_TRUE(failsWith(parseSampleBatch(std::string_view("\x22\x02\x18\x07", 4)),
                        "vibration[0].kind: 7 is not DISPLACEMENT_UM or ACCELERATION_M_S2"));

  // Through JSON, the same paths and words (no prefix: the field leads).
  EXPECT_TRUE(failsWith(loadSampleBatchJson(R"({"trajectory": [{"timeNs": "1"}]})"),
                        "trajectory[0].position_mm: missing"));
  EXPECT_TRUE(
      failsWith(loadSampleBatchJson(R"({"vibration": [{"kind": "DISPLACEMENT_UM"}, {"axis": 1}]})"),
                "vibration[1].kind: KIND_UNSPECIFIED; DISPLACEMENT_UM or ACCELERATION_M_S2"));
  EXPECT_TRUE(
      failsWith(loadSampleBatchJson(R"({"vibration": [{"kind": "DISPLACEMENT_UM", "axis": 3}]})"),
                "vibration[0].axis: 3 is not 0, 1 or 2"));
}

TEST(SampleLoad, OversizedInputIsRefusedWithBothSizes) {
  const std::string over(kMaxSampleBatchBytes + 1, '\0');
  EXPECT_EQ(kMaxSampleBatchBytes, 67108864u);
  EXPECT_TRUE(failsWith(parseSampleBatch(over),
                        "SampleBatch: 67108865 bytes is over the limit of 67108864 bytes"));
  EXPECT_TRUE(failsWith(loadSampleBatchJson(over),
                        "SampleBatch JSON: 67108865 bytes is over the limit of 67108864 bytes"));

  // Exactly at the limit is accepted: field 1 (producer_id), a 4-byte length, the string.
  SampleBatch big;
  big.producer_id.assign(kMaxSampleBatchBytes - 5, 'a');
  const std::string bytes = serializeSampleBatch(big);
  ASSERT_EQ(bytes.size(), kMaxSampleBatchBytes);
  const auto back = parseSampleBatch(bytes);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->producer_id.size(), kMaxSampleBatchBytes - 5);
}

TEST(SampleLoad, MalformedInputIsRefusedClearly) {
  const auto garbage = parseSampleBatch(std::string_view("\xff\xff\xff", 3));
  EXPECT_TRUE(failsWith(garbage,
                        "SampleBatch: 3 bytes are not a dextwin.v1.SampleBatch (malformed "
                        "protobuf, or a string that is not UTF-8)"));
  // A valid batch cut inside its last series.
  const std::string bytes = serializeSampleBatch(exampleBatch());
  const auto cut = parseSampleBatch(std::string_view(bytes).substr(0, bytes.size() - 3));
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().message, "SampleBatch: " + std::to_string(bytes.size() - 3) +
                                     " bytes are not a dextwin.v1.SampleBatch (malformed "
                                     "protobuf, or a string that is not UTF-8)");

  const auto json_cut = loadSampleBatchJson(R"({"trajectory": [)");
  ASSERT_FALSE(json_cut.ok());
  EXPECT_EQ(json_cut.error().message.rfind(
                "SampleBatch JSON: does not match dextwin.v1.SampleBatch: ", 0),
            0u)
      << json_cut.error().message;
  const auto unknown = loadSampleBatchJson(R"({"producerId": "p", "speed": 3})");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message.rfind("SampleBatch JSON: ", 0), 0u) << unknown.error().message;
  EXPECT_NE(unknown.error().message.find("speed"), std::string::npos) << unknown.error().message;
  const auto bad_kind = loadSampleBatchJson(R"({"vibration": [{"kind": "VELOCITY"}]})");
  ASSERT_FALSE(bad_kind.ok());
  EXPECT_EQ(bad_kind.error().message.rfind("SampleBatch JSON: ", 0), 0u)
      << bad_kind.error().message;
  const auto not_int = loadSampleBatchJson(R"({"sequence": "-1"})");
  ASSERT_FALSE(not_int.ok());
  EXPECT_EQ(not_int.error().message.rfind("SampleBatch JSON: ", 0), 0u) << not_int.error().message;
}

BatchOutcome refusedOutcome() {
  BatchOutcome o;
  o.accepted = false;
  o.duplicate = false;
  o.sequence = 9;
  o.first_rejected_index = 12;
  o.field = "trajectory[12].position_mm";
  o.reason = "(1e+07, 0, 0) is beyond the stock's reach";
  o.version = 31;
  o.trajectory_samples = 3;  // not on the wire
  return o;
}

TEST(SampleLoad, AckCarriesEveryFieldInBinary) {
  dextwin::v1::BatchAck ack;
  ASSERT_TRUE(ack.ParseFromString(serializeBatchAck(refusedOutcome(), 8)));
  EXPECT_EQ(ack.sequence(), 9u);
  EXPECT_FALSE(ack.accepted());
  EXPECT_EQ(ack.first_rejected_index(), 12);
  EXPECT_EQ(ack.field(), "trajectory[12].position_mm");
  EXPECT_EQ(ack.reason(), "(1e+07, 0, 0) is beyond the stock's reach");
  EXPECT_EQ(ack.durable_sequence(), 8u);
  EXPECT_FALSE(ack.duplicate());
  EXPECT_EQ(ack.version(), 31u);

  BatchOutcome dup;
  dup.accepted = true;
  dup.duplicate = true;
  dup.sequence = 18446744073709551615ull;
  dup.first_rejected_index = -1;
  dup.version = 4;
  ASSERT_TRUE(ack.ParseFromString(serializeBatchAck(dup, 18446744073709551615ull)));
  EXPECT_TRUE(ack.accepted());
  EXPECT_TRUE(ack.duplicate());
  EXPECT_EQ(ack.sequence(), 18446744073709551615ull);
  EXPECT_EQ(ack.first_rejected_index(), -1);
  EXPECT_EQ(ack.field(), "");
  EXPECT_EQ(ack.reason(), "");
  EXPECT_EQ(ack.durable_sequence(), 18446744073709551615ull);
  EXPECT_EQ(ack.version(), 4u);
}

TEST(SampleLoad, AckReadsBackWhatWasWritten) {
  auto back = parseBatchAck(serializeBatchAck(refusedOutcome(), 8));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->outcome.sequence, 9u);
  EXPECT_FALSE(back->outcome.accepted);
  EXPECT_FALSE(back->outcome.duplicate);
  EXPECT_EQ(back->outcome.first_rejected_index, 12);
  EXPECT_EQ(back->outcome.field, "trajectory[12].position_mm");
  EXPECT_EQ(back->outcome.reason, "(1e+07, 0, 0) is beyond the stock's reach");
  EXPECT_EQ(back->outcome.version, 31u);
  EXPECT_EQ(back->durable_sequence, 8u);
  auto bad = parseBatchAck("\xff\xff\xff");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("3 bytes"), std::string::npos) << bad.error().message;
}

TEST(SampleLoad, AckJsonPrintsEveryFieldEvenAtItsDefault) {
  EXPECT_EQ(batchAckJson(refusedOutcome(), 8),
            R"({"sequence":"9","accepted":false,"firstRejectedIndex":"12",)"
            R"("reason":"(1e+07, 0, 0) is beyond the stock's reach",)"
            R"("field":"trajectory[12].position_mm","durableSequence":"8","duplicate":false,)"
            R"("version":"31"})");
  BatchOutcome zero;  // refused, sequence 0, index -1: every field still there
  EXPECT_EQ(batchAckJson(zero, 0),
            R"({"sequence":"0","accepted":false,"firstRejectedIndex":"-1","reason":"",)"
            R"("field":"","durableSequence":"0","duplicate":false,"version":"0"})");
  BatchOutcome dup;
  dup.accepted = true;
  dup.duplicate = true;
  dup.sequence = 41;
  dup.version = 77;
  EXPECT_EQ(batchAckJson(dup, 41),
            R"({"sequence":"41","accepted":true,"firstRejectedIndex":"-1","reason":"",)"
            R"("field":"","durableSequence":"41","duplicate":true,"version":"77"})");
}

// A reason quoting bytes that are not UTF-8 (a JSON parser's excerpt of bad input, say) still
// gives an ack the client can parse: each bad byte becomes U+FFFD, good UTF-8 stays.
TEST(SampleLoad, AckReplacesBytesThatAreNotUtf8) {
  BatchOutcome o;
  o.reason =
      "bad \xff byte, \xc3\xa9 kept, cut \xe2\x82, overlong \xc0\xaf, surrogate \xed\xa0\x80";
  o.field = "producer_id\xfe";
  dextwin::v1::BatchAck ack;
  ASSERT_TRUE(ack.ParseFromString(serializeBatchAck(o, 0)));
  EXPECT_EQ(ack.reason(),
            "bad \xef\xbf\xbd byte, \xc3\xa9 kept, cut \xef\xbf\xbd\xef\xbf\xbd, overlong "
            "\xef\xbf\xbd\xef\xbf\xbd, surrogate \xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd");
  EXPECT_EQ(ack.field(), "producer_id\xef\xbf\xbd");
  const std::string json = batchAckJson(o, 0);
  EXPECT_NE(json.find(R"("field":"producer_id)"
                      "\xef\xbf\xbd"
                      R"(")"),
            std::string::npos)
      << json;
}

}  // namespace
}  // namespace dextwin::sim
