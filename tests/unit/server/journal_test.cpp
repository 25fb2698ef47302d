// The journal as a file: records written after the header and read back whole by the recording
// reader; acknowledgements only after the fdatasync that covers them (and one sync for many:
// group commit); a failed write (a file-size limit, as a full disk fails) refuses that batch only
// and leaves the file at its last whole record; a lost or corrupt tail (what a power loss leaves
// of unsynced writes) costs exactly the records from the damage on, never one before it; the data
// directory is one server's at a time.
#include "journal.h"
#include "data_directory.h"
#include "metrics.h"

#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/sample_load.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>
#include <random>
#include <sstream>

namespace dextwin::server {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr const char* kSceneJson = R"({"name": "block",
  "stock": {"box": {"min_mm": {"x": 0, "y": 0, "z": 0}, "max_mm": {"x": 10, "y": 10, "z": 10}}},
  "tools": [{"id": 1, "flat_end_mill": {"radius_mm": 1, "length_mm": 20}}],
  "settings": {"resolution_mm": 1}})";

fs::path scratchDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("dextwin-journal-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

sim::SampleBatch batch(std::uint64_t sequence, std::size_t samples = 20) {
  sim::SampleBatch b;
  b.producer_id = "mill";
  b.sequence = sequence;
  for (std::size_t i = 0; i < samples; ++i) {
    sim::TrajectorySample s;
    s.time_ns = static_cast<std::int64_t>(sequence * 1000 + i);
    s.tool_id = 1;
    s.position_mm = {0.1 * static_cast<double>(i), 0.25 * static_cast<double>(sequence), 9.5};
    b.trajectory.push_back(s);
  }
  return b;
}

std::string start() {
  auto bytes = sim::encodeRecordingStart(kSceneJson, 1234);
  EXPECT_TRUE(bytes) << bytes.error().message;
  return *bytes;
}

std::unique_ptr<Journal> make(const fs::path& path, SyncPolicy policy = {},
                              Metrics* metrics = nullptr) {
  auto journal = Journal::create(path, start(), policy, metrics);
  EXPECT_TRUE(journal) << journal.error().message;
  return journal ? std::move(journal).value() : nullptr;
}

TEST(SyncPolicy, ParsesEachPolicyAndNamesWhatIsWrong) {
  EXPECT_EQ(parseSyncPolicy("batch")->mode, SyncPolicy::Mode::Batch);
  EXPECT_EQ(parseSyncPolicy("none")->mode, SyncPolicy::Mode::None);
  auto interval = parseSyncPolicy("interval:250");
  ASSERT_TRUE(interval);
  EXPECT_EQ(interval->mode, SyncPolicy::Mode::Interval);
  EXPECT_EQ(interval->interval, 250ms);
  EXPECT_EQ(describe(*interval), "interval:250");
  for (const char* bad : {"interval:0", "interval:", "interval:5x", "interval:60001", "fsync"}) {
    auto p = parseSyncPolicy(bad);
    ASSERT_FALSE(p) << bad;
    EXPECT_NE(p.error().message.find(std::string("--sync ") + bad), std::string::npos)
        << p.error().message;
  }
}

TEST(Journal, RecordsReadBackWholeAndAcknowledgedOnlyAfterTheirSync) {
  const fs::path path = scratchDir("read-back") / "s.journal";
  Metrics metrics;
  auto journal = make(path, {}, &metrics);
  ASSERT_TRUE(journal);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  std::vector<sim::SampleBatch> written;
  std::atomic<int> durable{0};
  std::vector<int> order;
  std::mutex order_mutex;
  for (std::uint64_t k = 1; k <= 200; ++k) {
    written.push_back(batch(k));
    ASSERT_TRUE(journal->append(sim::encodeBatchRecord(written.back())));
    journal->whenDurable([&, k](const sim::Status& s) {
      EXPECT_TRUE(s);
      std::lock_guard lock(order_mutex);
      order.push_back(static_cast<int>(k));
      ++durable;
    });
  }
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (durable < 200 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(1ms);
  ASSERT_EQ(durable.load(), 200);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(order[static_cast<std::size_t>(i)], i + 1);
  // Group commit: each sync covered what was written while the one before ran (at most one
  // per record; on a disk whose sync costs more than a write, far fewer).
  EXPECT_GE(metrics.journal_syncs.load(), 1u);
  EXPECT_LE(metrics.journal_syncs.load(), 200u);
  EXPECT_EQ(journal->bytes(), fs::file_size(path));
  EXPECT_EQ(metrics.journal_bytes.load(), fs::file_size(path));
  journal->close();

  auto recording = sim::decodeRecording(readFile(path));
  ASSERT_TRUE(recording) << recording.error().message;
  EXPECT_EQ(recording->dropped_tail, "");
  EXPECT_EQ(recording->created_unix_ns, 1234);
  EXPECT_EQ(recording->scene.name, "block");
  ASSERT_EQ(recording->batches.size(), written.size());
  for (std::size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(sim::serializeSampleBatch(recording->batches[i]),
              sim::serializeSampleBatch(written[i]))
        << i;
  }
  // Closed: nothing more is taken.
  EXPECT_FALSE(journal->append(sim::encodeBatchRecord(batch(201))));
}

TEST(Journal, ManyWaitersShareOneSync) {
  // 8 threads wait on one writer's records as 8 producers' acknowledgements do.
  const fs::path path = scratchDir("group") / "s.journal";
  Metrics metrics;
  auto journal = make(path, {}, &metrics);
  ASSERT_TRUE(journal);
  constexpr int kRecords = 400;
  std::atomic<int> durable{0};
  std::mutex writer;
  std::vector<std::thread> producers;
  for (int p = 0; p < 8; ++p) {
    producers.emplace_back([&, p] {
      for (int k = 0; k < kRecords / 8; ++k) {
        std::promise<void> acked;
        {
          std::lock_guard lock(writer);  // one writer at a time, as a session's
          ASSERT_TRUE(journal->append(
              sim::encodeBatchRecord(batch(static_cast<std::uint64_t>(p * 1000 + k)))));
          journal->whenDurable([&](const sim::Status& s) {
            EXPECT_TRUE(s);
            ++durable;
            acked.set_value();
          });
        }
        acked.get_future().wait();
      }
    });
  }
  for (auto& t : producers) t.join();
  EXPECT_EQ(durable.load(), kRecords);
  // With 8 waiting at once, syncs are shared: fewer syncs than records.
  EXPECT_LT(metrics.journal_syncs.load(), static_cast<std::uint64_t>(kRecords));
  std::cout << "[ journal ] " << kRecords << " records by 8 producers, "
            << metrics.journal_syncs.load() << " fdatasyncs\n";
}

TEST(Journal, IntervalAndNoneAcknowledgeWhenWritten) {
  for (const char* text : {"interval:50", "none"}) {
    const fs::path path =
        scratchDir(std::string("ack-") + (text[0] == 'n' ? "none" : "iv")) / "s.journal";
    Metrics metrics;
    auto journal = make(path, *parseSyncPolicy(text), &metrics);
    ASSERT_TRUE(journal);
    ASSERT_TRUE(journal->append(sim::encodeBatchRecord(batch(1))));
    bool called = false;
    journal->whenDurable([&](const sim::Status& s) {
      EXPECT_TRUE(s);
      called = true;
    });
    EXPECT_TRUE(called) << text << ": acknowledged at once, on the caller";
    journal->close();  // the last sync of an orderly stop
    auto recording = sim::decodeRecording(readFile(path));
    ASSERT_TRUE(recording);
    EXPECT_EQ(recording->batches.size(), 1u) << text;
  }
}

// A file-size limit makes write(2) fail with EFBIG, as a full disk fails with ENOSPC.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    previous_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &previous_);
    rlimit limit = previous_;
    limit.rlim_cur = bytes;
    ok_ = setrlimit(RLIMIT_FSIZE, &limit) == 0;
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &previous_);
    std::signal(SIGXFSZ, previous_handler_);
  }
  bool ok() const { return ok_; }

 private:
  rlimit previous_{};
  void (*previous_handler_)(int) = nullptr;
  bool ok_ = false;
};

TEST(Journal, AFailedWriteRefusesThatBatchAndKeepsEveryWholeRecord) {
  const fs::path path = scratchDir("full") / "s.journal";
  Metrics metrics;
  auto journal = make(path, {}, &metrics);
  ASSERT_TRUE(journal);
  const std::string record = sim::encodeBatchRecord(batch(1, 200));
  std::size_t kept = 0;
  {
    // Room for the header and two and a half records.
    FileSizeLimit limit(journal->bytes() + 2 * record.size() + record.size() / 2);
    ASSERT_TRUE(limit.ok());
    for (int k = 0; k < 4; ++k) {
      sim::Status s = journal->append(record);
      if (s) {
        ++kept;
        continue;
      }
      EXPECT_NE(s.error().message.find(path.string()), std::string::npos) << s.error().message;
      EXPECT_NE(s.error().message.find("File too large"), std::string::npos) << s.error().message;
      EXPECT_NE(s.error().message.find("nothing of the batch was kept"), std::string::npos);
    }
  }
  EXPECT_EQ(kept, 2u);
  EXPECT_EQ(fs::file_size(path), journal->bytes()) << "cut back to the last whole record";
  EXPECT_EQ(metrics.journal_failures.load(), 2u);
  // The disk has room again: the journal goes on after the last whole record.
  ASSERT_TRUE(journal->append(sim::encodeBatchRecord(batch(2, 200))));
  std::promise<sim::Status> synced;
  journal->whenDurable([&](const sim::Status& s) { synced.set_value(s); });
  ASSERT_TRUE(synced.get_future().get());
  journal->close();
  auto recording = sim::decodeRecording(readFile(path));
  ASSERT_TRUE(recording);
  EXPECT_EQ(recording->dropped_tail, "");
  ASSERT_EQ(recording->batches.size(), 3u);
  EXPECT_EQ(recording->batches[2].sequence, 2u);
}

TEST(Journal, ReopenCutsATornTailAndAppendsAfterTheLastWholeRecord) {
  const fs::path path = scratchDir("reopen") / "s.journal";
  {
    auto journal = make(path);
    ASSERT_TRUE(journal);
    for (std::uint64_t k = 1; k <= 3; ++k) {
      ASSERT_TRUE(journal->append(sim::encodeBatchRecord(batch(k))));
    }
  }
  const std::uint64_t whole = fs::file_size(path);
  std::ofstream(path, std::ios::binary | std::ios::app) << std::string("\x30\x00\x00", 3);
  auto recording = sim::decodeRecording(readFile(path));
  ASSERT_TRUE(recording);
  EXPECT_EQ(recording->valid_bytes, whole);
  EXPECT_NE(recording->dropped_tail.find("at byte " + std::to_string(whole)), std::string::npos)
      << recording->dropped_tail;
  {
    auto journal = Journal::reopen(path, recording->valid_bytes, {}, nullptr);
    ASSERT_TRUE(journal) << journal.error().message;
    EXPECT_EQ(fs::file_size(path), whole);
    ASSERT_TRUE((*journal)->append(sim::encodeBatchRecord(batch(4))));
  }
  auto after = sim::decodeRecording(readFile(path));
  ASSERT_TRUE(after);
  EXPECT_EQ(after->dropped_tail, "");
  ASSERT_EQ(after->batches.size(), 4u);
  EXPECT_EQ(after->batches[3].sequence, 4u);
  // An existing journal is never made again over.
  auto again = Journal::create(path, start(), {}, nullptr);
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().message.find("exists"), std::string::npos);
}

TEST(Journal, ALostOrCorruptTailCostsExactlyTheRecordsFromTheDamageOn) {
  // What a power loss does to writes whose sync had not completed: the file ends anywhere after
  // the synced length, or holds garbage there. Every record before the damage is kept, none
  // after, and each kept one is the one written.
  const fs::path path = scratchDir("power") / "s.journal";
  std::vector<std::uint64_t> ends;  // where each record ends
  std::vector<sim::SampleBatch> written;
  {
    auto journal = make(path);
    ASSERT_TRUE(journal);
    ends.push_back(journal->bytes());  // the header's end
    for (std::uint64_t k = 1; k <= 60; ++k) {
      written.push_back(batch(k, 1 + k % 7));
      ASSERT_TRUE(journal->append(sim::encodeBatchRecord(written.back())));
      ends.push_back(journal->bytes());
    }
  }
  const std::string whole = readFile(path);
  std::mt19937_64 random(20261224);
  for (int trial = 0; trial < 400; ++trial) {
    std::string damaged = whole;
    const std::uint64_t synced = ends[random() % ends.size()];
    const std::uint64_t at = synced + random() % (whole.size() - synced + 1);
    const bool corrupt = trial % 2 == 1 && at < whole.size();
    if (corrupt) {
      damaged[at] = static_cast<char>(damaged[at] ^ (1 + random() % 255));
    } else {
      damaged.resize(at);
    }
    // The records that end at or before the damage (a truncation at a record's end keeps it).
    std::size_t expected = 0;
    while (expected + 1 < ends.size() && ends[expected + 1] <= at) {
      ++expected;
    }
    auto recording = sim::decodeRecording(damaged);
    ASSERT_TRUE(recording) << "trial " << trial << ": " << recording.error().message;
    ASSERT_EQ(recording->batches.size(), expected)
        << "trial " << trial << (corrupt ? ": byte flipped at " : ": cut at ") << at;
    EXPECT_EQ(recording->valid_bytes, ends[expected]);
    EXPECT_GE(recording->valid_bytes, synced) << "a synced record was lost";
    for (std::size_t i = 0; i < expected; ++i) {
      ASSERT_EQ(recording->batches[i].sequence, written[i].sequence);
    }
    if (ends[expected] < damaged.size()) {
      EXPECT_NE(recording->dropped_tail.find("at byte " + std::to_string(ends[expected])),
                std::string::npos)
          << recording->dropped_tail;
    }
  }
}

TEST(Journal, RemoveDeletesTheFile) {
  const fs::path path = scratchDir("remove") / "s.journal";
  auto journal = make(path);
  ASSERT_TRUE(journal);
  ASSERT_TRUE(journal->append(sim::encodeBatchRecord(batch(1))));
  ASSERT_TRUE(journal->remove());
  EXPECT_FALSE(fs::exists(path));
}

TEST(DataDirectory, IsOneServersAndListsItsJournals) {
  const fs::path dir = scratchDir("data") / "nested";
  auto data = DataDirectory::open(dir);
  ASSERT_TRUE(data) << data.error().message;
  auto second = DataDirectory::open(dir);
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("in use by another dextwin-server (pid " +
                                        std::to_string(::getpid()) + ")"),
            std::string::npos)
      << second.error().message;
  std::ofstream(dir / "b.journal") << "x";
  std::ofstream(dir / "a.journal") << "x";
  std::ofstream(dir / "c.journal.tmp") << "x";  // a making that never finished
  std::ofstream(dir / "notes.txt") << "x";
  EXPECT_EQ(data->journals(), (std::vector<std::string>{"a", "b"}));
  EXPECT_FALSE(fs::exists(dir / "c.journal.tmp"));
  { DataDirectory moved = std::move(data).value(); }  // let go
  EXPECT_TRUE(DataDirectory::open(dir));

  const fs::path plain = scratchDir("file") / "plain";
  std::ofstream(plain) << "x";
  auto file = DataDirectory::open(plain);
  ASSERT_FALSE(file);
  EXPECT_NE(file.error().message.find("--data " + plain.string()), std::string::npos)
      << file.error().message;
}

}  // namespace
}  // namespace dextwin::server
