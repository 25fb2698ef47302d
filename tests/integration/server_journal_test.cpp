// dextwin-server with --data, as a program on 127.0.0.1 at ports it picks: nothing it
// acknowledged is lost. A restart brings every session back with the same figures to the last bit
// and the same snapshot bytes; kill -9 at random points while a producer streams the pocket at
// 2 kHz loses no acknowledged batch and doubles none (the producer resumes from its last
// acknowledgement, the server acknowledges again what it held); a journal cut or corrupted
// anywhere after its synced length (what a power loss leaves) keeps exactly the whole records
// before the damage; a full disk refuses batches by name while the session goes on serving.
#include "server_client.h"

#include "dextwin/sim/process/analyses.h"
#include "dextwin/sim/process/figures.h"
#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/process/session.h"
#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"
#include "scene_json.h"
#include "server_process.h"
#include "server_requests.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

namespace dextwin {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kH = 0.5;  // mm: the lattice here (coarse: fast on 2 cores)

std::string readFile(const fs::path& path) {
  return test::readFile(path.string());
}

std::string sceneJson(const std::string& name) {
  return test::standardSceneJson(name, kH);
}

std::vector<sim::SampleBatch> recorded(const std::string& scene_name) {
  auto scene = sim::loadSceneJson(sceneJson(scene_name));
  EXPECT_TRUE(scene) << scene.error().message;
  sim::RecordOptions options;
  options.producer_id = "machine-" + scene_name;
  auto batches = sim::recordScene(*scene, options);
  EXPECT_TRUE(batches) << batches.error().message;
  return batches ? *batches : std::vector<sim::SampleBatch>{};
}

// The figures that describe the model, as the literal text the server wrote them in: its
// doubles are printed exactly (the shortest text that reads back to the same bits), so equal
// text is equal bits. (Boost.JSON 1.81's parser rounds some numbers by an ulp, so the figures
// are compared as text, not parsed.)
std::string modelFigures(const std::string& text) {
  static const std::vector<std::string> keys{"removed_volume_mm3",
                                             "final_volume_mm3",
                                             "dexel_mean_removed_mm3",
                                             "removed_error_bound_mm3",
                                             "removed_volume_by_grid_mm3",
                                             "final_volume_by_grid_mm3",
                                             "dexels",
                                             "intervals",
                                             "stored_intervals",
                                             "cut",
                                             "surface_area_mm2",
                                             "trajectory_samples",
                                             "version"};
  std::string out;
  for (const std::string& key : keys) {
    // The value after "key": a number, or an object or array without nesting of its own kind.
    const std::regex value("\"" + key + "\":(\\{[^}]*\\}|\\[[^\\]]*\\]|[^,}\\]]+)");
    std::smatch m;
    if (!std::regex_search(text, m, value)) {
      out += key + " missing\n";
      continue;
    }
    out += key + " " + m[1].str() + "\n";
  }
  return out;
}

// The same batches applied by an in-process Session, its figures taken as the server takes them
// (over the published surface when no chunk is dirty).
std::string offlineFigures(const std::string& scene_name,
                           const std::vector<sim::SampleBatch>& batches) {
  auto scene = sim::loadSceneJson(sceneJson(scene_name));
  EXPECT_TRUE(scene);
  auto session = sim::Session::create(*scene);
  EXPECT_TRUE(session) << session.error().message;
  for (const sim::SampleBatch& b : batches) EXPECT_TRUE(session->apply(b).accepted);
  session->updateMesh();
  auto analyses = sim::analyzeProcesses(*scene);
  sim::PristineChunkCache cache;
  boost::json::object f = sim::figures(*scene, session->simulation(), nullptr,
                                       analyses ? *analyses : sim::ProcessAnalyses{}, 1,
                                       sim::FigureTimings{}, session->snapshot().get(), &cache);
  f["trajectory_samples"] = session->trajectorySamples();
  f["version"] = session->version();
  return modelFigures(boost::json::serialize(f));
}

std::uint64_t samplesUpTo(const std::vector<sim::SampleBatch>& batches, std::uint64_t sequence) {
  std::uint64_t n = 0;
  for (const auto& b : batches) {
    if (b.sequence <= sequence) n += b.trajectory.size();
  }
  return n;
}

// A TCP connection of the test's own (the file descriptor closed when it goes).
class RawConnection {
 public:
  explicit RawConnection(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ =
        fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  bool connected() const { return connected_; }
  bool send(const std::string& bytes) {
    return ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
           static_cast<ssize_t>(bytes.size());
  }
  // What arrives within `timeout` (up to the first `\r\n\r\n` when `headers`).
  std::string receive(std::chrono::milliseconds timeout) {
    timeval tv{static_cast<time_t>(timeout.count() / 1000),
               static_cast<suseconds_t>(timeout.count() % 1000 * 1000)};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string out;
    char buffer[4096];
    while (out.find("\r\n\r\n") == std::string::npos) {
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) break;
      out.append(buffer, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

class ServerJournal : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("dextwin-journal-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    data_ = dir_ / "data";
  }
  void TearDown() override {
    if (server_) {
      if (HasFailure()) std::cerr << "dextwin-server log:\n" << server_->log() << "\n";
      server_->stop();
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Starts the server on the data directory (through `wrapper`, e.g. prlimit, when given) and
  // waits until /readyz says it recovered everything.
  void start(const std::vector<std::string>& wrapper = {},
             const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = wrapper;
    args.push_back(DEXTWIN_SERVER);
    for (const char* a : {"--no-demo", "--no-grpc", "--http", "127.0.0.1:0", "--log-level", "info"})
      args.emplace_back(a);
    args.push_back("--data");
    args.push_back(data_.string());
    args.insert(args.end(), extra.begin(), extra.end());
    const std::string binary = args.front();
    args.erase(args.begin());
    server_.reset();
    server_ = std::make_unique<test::ServerProcess>(
        binary, args, (dir_ / ("server-" + std::to_string(++starts_) + ".log")).string());
    url_.host = "127.0.0.1";
    url_.port = std::to_string(server_->httpPort());
    const auto deadline = Clock::now() + 60s;
    for (;;) {
      auto r = cli::httpRequest(url_, "GET", "/readyz", "", 5s);
      if (r.ok() && r.value->status == 200) break;
      ASSERT_LT(Clock::now(), deadline) << "not ready within 60 s";
      std::this_thread::sleep_for(20ms);
    }
  }
  cli::HttpReply request(const std::string& method, const std::string& target,
                         const std::string& body = "") {
    return test::request(url_, method, target, body);
  }
  boost::json::value json(const cli::HttpReply& r) { return test::json(r); }
  void makeSession(const std::string& id, const std::string& scene_name) {
    const cli::HttpReply r =
        request("POST", "/api/v1/sessions",
                "{\"id\":\"" + id + "\",\"scene\":" + sceneJson(scene_name) + "}");
    ASSERT_EQ(r.status, 201) << r.body;
  }
  std::string figures(const std::string& id) {
    const cli::HttpReply r = request("GET", "/api/v1/sessions/" + id + "/figures");
    EXPECT_EQ(r.status, 200) << r.body;
    return modelFigures(r.body);
  }
  boost::json::value info(const std::string& id) {
    const cli::HttpReply r = request("GET", "/api/v1/sessions/" + id);
    EXPECT_EQ(r.status, 200) << r.body;
    return json(r);
  }

  struct Streamed {
    std::uint64_t acked = 0;  // the highest sequence acknowledged as accepted
    std::size_t accepted = 0, duplicates = 0, refused = 0;
    std::string first_refusal;
  };
  // Streams batches[from...] over /ws/ingest, one in flight, each sent when its last sample was
  // measured (`paced`, at machine speed) or at once. Returns at the end, or when the connection
  // fails (the server died; an ack is waited for 60 s at most, for a loaded machine): what was
  // acknowledged.
  Streamed stream(const std::string& id, const std::vector<sim::SampleBatch>& batches,
                  std::size_t from, bool paced) {
    Streamed out;
    auto ingest = cli::IngestStream::open(url_, id, 60s);
    if (!ingest.ok()) return out;
    const Clock::time_point t0 = Clock::now();
    const std::int64_t first_ns =
        from < batches.size() ? batches[from].trajectory.back().time_ns : 0;
    for (std::size_t i = from; i < batches.size(); ++i) {
      if (paced) {
        std::this_thread::sleep_until(
            t0 + std::chrono::nanoseconds(batches[i].trajectory.back().time_ns - first_ns));
      }
      if (!ingest.value->send(sim::serializeSampleBatch(batches[i])).message.empty()) break;
      std::string bytes;
      if (!ingest.value->receive(bytes).message.empty()) break;
      auto ack = sim::parseBatchAck(bytes);
      if (!ack) break;
      const sim::BatchOutcome& o = ack->outcome;
      EXPECT_EQ(o.sequence, batches[i].sequence);
      if (o.accepted) {
        out.acked = o.sequence;
        ++(o.duplicate ? out.duplicates : out.accepted);
      } else {
        if (out.refused++ == 0) out.first_refusal = o.field + ": " + o.reason;
      }
    }
    ingest.value->close();
    return out;
  }
  // The batch index after sequence `acked` (sequences start at 1 and rise by one).
  static std::size_t after(std::uint64_t acked) { return static_cast<std::size_t>(acked); }

  fs::path dir_, data_;
  int starts_ = 0;
  std::unique_ptr<test::ServerProcess> server_;
  cli::ServerUrl url_;
};

TEST_F(ServerJournal, ARestartBringsBackEverySessionToTheLastBit) {
  const auto pocket = recorded("pocket");
  const auto scallops = recorded("scallops");
  ASSERT_GT(pocket.size(), 300u);
  start();
  makeSession("pocket", "pocket");
  makeSession("scallops", "scallops");
  EXPECT_EQ(stream("pocket", pocket, 0, false).acked, pocket.back().sequence);
  EXPECT_EQ(stream("scallops", scallops, 0, false).acked, scallops.back().sequence);
  const std::string snapshot_query = "/snapshot?width=320&height=180&min_version=";
  std::map<std::string, std::string> before;
  std::map<std::string, std::string> images;
  for (const std::string id : {"pocket", "scallops"}) {
    before[id] = figures(id);
    const std::uint64_t version = info(id).at("version").to_number<std::uint64_t>();
    const cli::HttpReply png =
        request("GET", "/api/v1/sessions/" + id + snapshot_query + std::to_string(version));
    ASSERT_EQ(png.status, 200) << png.body;
    images[id] = png.body;
  }
  // Every sync covered at least one batch; group commit may cover several.
  const std::string metrics = request("GET", "/metrics").body;
  EXPECT_NE(metrics.find("dextwin_journal_syncs_total"), std::string::npos);

  for (int restart = 0; restart < 2; ++restart) {  // an orderly stop, then kill -9
    if (restart == 0) {
      EXPECT_EQ(server_->stop(), 0);
    } else {
      ::kill(server_->pid(), SIGKILL);
      server_->stop();
    }
    start();
    for (const std::string id : {"pocket", "scallops"}) {
      EXPECT_EQ((figures(id)), before[id]) << id << " after restart " << restart;
      const std::uint64_t version = info(id).at("version").to_number<std::uint64_t>();
      const cli::HttpReply png =
          request("GET", "/api/v1/sessions/" + id + snapshot_query + std::to_string(version));
      ASSERT_EQ(png.status, 200) << png.body;
      EXPECT_EQ(png.body, images[id]) << id << ": the snapshot's bytes after restart " << restart;
    }
    EXPECT_NE(server_->log().find("session pocket: recovered " + std::to_string(pocket.size()) +
                                  " batches"),
              std::string::npos)
        << server_->log();
  }
  // The producer resends everything: all acknowledged again, nothing applied twice.
  const Streamed again = stream("pocket", pocket, 0, false);
  EXPECT_EQ(again.duplicates, pocket.size());
  EXPECT_EQ(again.accepted, 0u);
  // And the offline engine on the same batches gives the same figures, to the last bit.
  EXPECT_EQ((figures("pocket")), (offlineFigures("pocket", pocket)));
  EXPECT_EQ((figures("scallops")), (offlineFigures("scallops", scallops)));
}

TEST_F(ServerJournal, EveryStandardRecordingReplaysToOneModelAtAnySpeedAndAfterARestart) {
  // `dextwin record` and `dextwin replay` as a user runs them: each standard scene with a
  // recording (broaching has none: its teeth's strokes are not samples of one tool) replayed as
  // fast as the server takes it and at 40 times machine speed, into two sessions of one server.
  const std::vector<std::string> scenes{"pocket", "scallops", "turning", "grinding"};
  start();
  for (const std::string& name : scenes) {
    const fs::path scene = dir_ / (name + ".json");
    std::ofstream(scene) << sceneJson(name);
    const fs::path recording = dir_ / (name + ".dxr");
    ASSERT_EQ(std::system((std::string(DEXTWIN_CLI) + " record " + scene.string() + " --out " +
                           recording.string() + " > /dev/null")
                              .c_str()),
              0);
    for (const char* speed : {"max", "40"}) {
      const std::string command = std::string(DEXTWIN_CLI) + " replay " + recording.string() +
                                  " --server http://127.0.0.1:" + url_.port + " --session " + name +
                                  "-" + speed + " --speed " + speed + " > /dev/null";
      ASSERT_EQ(std::system(command.c_str()), 0) << command;
    }
  }
  const auto snapshot = [&](const std::string& id) {
    const std::uint64_t version = info(id).at("version").to_number<std::uint64_t>();
    const cli::HttpReply png =
        request("GET", "/api/v1/sessions/" + id +
                           "/snapshot?width=320&height=180&min_version=" + std::to_string(version));
    EXPECT_EQ(png.status, 200) << png.body;
    return png.body;
  };
  std::map<std::string, std::string> figures_of, image_of;
  for (const std::string& name : scenes) {
    figures_of[name] = figures(name + "-max");
    image_of[name] = snapshot(name + "-max");
    EXPECT_EQ(figures(name + "-40"), figures_of[name]) << name;
    EXPECT_EQ(snapshot(name + "-40"), image_of[name]) << name << ": the snapshot's bytes";
    auto batches = sim::readRecording((dir_ / (name + ".dxr")).string());
    ASSERT_TRUE(batches) << batches.error().message;
    EXPECT_EQ(offlineFigures(name, batches->batches), figures_of[name]) << name;
  }
  ::kill(server_->pid(), SIGKILL);
  server_->stop();
  start();
  for (const std::string& name : scenes) {
    for (const char* speed : {"max", "40"}) {
      const std::string id = name + "-" + speed;
      EXPECT_EQ(figures(id), figures_of[name]) << id << " after kill -9";
      EXPECT_EQ(snapshot(id), image_of[name]) << id << ": the snapshot's bytes after kill -9";
    }
  }
}

TEST_F(ServerJournal, KillNineWhileStreamingLosesAndDoublesNothingAcknowledged) {
  // The pocket at 2 kHz (16.8 s at machine speed), the server killed at random points at least 50
  // times on the way; after each restart the producer resumes after its last acknowledgement.
  const auto pocket = recorded("pocket");
  ASSERT_GT(pocket.size(), 300u);
  const std::int64_t span_ns = pocket.back().trajectory.back().time_ns;
  // 50 in the suite; more by hand: DEXTWIN_KILL_TRIALS=500 server_journal_tests
  // --gtest_filter=*Kill*
  const int kKills =
      std::getenv("DEXTWIN_KILL_TRIALS") ? std::atoi(std::getenv("DEXTWIN_KILL_TRIALS")) : 50;
  std::mt19937_64 random(0xD3C7);
  start();
  makeSession("pocket", "pocket");
  std::uint64_t acked = 0;
  int kills = 0;
  std::size_t duplicates = 0;
  // About 90 s under ASan on 2 cores (a restart there takes a second or two).
  const auto deadline = Clock::now() + 240s + 6s * kKills;
  // Should the stream end before the 50th kill, the producer sends it all again (each batch
  // acknowledged as held) and the kills go on.
  while (acked < pocket.back().sequence || kills < kKills) {
    const std::size_t from = acked < pocket.back().sequence ? after(acked) : 0;
    ASSERT_LT(Clock::now(), deadline) << kills << " kills, acknowledged up to " << acked;
    // Nothing acknowledged is missing, nothing is doubled: the session holds every batch up to
    // the last acknowledgement (perhaps a few more it wrote but could not acknowledge), and the
    // samples of exactly the batches it holds.
    const boost::json::value held = info("pocket");
    const std::uint64_t last = held.at("last_sequence").to_number<std::uint64_t>();
    ASSERT_GE(last, acked) << "an acknowledged batch was lost at kill " << kills;
    ASSERT_EQ(held.at("trajectory_samples").to_number<std::uint64_t>(), samplesUpTo(pocket, last));
    std::thread killer;
    // Two trials in three at machine speed, the kill somewhere in the stream that is left; every
    // third as fast as the server takes batches, the kill within 5 to 25 ms: between a record's
    // write and its acknowledgement more often.
    const bool paced = kills % 3 != 2;
    if (kills < kKills) {
      const std::int64_t left_ns = span_ns - pocket[from].trajectory.front().time_ns;
      const std::int64_t mean_ms =
          std::max<std::int64_t>(60, left_ns / 1'000'000 / (kKills - kills + 1));
      const auto delay = paced ? std::chrono::milliseconds(20 + random() % (2 * mean_ms))
                               : std::chrono::milliseconds(5 + random() % 20);
      const pid_t pid = server_->pid();
      killer = std::thread([pid, delay] {
        std::this_thread::sleep_for(delay);
        ::kill(pid, SIGKILL);
      });
    }
    const Streamed s = stream("pocket", pocket, from, paced || kills >= kKills);
    EXPECT_EQ(s.refused, 0u) << s.first_refusal;
    acked = std::max(acked, s.acked);
    duplicates += s.duplicates;
    if (killer.joinable()) {
      killer.join();
      ++kills;
      server_->stop();
      start();
    }
  }
  EXPECT_GE(kills, kKills);
  std::cout << "[ kill -9 ] " << kills << " kills while streaming " << pocket.size()
            << " batches at 2 kHz; " << duplicates
            << " batches resent after a kill were acknowledged as held\n";
  EXPECT_EQ((figures("pocket")), (offlineFigures("pocket", pocket)));
}

TEST_F(ServerJournal, APowerLossKeepsExactlyTheWholeRecordsBeforeTheDamage) {
  const auto pocket = recorded("pocket");
  start();
  makeSession("pocket", "pocket");
  ASSERT_EQ(stream("pocket", pocket, 0, false).acked, pocket.back().sequence);
  server_->stop();
  const fs::path journal = data_ / "pocket.journal";
  const std::string whole = readFile(journal);
  auto decoded = sim::RecordingReader::open(whole);
  ASSERT_TRUE(decoded) << decoded.error().message;
  std::vector<std::uint64_t> ends{decoded->validBytes()};  // the header's end, then each record's
  while (decoded->next()) ends.push_back(decoded->validBytes());
  ASSERT_EQ(ends.size(), pocket.size() + 1);

  // 6 in the suite (2 in the sanitizer run: a cut and a flipped byte); more by hand:
  // DEXTWIN_DAMAGE_TRIALS=100 server_journal_tests --gtest_filter=*PowerLoss*
  const int kTrials =
      std::getenv("DEXTWIN_DAMAGE_TRIALS") ? std::atoi(std::getenv("DEXTWIN_DAMAGE_TRIALS")) : 6;
  std::mt19937_64 random(20261224);
  for (int trial = 0; trial < kTrials; ++trial) {
    // The damage lies anywhere after the header; the batches before it are what a sync made
    // durable, and they must all come back.
    const std::uint64_t at = ends[0] + random() % (whole.size() - ends[0]);
    std::string damaged = whole;
    const bool corrupt = trial % 2 == 1;
    if (corrupt) {
      damaged[at] = static_cast<char>(damaged[at] ^ 0x5A);
    } else {
      damaged.resize(at);
    }
    std::ofstream(journal, std::ios::binary | std::ios::trunc) << damaged;
    std::size_t kept = 0;
    while (kept + 1 < ends.size() && ends[kept + 1] <= at) ++kept;
    start();
    const boost::json::value held = info("pocket");
    EXPECT_EQ(held.at("last_sequence").to_number<std::uint64_t>(), kept)
        << (corrupt ? "byte flipped at " : "cut at ") << at;
    EXPECT_EQ(held.at("trajectory_samples").to_number<std::uint64_t>(), samplesUpTo(pocket, kept));
    if (ends[kept] < damaged.size()) {
      EXPECT_NE(server_->log().find("at byte " + std::to_string(ends[kept])), std::string::npos)
          << server_->log();
    }
    EXPECT_EQ(fs::file_size(journal), ends[kept]) << "the tail is cut off";
    // The producer resumes after what the server holds; the end is the whole pocket.
    const Streamed s = stream("pocket", pocket, after(kept), false);
    EXPECT_EQ(s.acked, pocket.back().sequence);
    EXPECT_EQ(s.accepted, pocket.size() - kept);
    server_->stop();
    ASSERT_EQ(readFile(journal).substr(ends[0]), whole.substr(ends[0]))
        << "the resumed journal holds the same records";
  }
  start();
  EXPECT_EQ((figures("pocket")), (offlineFigures("pocket", pocket)));
}

TEST_F(ServerJournal, AFullDiskRefusesBatchesByNameAndTheSessionGoesOnServing) {
  // A file-size limit fails the journal's writes (EFBIG), as a full disk does (ENOSPC).
  const auto pocket = recorded("pocket");
  start();
  makeSession("pocket", "pocket");
  server_->stop();
  const std::uint64_t limit = 400'000;
  start({"/usr/bin/prlimit", "--fsize=" + std::to_string(limit), "--"});
  const Streamed s = stream("pocket", pocket, 0, false);
  EXPECT_GT(s.accepted, 10u);
  EXPECT_LT(s.acked, pocket.back().sequence);
  EXPECT_EQ(s.accepted + s.refused, pocket.size());
  EXPECT_NE(s.first_refusal.find("batch: "), std::string::npos) << s.first_refusal;
  EXPECT_NE(s.first_refusal.find("File too large"), std::string::npos) << s.first_refusal;
  EXPECT_NE(s.first_refusal.find("pocket.journal"), std::string::npos) << s.first_refusal;
  // It goes on serving: figures and a snapshot of what it holds.
  const boost::json::value held = info("pocket");
  EXPECT_EQ(held.at("last_sequence").to_number<std::uint64_t>(), s.acked);
  EXPECT_EQ(request("GET", "/api/v1/sessions/pocket/figures").status, 200);
  EXPECT_EQ(request("GET", "/api/v1/sessions/pocket/snapshot?width=160&height=90").status, 200);
  EXPECT_LE(fs::file_size(data_ / "pocket.journal"), limit);
  // With room again: exactly what was acknowledged came back, and the rest goes on.
  server_->stop();
  start();
  EXPECT_EQ(info("pocket").at("last_sequence").to_number<std::uint64_t>(), s.acked);
  const Streamed rest = stream("pocket", pocket, after(s.acked), false);
  EXPECT_EQ(rest.refused, 0u) << rest.first_refusal;
  EXPECT_EQ((figures("pocket")), (offlineFigures("pocket", pocket)));
}

TEST_F(ServerJournal, OtherSessionsGoOnThroughAbuse) {
  // One machine streams the pocket at 2 kHz while others misbehave: a producer that disconnects
  // in the middle of a batch, a client that opens 1 000 connections to a server that may hold 256
  // file descriptors, a batch of the largest size allowed. The machine's every batch is
  // acknowledged, and the server serves as before once the abuse ends.
  rlimit files{};
  getrlimit(RLIMIT_NOFILE, &files);
  if (files.rlim_cur < 1200 && files.rlim_max >= 1200) {
    files.rlim_cur = 1200;  // this test's own 1 000 connections
    setrlimit(RLIMIT_NOFILE, &files);
  }
  ASSERT_GE(files.rlim_cur, 1200u) << "the test needs 1 200 file descriptors";
  const auto pocket = recorded("pocket");
  start({"/usr/bin/prlimit", "--nofile=256", "--"});
  makeSession("steady", "pocket");
  makeSession("big", "pocket");
  std::vector<sim::SampleBatch> first(pocket.begin(), pocket.begin() + 100);  // 5 s
  Streamed steady;
  std::thread machine([&] { steady = stream("steady", first, 0, true); });

  {  // A producer that sends half a batch and goes.
    RawConnection c(server_->httpPort());
    ASSERT_TRUE(c.connected());
    ASSERT_TRUE(
        c.send("GET /ws/ingest?session=big HTTP/1.1\r\nHost: 127.0.0.1\r\n"
               "Upgrade: websocket\r\nConnection: Upgrade\r\n"
               "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
               "Sec-WebSocket-Version: 13\r\n\r\n"));
    EXPECT_NE(c.receive(5s).find("101 Switching Protocols"), std::string::npos);
    const std::string batch = sim::serializeSampleBatch(pocket[0]);
    ASSERT_GT(batch.size(), 2000u);
    std::string frame{'\x82',
                      '\xFE',
                      static_cast<char>(batch.size() >> 8),
                      static_cast<char>(batch.size() & 0xFF),
                      '\x01',
                      '\x02',
                      '\x03',
                      '\x04'};
    for (std::size_t i = 0; i < 1000; ++i)
      frame += static_cast<char>(batch[i] ^ "\x01\x02\x03\x04"[i % 4]);
    ASSERT_TRUE(c.send(frame));
  }
  {  // 1 000 connections at once, every other one sending garbage, held for a second.
    std::vector<std::unique_ptr<RawConnection>> crowd;
    for (int i = 0; i < 1000; ++i) {
      crowd.push_back(std::make_unique<RawConnection>(server_->httpPort()));
      if (i % 2 == 1 && crowd.back()->connected())
        (void)crowd.back()->send("\x16\x03garbage\r\n\r\n");
    }
    std::this_thread::sleep_for(1s);
  }
  // The largest batch allowed: a million samples (of the air above the stock: nothing to cut).
  sim::SampleBatch largest;
  largest.producer_id = "big";
  largest.sequence = 1;
  for (std::size_t i = 0; i < sim::kMaxBatchTrajectorySamples; ++i) {
    sim::TrajectorySample sample;
    sample.time_ns = static_cast<std::int64_t>(i) * 500'000;
    sample.tool_id = 1;
    sample.position_mm = {50.0 + 40.0 * std::sin(1e-4 * static_cast<double>(i)), 50.0, 80.0};
    largest.trajectory.push_back(sample);
  }
  const Streamed big = stream("big", {largest}, 0, false);
  EXPECT_EQ(big.accepted, 1u) << big.first_refusal;
  machine.join();
  EXPECT_EQ(steady.acked, first.back().sequence) << steady.first_refusal;
  EXPECT_EQ(steady.refused, 0u) << steady.first_refusal;
  // It ran out of file descriptors on the way (and waited instead of spinning).
  EXPECT_NE(server_->log().find("accepting a connection failed"), std::string::npos);
  // Served as before: a request, a new session, the figures of the one that went on.
  EXPECT_EQ(request("GET", "/healthz").status, 200);
  makeSession("after", "pocket");
  EXPECT_EQ(info("steady").at("last_sequence").to_number<std::uint64_t>(), first.back().sequence);
  EXPECT_EQ(info("big").at("trajectory_samples").to_number<std::uint64_t>(),
            sim::kMaxBatchTrajectorySamples);
  // And the largest batch is in the journal: it comes back after a restart.
  server_->stop();
  start();
  EXPECT_EQ(info("big").at("trajectory_samples").to_number<std::uint64_t>(),
            sim::kMaxBatchTrajectorySamples);
}

TEST_F(ServerJournal, OneServerPerDirectoryAndADeletedSessionTakesItsJournal) {
  start();
  makeSession("a", "pocket");
  EXPECT_TRUE(fs::exists(data_ / "a.journal"));
  // A second server on the same directory is refused, naming it and the first one's pid.
  const fs::path log = dir_ / "second.log";
  const std::string command = std::string(DEXTWIN_SERVER) +
                              " --no-demo --no-grpc --http 127.0.0.1:0 --data " + data_.string() +
                              " 2> " + log.string() + " > /dev/null";
  const int status = std::system(command.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(readFile(log).find("in use by another dextwin-server (pid " +
                               std::to_string(server_->pid()) + ")"),
            std::string::npos)
      << readFile(log);
  EXPECT_EQ(request("DELETE", "/api/v1/sessions/a").status, 204);
  EXPECT_FALSE(fs::exists(data_ / "a.journal"));
  // A journal that cannot be read is set aside, not lost, and the server starts.
  server_->stop();
  std::ofstream(data_ / "broken.journal") << "not a journal";
  start();
  EXPECT_EQ(request("GET", "/api/v1/sessions/broken").status, 404);
  EXPECT_TRUE(fs::exists(data_ / "broken.journal.unreadable"));
  EXPECT_NE(server_->log().find("broken.journal: not a dextwin recording"), std::string::npos)
      << server_->log();
}

}  // namespace
}  // namespace dextwin
