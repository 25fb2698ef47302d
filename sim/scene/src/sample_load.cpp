#include "dextwin/sim/scene/sample_load.h"

#include "dextwin/v1/samples.pb.h"

#include <google/protobuf/util/json_util.h>

#include <climits>
#include <utility>

namespace dextwin::sim {
namespace {

namespace pb = dextwin::v1;

static_assert(kMaxSampleBatchBytes <= static_cast<std::size_t>(INT_MAX),
              "ParseFromArray takes an int size");

std::string at(const char* list, int i) {
  return std::string(list) + "[" + std::to_string(i) + "]";
}

std::string tooLarge(const char* what, std::size_t size) {
  return std::string(what) + ": " + std::to_string(size) + " bytes is over the limit of " +
         std::to_string(kMaxSampleBatchBytes) + " bytes";
}

pb::SampleBatch toProto(const SampleBatch& batch) {
  pb::SampleBatch msg;
  msg.set_producer_id(batch.producer_id);
  msg.set_sequence(batch.sequence);
  msg.mutable_trajectory()->Reserve(static_cast<int>(batch.trajectory.size()));
  for (const TrajectorySample& s : batch.trajectory) {
    pb::TrajectorySample* m = msg.add_trajectory();
    m->set_time_ns(s.time_ns);
    m->set_tool_id(s.tool_id);
    m->mutable_position_mm()->set_x(s.position_mm.x);
    m->mutable_position_mm()->set_y(s.position_mm.y);
    m->mutable_position_mm()->set_z(s.position_mm.z);
    if (s.axis) {
      m->mutable_axis()->set_x(s.axis->x);
      m->mutable_axis()->set_y(s.axis->y);
      m->mutable_axis()->set_z(s.axis->z);
    }
    if (s.spindle_angle_rad) m->set_spindle_angle_rad(*s.spindle_angle_rad);
  }
  msg.mutable_vibration()->Reserve(static_cast<int>(batch.vibration.size()));
  for (const VibrationSeries& v : batch.vibration) {
    pb::VibrationSeries* m = msg.add_vibration();
    m->set_sensor_id(v.sensor_id);
    m->set_axis(static_cast<std::uint32_t>(v.axis));
    m->set_kind(v.kind == VibrationQuantity::DisplacementUm
                    ? pb::VibrationSeries::DISPLACEMENT_UM
                    : pb::VibrationSeries::ACCELERATION_M_S2);
    m->set_start_time_ns(v.start_time_ns);
    m->set_rate_hz(v.rate_hz);
    m->mutable_values()->Add(v.values.begin(), v.values.end());
  }
  return msg;
}

// `text` with every byte that does not start or continue a well-formed UTF-8 sequence (RFC
// 3629: no overlong forms, no surrogates, nothing above U+10FFFF) replaced by U+FFFD.
std::string validUtf8(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = byte(i);
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the range of the second byte
    if (c < 0x80) {
      n = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    }
    bool ok = n != 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) {
      const unsigned char b = byte(i + k);
      ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
    }
    if (ok) {
      out.append(text, i, n);
      i += n;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

pb::BatchAck toAck(const BatchOutcome& outcome, std::uint64_t durable_sequence) {
  pb::BatchAck ack;
  ack.set_sequence(outcome.sequence);
  ack.set_accepted(outcome.accepted);
  ack.set_first_rejected_index(outcome.first_rejected_index);
  ack.set_reason(validUtf8(outcome.reason));
  ack.set_field(validUtf8(outcome.field));
  ack.set_durable_sequence(durable_sequence);
  ack.set_duplicate(outcome.duplicate);
  ack.set_version(outcome.version);
  return ack;
}

}  // namespace

Result<SampleBatch> samplesFromProto(const pb::SampleBatch& msg) {
  SampleBatch batch;
  batch.producer_id = msg.producer_id();
  batch.sequence = msg.sequence();
  batch.trajectory.reserve(static_cast<std::size_t>(msg.trajectory_size()));
  for (int i = 0; i < msg.trajectory_size(); ++i) {
    const pb::TrajectorySample& m = msg.trajectory(i);
    if (!m.has_position_mm()) return Error{at("trajectory", i) + ".position_mm: missing"};
    TrajectorySample s;
    s.time_ns = m.time_ns();
    s.tool_id = m.tool_id();
    s.position_mm = Vec3(m.position_mm().x(), m.position_mm().y(), m.position_mm().z());
    if (m.has_axis()) s.axis = Vec3(m.axis().x(), m.axis().y(), m.axis().z());
    if (m.has_spindle_angle_rad()) s.spindle_angle_rad = m.spindle_angle_rad();
    batch.trajectory.push_back(s);
  }
  batch.vibration.reserve(static_cast<std::size_t>(msg.vibration_size()));
  for (int i = 0; i < msg.vibration_size(); ++i) {
    const pb::VibrationSeries& m = msg.vibration(i);
    VibrationSeries v;
    switch (m.kind()) {
      case pb::VibrationSeries::DISPLACEMENT_UM:
        v.kind = VibrationQuantity::DisplacementUm;
        break;
      case pb::VibrationSeries::ACCELERATION_M_S2:
        v.kind = VibrationQuantity::AccelerationMS2;
        break;
      default: {  // KIND_UNSPECIFIED, or a number no enumerator has (proto3 enums are open)
        const std::string value = m.kind() == pb::VibrationSeries::KIND_UNSPECIFIED
                                      ? std::string("KIND_UNSPECIFIED;")
                                      : std::to_string(m.kind()) + " is not";
        return Error{at("vibration", i) + ".kind: " + value +
                     " DISPLACEMENT_UM or ACCELERATION_M_S2"};
      }
    }
    if (m.axis() > 2) {
      return Error{at("vibration", i) + ".axis: " + std::to_string(m.axis()) + " is not 0, 1 or 2"};
    }
    v.sensor_id = m.sensor_id();
    v.axis = static_cast<int>(m.axis());
    v.start_time_ns = m.start_time_ns();
    v.rate_hz = m.rate_hz();
    v.values.assign(m.values().begin(), m.values().end());
    batch.vibration.push_back(std::move(v));
  }
  return batch;
}

Result<SampleBatch> parseSampleBatch(std::string_view bytes) {
  if (bytes.size() > kMaxSampleBatchBytes) return Error{tooLarge("SampleBatch", bytes.size())};
  pb::SampleBatch msg;
  if (!msg.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return Error{"SampleBatch: " + std::to_string(bytes.size()) +
                 " bytes are not a dextwin.v1.SampleBatch (malformed protobuf, or a string "
                 "that is not UTF-8)"};
  }
  return samplesFromProto(msg);
}

Result<SampleBatch> loadSampleBatchJson(std::string_view json) {
  if (json.size() > kMaxSampleBatchBytes) return Error{tooLarge("SampleBatch JSON", json.size())};
  pb::SampleBatch msg;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), &msg, options);
  if (!status.ok()) {
    return Error{"SampleBatch JSON: does not match dextwin.v1.SampleBatch: " +
                 std::string(status.message())};
  }
  return samplesFromProto(msg);
}

std::string serializeSampleBatch(const SampleBatch& batch) {
  return toProto(batch).SerializeAsString();
}

std::string sampleBatchJson(const SampleBatch& batch) {
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(toProto(batch), &out);
  (void)status;  // cannot fail on this message (bytes of a string that are not UTF-8 are dropped)
  return out;
}

std::string serializeBatchAck(const BatchOutcome& outcome, std::uint64_t durable_sequence) {
  return toAck(outcome, durable_sequence).SerializeAsString();
}

std::string batchAckJson(const BatchOutcome& outcome, std::uint64_t durable_sequence) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string out;
  const auto status =
      google::protobuf::util::MessageToJsonString(toAck(outcome, durable_sequence), &out, options);
  (void)status;  // cannot fail on this message
  return out;
}

Result<ReadAck> parseBatchAck(std::string_view bytes) {
  pb::BatchAck ack;
  if (!ack.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return Error{"BatchAck: " + std::to_string(bytes.size()) +
                 " bytes are not a dextwin.v1.BatchAck"};
  }
  ReadAck out;
  out.outcome.sequence = ack.sequence();
  out.outcome.accepted = ack.accepted();
  out.outcome.duplicate = ack.duplicate();
  out.outcome.first_rejected_index = ack.first_rejected_index();
  out.outcome.field = ack.field();
  out.outcome.reason = ack.reason();
  out.outcome.version = ack.version();
  out.durable_sequence = ack.durable_sequence();
  return out;
}

}  // namespace dextwin::sim
