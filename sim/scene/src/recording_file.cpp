#include "dextwin/sim/scene/recording_file.h"

#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/v1/samples.pb.h"

#include <google/protobuf/util/json_util.h>
#include <boost/crc.hpp>

#include <fstream>
#include <sstream>

namespace dextwin::sim {
namespace {

namespace pb = dextwin::v1;

void putU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}

std::uint32_t getU32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  return v;
}

// The record at `at`: its payload, or why it is not a whole, valid record.
struct RecordAt {
  std::string_view payload;
  std::string error;  // empty: valid
};

RecordAt recordAt(std::string_view bytes, std::size_t at) {
  const std::size_t left = bytes.size() - at;
  if (left < kRecordHeaderBytes) {
    return {{}, "a torn record: " + std::to_string(left) + " bytes, less than its 8-byte header"};
  }
  const std::uint32_t length = getU32(bytes, at);
  const std::uint32_t crc = getU32(bytes, at + 4);
  if (length > kMaxSampleBatchBytes) {
    return {{},
            "a record of " + std::to_string(length) + " bytes, more than the " +
                std::to_string(kMaxSampleBatchBytes) + " allowed"};
  }
  if (left - kRecordHeaderBytes < length) {
    return {{},
            "a torn record: " + std::to_string(length) + " bytes announced, " +
                std::to_string(left - kRecordHeaderBytes) + " present"};
  }
  const std::string_view payload = bytes.substr(at + kRecordHeaderBytes, length);
  if (crc32c(payload) != crc) return {{}, "a record whose CRC32C does not match"};
  return {payload, {}};
}

}  // namespace

std::uint32_t crc32c(std::string_view bytes) {
  boost::crc_optimal<32, 0x1EDC6F41, 0xFFFFFFFF, 0xFFFFFFFF, true, true> crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

std::string frameRecord(std::string_view payload) {
  std::string out;
  out.reserve(kRecordHeaderBytes + payload.size());
  putU32(out, static_cast<std::uint32_t>(payload.size()));
  putU32(out, crc32c(payload));
  out.append(payload);
  return out;
}

Result<std::string> encodeRecordingStart(std::string_view scene_json,
                                         std::int64_t created_unix_ns) {
  pb::RecordingHeader header;
  header.set_format_version(kRecordingFormatVersion);
  header.set_created_unix_ns(created_unix_ns);
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(scene_json.data(), scene_json.size()), header.mutable_scene(),
      options);
  if (!status.ok()) {
    return Error{"scene JSON does not match dextwin.v1.Scene: " + std::string(status.message())};
  }
  if (auto scene = sceneFromProto(header.scene()); !scene) return scene.error();
  std::string out(kRecordingMagic);
  out += frameRecord(header.SerializeAsString());
  return out;
}

std::string encodeBatchRecord(const SampleBatch& batch) {
  return frameRecord(serializeSampleBatch(batch));
}

Result<RecordingReader> RecordingReader::open(std::string_view bytes) {
  if (!bytes.starts_with(kRecordingMagic)) {
    return Error{"not a dextwin recording: it does not start with \"" +
                 std::string(kRecordingMagic) + "\""};
  }
  const RecordAt first = recordAt(bytes, kRecordingMagic.size());
  if (!first.error.empty()) return Error{"the recording's header: " + first.error};
  pb::RecordingHeader header;
  if (!header.ParseFromArray(first.payload.data(), static_cast<int>(first.payload.size()))) {
    return Error{"the recording's header is not a dextwin.v1.RecordingHeader"};
  }
  if (header.format_version() != kRecordingFormatVersion) {
    return Error{"the recording's format_version " + std::to_string(header.format_version()) +
                 " is not " + std::to_string(kRecordingFormatVersion) +
                 ", the one this build reads"};
  }
  auto scene = sceneFromProto(header.scene());
  if (!scene) return Error{"the recording's scene: " + scene.error().message};
  RecordingReader reader;
  google::protobuf::util::JsonPrintOptions print;
  print.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(header.scene(), &reader.scene_json_, print);
  reader.scene_ = std::move(scene).value();
  reader.created_unix_ns_ = header.created_unix_ns();
  reader.bytes_ = bytes;
  reader.at_ = kRecordingMagic.size() + kRecordHeaderBytes + first.payload.size();
  return reader;
}

std::optional<SampleBatch> RecordingReader::next() {
  if (at_ >= bytes_.size() || !dropped_tail_.empty()) return std::nullopt;
  const RecordAt record = recordAt(bytes_, at_);
  std::string error = record.error;
  if (error.empty()) {
    auto batch = parseSampleBatch(record.payload);
    if (batch) {
      at_ += kRecordHeaderBytes + record.payload.size();
      ++batches_;
      return std::move(batch).value();
    }
    error = batch.error().message;
  }
  dropped_tail_ = "record " + std::to_string(batches_ + 1) + " at byte " + std::to_string(at_) +
                  ": " + error + "; " + std::to_string(bytes_.size() - at_) +
                  " bytes dropped from there";
  return std::nullopt;
}

Result<Recording> decodeRecording(std::string_view bytes) {
  auto reader = RecordingReader::open(bytes);
  if (!reader) return reader.error();
  Recording out;
  while (auto batch = reader->next()) out.batches.push_back(std::move(*batch));
  out.scene_json = reader->sceneJson();
  out.created_unix_ns = reader->createdUnixNs();
  out.valid_bytes = reader->validBytes();
  out.dropped_tail = reader->droppedTail();
  out.scene = std::move(*reader).takeScene();
  return out;
}

Result<std::string> readRecordingBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open the recording"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{path + ": reading failed"};
  return std::move(text).str();
}

Result<Recording> readRecording(const std::string& path) {
  auto bytes = readRecordingBytes(path);
  if (!bytes) return bytes.error();
  auto recording = decodeRecording(*bytes);
  if (!recording) return Error{path + ": " + recording.error().message};
  return recording;
}

Status writeRecording(const std::string& path, std::string_view scene_json,
                      std::int64_t created_unix_ns, const std::vector<SampleBatch>& batches) {
  auto start = encodeRecordingStart(scene_json, created_unix_ns);
  if (!start) return Error{path + ": " + start.error().message};
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{path + ": cannot open for writing"};
  out << *start;
  for (const SampleBatch& batch : batches) out << encodeBatchRecord(batch);
  out.flush();
  if (!out) return Error{path + ": writing failed (disk full?)"};
  return {};
}

}  // namespace dextwin::sim
