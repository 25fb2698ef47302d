// Recording files: a scene and its batches come back whole; CRC32C is the Castagnoli checksum; a
// torn or corrupt record ends the batches there, with the byte offset, keeping those before it;
// a file that is not a recording, or of another format version, is refused.
#include "dextwin/sim/scene/recording_file.h"

#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/scene/scene_load.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "dextwin/v1/samples.pb.h"

namespace dextwin::sim {
namespace {

std::string pocketJson() {
  std::ifstream in(std::string(DEXTWIN_SCENES_DIR) + "/pocket.json");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<SampleBatch> pocketBatches(std::size_t count) {
  auto scene = loadSceneJson(pocketJson());
  EXPECT_TRUE(scene) << scene.error().message;
  RecordOptions options;
  options.producer_id = "test";
  auto batches = recordScene(*scene, options);
  EXPECT_TRUE(batches) << batches.error().message;
  batches->resize(std::min(count, batches->size()));
  return *batches;
}

std::string encoded(const std::vector<SampleBatch>& batches) {
  auto start = encodeRecordingStart(pocketJson(), 1'766'390'400'000'000'000);
  EXPECT_TRUE(start) << start.error().message;
  std::string bytes = *start;
  for (const SampleBatch& b : batches) bytes += encodeBatchRecord(b);
  return bytes;
}

TEST(RecordingFile, Crc32cIsCastagnoli) {
  // The check value of CRC-32C (RFC 3720's test vector and the CRC catalogue's "check").
  EXPECT_EQ(crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(crc32c(""), 0u);
}

TEST(RecordingFile, SceneAndBatchesComeBackWhole) {
  const std::vector<SampleBatch> batches = pocketBatches(12);
  ASSERT_EQ(batches.size(), 12u);
  const std::string bytes = encoded(batches);
  ASSERT_TRUE(bytes.starts_with(kRecordingMagic));
  auto back = decodeRecording(bytes);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->created_unix_ns, 1'766'390'400'000'000'000);
  EXPECT_EQ(back->scene.name, "pocket");
  EXPECT_TRUE(back->dropped_tail.empty()) << back->dropped_tail;
  EXPECT_EQ(back->valid_bytes, bytes.size());
  ASSERT_EQ(back->batches.size(), batches.size());
  for (std::size_t i = 0; i < batches.size(); ++i) {
    const SampleBatch& a = batches[i];
    const SampleBatch& b = back->batches[i];
    EXPECT_EQ(b.producer_id, a.producer_id);
    EXPECT_EQ(b.sequence, a.sequence);
    ASSERT_EQ(b.trajectory.size(), a.trajectory.size());
    for (std::size_t j = 0; j < a.trajectory.size(); ++j) {
      EXPECT_EQ(b.trajectory[j].time_ns, a.trajectory[j].time_ns);
      EXPECT_EQ(b.trajectory[j].position_mm, a.trajectory[j].position_mm);  // bit for bit
    }
  }
  // The scene JSON the header gives back loads to the same scene.
  auto again = loadSceneJson(back->scene_json);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->tools.size(), back->scene.tools.size());
}

TEST(RecordingFile, TornTailIsDroppedWithItsOffset) {
  const std::string bytes = encoded(pocketBatches(5));
  const std::string four = encoded(pocketBatches(4));
  // Cut inside the last record, at each of a few places (header, payload).
  for (const std::size_t keep : {four.size() + 3, four.size() + 8, bytes.size() - 1}) {
    auto back = decodeRecording(std::string_view(bytes).substr(0, keep));
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->batches.size(), 4u) << "cut at " << keep;
    EXPECT_EQ(back->valid_bytes, four.size());
    EXPECT_NE(back->dropped_tail.find("record 5 at byte " + std::to_string(four.size())),
              std::string::npos)
        << back->dropped_tail;
    EXPECT_NE(back->dropped_tail.find("torn"), std::string::npos) << back->dropped_tail;
  }
}

TEST(RecordingFile, CorruptRecordEndsTheBatchesThere) {
  std::string bytes = encoded(pocketBatches(6));
  const std::string three = encoded(pocketBatches(3));
  bytes[three.size() + 20] ^= 0x01;  // one bit in record 4's payload
  auto back = decodeRecording(bytes);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->batches.size(), 3u);
  EXPECT_EQ(back->valid_bytes, three.size());
  EXPECT_NE(back->dropped_tail.find("CRC32C"), std::string::npos) << back->dropped_tail;
}

TEST(RecordingFile, NotARecordingOrAnotherVersionIsRefused) {
  auto none = decodeRecording("{\"name\": \"pocket\"}");
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("DXTWREC1"), std::string::npos);

  dextwin::v1::RecordingHeader header;
  header.set_format_version(2);
  std::string bytes(kRecordingMagic);
  bytes += frameRecord(header.SerializeAsString());
  auto other = decodeRecording(bytes);
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().message.find("format_version 2"), std::string::npos)
      << other.error().message;

  auto torn = decodeRecording(std::string(kRecordingMagic) + "abc");
  ASSERT_FALSE(torn);
  EXPECT_NE(torn.error().message.find("header"), std::string::npos) << torn.error().message;
}

TEST(RecordingFile, BadSceneIsRefusedByField) {
  auto start = encodeRecordingStart(
      R"({"name": "x", "tools": [{"id": 1, "ballEndMill": {"radiusMm": -5}}]})", 0);
  ASSERT_FALSE(start);
  EXPECT_NE(start.error().message.find("stock: missing"), std::string::npos)
      << start.error().message;
}

TEST(RecordingFile, WrittenFileReadsBack) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("dextwin-recording-" +
                     std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".dxr");
  const std::vector<SampleBatch> batches = pocketBatches(3);
  const Status written = writeRecording(path.string(), pocketJson(), 7, batches);
  ASSERT_TRUE(written) << written.error().message;
  auto back = readRecording(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->batches.size(), 3u);
  EXPECT_EQ(back->created_unix_ns, 7);
  auto missing = readRecording(path.string());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find(path.string()), std::string::npos);
}

}  // namespace
}  // namespace dextwin::sim
