// Sample loading: a dextwin.v1.SampleBatch (binary protobuf, as /ws/ingest and the gRPC stream
// carry it, or its JSON mapping) checked for its structure and mapped onto the engine's
// SampleBatch, the inverse for recording and replay, and a batch's acknowledgement written as a
// dextwin.v1.BatchAck. The values (finite, within reach, time order, known tools, rates) are
// Session::apply's to check, against the scene.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/process/samples.h"
#include "dextwin/sim/process/session.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace dextwin::v1 {
class SampleBatch;
}

namespace dextwin::sim {

// Largest encoded batch accepted, binary or JSON: 64 MiB.
inline constexpr std::size_t kMaxSampleBatchBytes = 64 << 20;

// The structure only. Errors name the field by its path and the value at fault:
// "trajectory[3].position_mm: missing", "vibration[0].kind: KIND_UNSPECIFIED; DISPLACEMENT_UM or
// ACCELERATION_M_S2", "vibration[1].axis: 7 is not 0, 1 or 2". An unset axis or spindle angle
// stays std::nullopt.
Result<SampleBatch> samplesFromProto(const dextwin::v1::SampleBatch& message);

// Binary protobuf. Errors of the encoding start with "SampleBatch: " (too large, malformed);
// those of the structure are samplesFromProto's, field path first.
Result<SampleBatch> parseSampleBatch(std::string_view bytes);
// Protobuf's JSON mapping (camelCase or proto field names; 64-bit integers as strings or
// numbers; unknown fields refused). Errors of the text start with "SampleBatch JSON: "; those of
// the structure are samplesFromProto's, field path first.
Result<SampleBatch> loadSampleBatchJson(std::string_view json);

// The inverse of parseSampleBatch (producer_id must be UTF-8: a proto3 string).
std::string serializeSampleBatch(const SampleBatch& batch);
// The inverse of loadSampleBatchJson: camelCase names, 64-bit integers as strings, fields at
// their default left out. A zero's sign does not come back (protobuf's parser reads -0 as 0).
std::string sampleBatchJson(const SampleBatch& batch);

// The acknowledgement of `outcome`, with the producer's highest sequence the session holds.
// Bytes that are not UTF-8 in the field or reason become U+FFFD, so that the ack always parses.
std::string serializeBatchAck(const BatchOutcome& outcome, std::uint64_t durable_sequence);
// The same as JSON, every field printed (accepted, sequence ... even at their defaults).
std::string batchAckJson(const BatchOutcome& outcome, std::uint64_t durable_sequence);

// An acknowledgement read back (replay, clients, tests): the outcome's sequence, accepted,
// duplicate, first_rejected_index, field, reason and version, and the durable sequence.
struct ReadAck {
  BatchOutcome outcome;
  std::uint64_t durable_sequence = 0;
};
Result<ReadAck> parseBatchAck(std::string_view bytes);

}  // namespace dextwin::sim
