// Recording files: a scene and the sample batches streamed into it, in the format DESIGN.md gives
// recordings and journals — the magic "DXTWREC1", then length-delimited, CRC32C-checksummed
// records: a dextwin.v1.RecordingHeader (format version, scene, creation time), then one
// dextwin.v1.SampleBatch per record, in the order they were (or are to be) applied.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/process/samples.h"
#include "dextwin/sim/process/scene.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dextwin::sim {

inline constexpr std::string_view kRecordingMagic = "DXTWREC1";
inline constexpr std::uint32_t kRecordingFormatVersion = 1;
inline constexpr std::size_t kRecordHeaderBytes = 8;  // length and CRC32C, both u32 LE

// CRC32C (Castagnoli), as iSCSI and most storage formats use it.
std::uint32_t crc32c(std::string_view bytes);

// One record: length, CRC32C, payload.
std::string frameRecord(std::string_view payload);

// The file's start: the magic and the header record. `scene_json` is the scene in the protobuf
// JSON mapping (errors name its fields, as loadSceneJson's).
Result<std::string> encodeRecordingStart(std::string_view scene_json, std::int64_t created_unix_ns);
// One batch's record.
std::string encodeBatchRecord(const SampleBatch& batch);

// Reads a recording's records one at a time, from bytes it does not own (they must outlive it):
// what recovery and replay use so that a long journal is never decoded whole.
class RecordingReader {
 public:
  // The magic and the header. Errors: not a recording (magic), a header that is torn, corrupt or
  // of another format version, a scene that does not load.
  static Result<RecordingReader> open(std::string_view bytes);

  const std::string& sceneJson() const { return scene_json_; }  // in the protobuf JSON mapping
  const Scene& scene() const { return scene_; }
  Scene takeScene() && { return std::move(scene_); }
  std::int64_t createdUnixNs() const { return created_unix_ns_; }

  // The next batch; none at the end of the bytes, or at a record that is torn, fails its
  // checksum or is not a SampleBatch (droppedTail() then says which record, at which byte, why).
  std::optional<SampleBatch> next();
  // Where the last whole, valid record read so far ends.
  std::uint64_t validBytes() const { return at_; }
  // Empty unless next() stopped at a bad record: "record N at byte B: why; K bytes dropped".
  const std::string& droppedTail() const { return dropped_tail_; }
  std::size_t batchesRead() const { return batches_; }

 private:
  RecordingReader() = default;
  std::string_view bytes_;
  std::size_t at_ = 0;
  std::size_t batches_ = 0;
  std::string scene_json_;
  Scene scene_;
  std::int64_t created_unix_ns_ = 0;
  std::string dropped_tail_;
};

struct Recording {
  std::string scene_json;  // the header's scene, in the protobuf JSON mapping
  Scene scene;
  std::int64_t created_unix_ns = 0;
  std::vector<SampleBatch> batches;
  // Where the last whole, valid record ends, and why what follows it (if anything) was dropped:
  // a torn record (the file ends inside it) or one whose checksum or contents are wrong. Empty:
  // the file ends after a whole record.
  std::uint64_t valid_bytes = 0;
  std::string dropped_tail;
};

// The whole file, through RecordingReader (its errors). A bad record after the header ends the
// batches there (`dropped_tail` says where and why): what was written before it is kept.
Result<Recording> decodeRecording(std::string_view bytes);
// The file's bytes (errors name the path).
Result<std::string> readRecordingBytes(const std::string& path);
Result<Recording> readRecording(const std::string& path);

// Writes the start and every batch to `path` (replaced). Errors name the path.
Status writeRecording(const std::string& path, std::string_view scene_json,
                      std::int64_t created_unix_ns, const std::vector<SampleBatch>& batches);

}  // namespace dextwin::sim
