// The dextwin CLI's commands of a live session — snapshot, watch, figures — run as programs
// against a real dextwin-server on 127.0.0.1 (ports it picks) fed by `dextwin record` and
// `dextwin replay` of the pocket scene: the images are what the server renders, of the size
// asked for, in the format the file's extension names; the figures are the server's; watch
// saves the frames asked for and measures their rate and latency. Wrong arguments exit 2 naming
// the option or value, an unknown session or an unwritable file 1 with the reason, a server that
// cannot be reached 3; every subcommand has --help; the progress bar shows on a terminal only.
#include "scene_json.h"
#include "server_process.h"
#include "server_requests.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

namespace dextwin {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr double kH = 0.5;  // mm: the pocket's lattice here (coarse: a fast test on 2 cores)
constexpr double kPocketRemovedMm3 = 48655.23;  // DESIGN.md's exact answer

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// A TCP port on 127.0.0.1 that nothing listens on: bound by the test and closed again.
int unusedPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  socklen_t size = sizeof address;
  EXPECT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size), 0);
  close(fd);
  return ntohs(address.sin_port);
}

// The image's size and channels as OpenImageIO reads the file ({0, 0, 0}: not readable).
struct ImageSize {
  int width = 0, height = 0, channels = 0;
  std::string format;
};
ImageSize imageSize(const fs::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  ImageSize s{spec.width, spec.height, spec.nchannels, in->format_name()};
  in->close();
  return s;
}

// Figures without what differs between two requests of the same state: the time they took and
// what the server's mesh cache held.
boost::json::value withoutRunState(boost::json::value figures) {
  boost::json::object& o = figures.as_object();
  o.erase("timings_ms");
  if (boost::json::value* e = o.if_contains("volume_estimator"); e && e->is_object()) {
    e->as_object().erase("ms");
    e->as_object().erase("cached_chunks");
  }
  return figures;
}

class CliServer : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("dextwin-cli-server-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (server_) {
      if (HasFailure()) std::cerr << "dextwin-server log:\n" << server_->log() << "\n";
      const int status = server_->stop();
      EXPECT_FALSE(server_->killed()) << "dextwin-server did not stop on SIGTERM within 20 s";
      EXPECT_EQ(status, 0) << "dextwin-server's exit status";
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }

  fs::path path(const std::string& name) const { return dir_ / name; }

  void startServer() {
    server_ = std::make_unique<test::ServerProcess>(
        DEXTWIN_SERVER,
        std::vector<std::string>{"--no-demo", "--no-grpc", "--http", "127.0.0.1:0", "--log-level",
                                 "info"},
        path("server.log").string());
    url_.host = "127.0.0.1";
    url_.port = std::to_string(server_->httpPort());
  }
  std::string serverUrl() const { return "http://127.0.0.1:" + url_.port; }

  // Runs `dextwin <args>` with stdout and stderr into files (`name`.out, `name`.err), bounded
  // by `timeout` (then killed: exit code 124).
  CliRun dextwin(const std::string& args, const std::string& name = "cli",
                 int timeout_s = 120) const {
    const fs::path out = path(name + ".out"), err = path(name + ".err");
    const std::string command = "timeout -s KILL " + std::to_string(timeout_s) + " " +
                                quoted(DEXTWIN_CLI) + " " + args + " >" + quoted(out.string()) +
                                " 2>" + quoted(err.string()) + " </dev/null";
    const int status = std::system(command.c_str());
    CliRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (run.exit_code == 137) run.exit_code = 124;
    run.out = test::readFile(out.string());
    run.err = test::readFile(err.string());
    return run;
  }
  // `dextwin record` of the pocket at the test's lattice; the recording's path.
  fs::path recordPocket() {
    const fs::path scene = path("pocket.json"), recording = path("pocket.dxr");
    std::ofstream(scene) << test::standardSceneJson("pocket", kH);
    const CliRun run = dextwin(
        "record " + quoted(scene.string()) + " --out " + quoted(recording.string()), "record");
    EXPECT_EQ(run.exit_code, 0) << run.err;
    // Not a terminal: the progress bar stays quiet.
    EXPECT_EQ(run.err, "");
    return recording;
  }
  // The pocket recorded and replayed as fast as the server takes it into session `id`; the
  // session's version afterwards.
  std::uint64_t replayPocket(const std::string& id) {
    const fs::path recording = recordPocket();
    const CliRun run = dextwin("replay " + quoted(recording.string()) + " --server " + serverUrl() +
                                   " --session " + id + " --speed max",
                               "replay", 600);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err, "");  // no progress bar off a terminal
    const cli::HttpReply status = test::request(url_, "GET", "/api/v1/sessions/" + id);
    EXPECT_EQ(status.status, 200) << status.body;
    return status.status == 200 ? test::json(status).at("version").to_number<std::uint64_t>() : 0;
  }

  fs::path dir_;
  std::unique_ptr<test::ServerProcess> server_;
  cli::ServerUrl url_;
};

TEST_F(CliServer, SnapshotWritesTheServersImageInTheFormatOfTheExtensionAtTheSizeAsked) {
  startServer();
  const std::uint64_t version = replayPocket("pocket");
  ASSERT_GT(version, 0u);
  const cli::HttpReply session = test::request(url_, "GET", "/api/v1/sessions/pocket");
  const std::uint64_t sequence = test::json(session).at("last_sequence").to_number<std::uint64_t>();

  // PNG: the server's own bytes for the same request, and what it says it shows.
  const fs::path png = path("pocket.png");
  CliRun run = dextwin("snapshot --server " + serverUrl() + " --session pocket --out " +
                       quoted(png.string()) + " --width 320 --height 180 --min-version " +
                       std::to_string(version) + " --timeout 60");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(
      run.out.find("version " + std::to_string(version) + " sequence " + std::to_string(sequence)),
      std::string::npos)
      << run.out;
  const std::string bytes = test::readFile(png.string());
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const cli::HttpReply served = test::request(
      url_, "GET", "/api/v1/sessions/pocket/snapshot?format=png&width=320&height=180");
  ASSERT_EQ(served.status, 200);
  EXPECT_EQ(bytes, served.body) << "the file is not the server's image for the same view";
  ImageSize s = imageSize(png);
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, 180);
  EXPECT_EQ(s.format, "png");

  // JPEG (either spelling, any case) and EXR, with a view and a mode.
  for (const auto& [file, format, options] :
       {std::tuple{"top.JPG", "jpeg", "--width 200 --height 120 --view top --mode height"},
        std::tuple{"iso.jpeg", "jpeg", "--width 64 --height 48 --zoom 2 --azimuth-rad 0.5"},
        std::tuple{"tool.exr", "openexr", "--width 160 --height 96 --mode tool"}}) {
    SCOPED_TRACE(file);
    const fs::path out = path(file);
    run = dextwin("snapshot --server " + serverUrl() + " --session pocket --out " +
                  quoted(out.string()) + " " + options);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    s = imageSize(out);
    EXPECT_EQ(s.format, format);
    const std::string text = options;
    std::smatch size;
    ASSERT_TRUE(std::regex_search(text, size, std::regex("--width (\\d+) --height (\\d+)")));
    EXPECT_EQ(s.width, std::stoi(size[1].str()));
    EXPECT_EQ(s.height, std::stoi(size[2].str()));
    EXPECT_GE(s.channels, 3);
  }
  const std::string jpeg = test::readFile(path("top.JPG").string());
  EXPECT_EQ(jpeg.substr(0, 2), "\xff\xd8");

  // A version the session does not reach within --timeout: the server's 504, exit 1.
  const auto t0 = std::chrono::steady_clock::now();
  run = dextwin("snapshot --server " + serverUrl() + " --session pocket --out " +
                quoted(path("late.png").string()) + " --min-version " +
                std::to_string(version + 1000) + " --timeout 0.5");
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 30s);
  EXPECT_NE(run.err.find("504"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("min_version"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(path("late.png")));
}

TEST_F(CliServer, FiguresAreTheServersFiguresIndented) {
  startServer();
  ASSERT_GT(replayPocket("pocket"), 0u);
  const boost::json::value served =
      test::json(test::request(url_, "GET", "/api/v1/sessions/pocket/figures"));
  const double removed = served.at("removed_volume_mm3").to_number<double>();
  EXPECT_NEAR(removed, kPocketRemovedMm3, 2e-3 * kPocketRemovedMm3);

  CliRun run = dextwin("figures --server " + serverUrl() + " --session pocket");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::system::error_code ec;
  const boost::json::value printed = boost::json::parse(run.out, ec);
  ASSERT_FALSE(ec) << run.out;
  EXPECT_EQ(printed.at("removed_volume_mm3").to_number<double>(), removed);  // to the last bit
  EXPECT_EQ(printed.at("version"), served.at("version"));
  EXPECT_EQ(printed.at("trajectory_samples"), served.at("trajectory_samples"));
  EXPECT_EQ(withoutRunState(printed), withoutRunState(served));  // every key but timings
  EXPECT_NE(run.out.find("{\n  \""), std::string::npos) << "not indented:\n" << run.out;

  // --out: the same text into a file, nothing on stdout.
  const fs::path out = path("figures.json");
  run = dextwin("figures --server " + serverUrl() + " --session pocket --out " +
                quoted(out.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_EQ(withoutRunState(boost::json::parse(test::readFile(out.string()))),
            withoutRunState(served));
}

TEST_F(CliServer, WatchSavesTheFramesAskedForAndMeasuresRateAndLatencyWhileAReplayRuns) {
  startServer();
  const fs::path recording = recordPocket();
  // The replay at machine speed (16.8 s of machining): the session keeps changing, and sending
  // frames, while both watches run.
  CliRun replay;
  std::thread producer([&] {
    replay = dextwin("replay " + quoted(recording.string()) + " --server " + serverUrl() +
                         " --session pocket --speed 1",
                     "replay", 300);
  });
  // The session exists once the replay made it.
  const auto made_by = std::chrono::steady_clock::now() + 60s;
  while (test::request(url_, "GET", "/api/v1/sessions/pocket").status != 200 &&
         std::chrono::steady_clock::now() < made_by) {
    std::this_thread::sleep_for(50ms);
  }

  const fs::path frames = path("frames");
  CliRun run = dextwin("watch --server " + serverUrl() + " --session pocket --frames 3 --out-dir " +
                           quoted(frames.string()) + " --width 160 --height 96 --timeout 60",
                       "watch-frames");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(frames)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names,
            (std::vector<std::string>{"frame-000001.jpg", "frame-000002.jpg", "frame-000003.jpg"}));
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    EXPECT_EQ(test::readFile((frames / name).string()).substr(0, 2), "\xff\xd8");
    const ImageSize s = imageSize(frames / name);
    EXPECT_EQ(s.format, "jpeg");
    EXPECT_EQ(s.width, 160);
    EXPECT_EQ(s.height, 96);
  }
  EXPECT_NE(run.out.find(": 3 frames in "), std::string::npos) << run.out;

  // Printing: a line a second with the rate and latency, and the summary.
  run = dextwin("watch --server " + serverUrl() +
                    " --session pocket --seconds 2.5 --width 160 "
                    "--height 96",
                "watch-seconds");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::regex line(
      R"(dextwin watch: (\d+) s: (\d+) frames/s, latency (p50 [0-9.e+]+ ms, max [0-9.e+]+ ms|-), version \d+, sequence \d+)");
  std::vector<int> per_second;
  for (auto it = std::sregex_iterator(run.out.begin(), run.out.end(), line);
       it != std::sregex_iterator(); ++it) {
    EXPECT_EQ(std::stoi((*it)[1].str()), static_cast<int>(per_second.size()) + 1);
    per_second.push_back(std::stoi((*it)[2].str()));
  }
  // Two lines, a third only when the machine stalled the run past 3 s.
  EXPECT_GE(per_second.size(), 2u) << run.out;
  EXPECT_LE(per_second.size(), 3u) << run.out;
  std::smatch summary;
  ASSERT_TRUE(std::regex_search(
      run.out, summary,
      std::regex(
          R"(session pocket: (\d+) frames in ([0-9.]+) s \(([0-9.e+]+) frames/s\), latency p50 ([0-9.e+]+) ms, max ([0-9.e+]+) ms \((\d+) frames with a latency\))")))
      << run.out;
  const int total = std::stoi(summary[1].str());
  EXPECT_GE(total, std::accumulate(per_second.begin(), per_second.end(), 0));
  EXPECT_GE(total, 2) << "a changing session sends frames";
  EXPECT_GE(std::stod(summary[2].str()), 2.5);
  EXPECT_LT(std::stod(summary[2].str()), 10.0);
  const double p50 = std::stod(summary[4].str()), max = std::stod(summary[5].str());
  EXPECT_GT(p50, 0);
  EXPECT_LE(p50, max);
  EXPECT_LT(max, 30000) << "a sample-to-frame latency beyond 30 s";

  producer.join();
  EXPECT_EQ(replay.exit_code, 0) << replay.err;
}

TEST_F(CliServer, AnUnknownSessionExitsOneWithTheServersMessage) {
  startServer();
  for (const std::string& command :
       {"snapshot --session nope --out " + quoted(path("x.png").string()),
        std::string("figures --session nope"), std::string("watch --session nope --frames 1"),
        std::string("watch --session nope --seconds 1")}) {
    SCOPED_TRACE(command);
    const CliRun run = dextwin(command + " --server " + serverUrl() + " --timeout 20");
    EXPECT_EQ(run.exit_code, 1) << run.err;
    EXPECT_NE(run.err.find("404"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("no session \"nope\""), std::string::npos) << run.err;
  }
  EXPECT_FALSE(fs::exists(path("x.png")));
}

TEST_F(CliServer, AFileThatCannotBeWrittenExitsOneNamingIt) {
  startServer();
  ASSERT_EQ(
      test::request(url_, "POST", "/api/v1/sessions",
                    "{\"id\":\"blank\",\"scene\":" + test::standardSceneJson("pocket", 1.0) + "}")
          .status,
      201);
  std::ofstream(path("file")) << "a file, not a directory";
  const std::string missing = path("missing/dir").string();
  for (const auto& [command, named] :
       {std::pair{"snapshot --session blank --out " + quoted(missing + "/x.png"), missing},
        std::pair{"figures --session blank --out " + quoted(missing + "/x.json"), missing},
        std::pair{"watch --session blank --frames 1 --out-dir " +
                      quoted(path("file").string() + "/frames"),
                  path("file").string()}}) {
    SCOPED_TRACE(command);
    const CliRun run = dextwin(command + " --server " + serverUrl() + " --timeout 60");
    EXPECT_EQ(run.exit_code, 1) << run.err;
    EXPECT_NE(run.err.find(named), std::string::npos) << run.err;
  }
}

TEST_F(CliServer, AServerThatCannotBeReachedExitsThree) {
  const std::string url = "http://127.0.0.1:" + std::to_string(unusedPort());
  for (const std::string& command :
       {"snapshot --session s --out " + quoted(path("x.png").string()),
        std::string("figures --session s"), std::string("watch --session s --frames 1"),
        std::string("watch --session s --seconds 1")}) {
    SCOPED_TRACE(command);
    const auto t0 = std::chrono::steady_clock::now();
    const CliRun run = dextwin(command + " --server " + url + " --timeout 5");
    EXPECT_EQ(run.exit_code, 3) << run.err;
    EXPECT_NE(run.err.find("cannot reach dextwin-server at 127.0.0.1:"), std::string::npos)
        << run.err;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 30s);
  }
  // replay too (its recording first: a bad one would be exit 2).
  const fs::path scene = path("pocket.json"), dxr = path("pocket.dxr");
  std::ofstream(scene) << test::standardSceneJson("pocket", kH);
  ASSERT_EQ(dextwin("record " + quoted(scene.string()) + " --out " + quoted(dxr.string()) +
                    " --batch-samples 5000")
                .exit_code,
            0);
  const CliRun run = dextwin("replay " + quoted(dxr.string()) + " --server " + url);
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_NE(run.err.find("cannot reach"), std::string::npos) << run.err;
}

TEST_F(CliServer, WrongArgumentsExitTwoNamingTheOptionOrValue) {
  // Nothing listens here: a refusal must come before any attempt to reach it (else exit 3).
  const std::string server = " --server http://127.0.0.1:" + std::to_string(unusedPort());
  const std::string out = " --out " + quoted(path("x.png").string());
  const std::vector<std::pair<std::string, std::string>> cases{
      {"snapshot --session s --out " + quoted(path("x.tiff").string()), std::string("\".tiff\"")},
      {"snapshot --session s --out " + quoted(path("noextension").string()),
       std::string("noextension")},
      {"snapshot --session s" + out + " --width 5", std::string("--width 5")},
      {"snapshot --session s" + out + " --height 5000", std::string("--height 5000")},
      {"snapshot --session s" + out + " --width wide", std::string("--width")},
      {"snapshot --session s" + out + " --view sideways", std::string("sideways")},
      {"snapshot --session s" + out + " --mode shiny", std::string("shiny")},
      {"snapshot --session s" + out + " --zoom 0.5", std::string("--zoom 0.5")},
      {"snapshot --session s" + out + " --min-version -3", std::string("--min-version")},
      {"snapshot" + out, std::string("--session")},
      {"snapshot --session s", std::string("--out")},
      {"snapshot --session s --server ftp://host" + out, std::string("ftp://host")},
      {"snapshot --session s" + out + " --token-file " + quoted(path("no-token").string()),
       std::string("--token-file")},
      {"snapshot --session 'a/b'" + out, std::string("--session \"a/b\"")},
      {"figures --session ''", std::string("--session \"\"")},
      {"watch --frames 1 --session " + std::string(65, 'x'), std::string(65, 'x')},
      {"watch --session s --frames 3 --seconds 2", std::string("--frames")},
      {"watch --session s", std::string("--frames N or --seconds S")},
      {"watch --session s --frames 0", std::string("--frames")},
      {"watch --session s --seconds 2 --mode shiny", std::string("shiny")},
      {"figures --session s --bogus", std::string("--bogus")},
      {"figures --session s --timeout 0", std::string("--timeout")},
      {"nonsense", std::string("nonsense")},
  };
  for (const auto& [command, named] : cases) {
    SCOPED_TRACE(command);
    const CliRun run =
        dextwin(command.find("--server") == std::string::npos ? command + server : command);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find(named), std::string::npos) << run.err;
    EXPECT_EQ(run.out, "");
  }
  EXPECT_FALSE(fs::exists(path("x.png")));
}

TEST_F(CliServer, EverySubcommandHasHelp) {
  for (const auto& [command, option] :
       {std::pair{"snapshot", "--min-version"}, std::pair{"watch", "--out-dir"},
        std::pair{"figures", "--session"}, std::pair{"replay", "--speed"},
        std::pair{"record", "--rate-hz"}, std::pair{"simulate", "--report"}}) {
    SCOPED_TRACE(command);
    const CliRun run = dextwin(std::string(command) + " --help");
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.out.find(option), std::string::npos) << run.out;
  }
  const CliRun run = dextwin("--help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* command : {"snapshot", "watch", "figures", "replay", "record", "simulate"}) {
    EXPECT_NE(run.out.find(command), std::string::npos) << run.out;
  }
  EXPECT_NE(run.out.find("3 the server cannot be reached"), std::string::npos) << run.out;
}

// On a terminal (a pseudo-terminal from script(1)) `record` draws its bar on stderr: carriage
// returns, the label, the count of batches, and 100 % at the end; off one (every other test) its
// stderr stays empty.
TEST_F(CliServer, TheProgressBarShowsOnATerminal) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no script(1) to make a terminal";
  }
  const fs::path scene = path("pocket.json"), recording = path("pocket.dxr");
  std::ofstream(scene) << test::standardSceneJson("pocket", kH);
  const std::string inner = quoted(DEXTWIN_CLI) + " record " + quoted(scene.string()) + " --out " +
                            quoted(recording.string()) + " >/dev/null";
  const fs::path typescript = path("typescript");
  const std::string command = "timeout -s KILL 120 script -qfec " + quoted(inner) + " " +
                              quoted(typescript.string()) + " >/dev/null 2>&1 </dev/null";
  ASSERT_EQ(WEXITSTATUS(std::system(command.c_str())), 0);
  const std::string seen = test::readFile(typescript.string());
  EXPECT_NE(seen.find("\rrecord ["), std::string::npos) << seen;
  EXPECT_NE(seen.find("] 100% "), std::string::npos) << seen;
  EXPECT_NE(seen.find(" batches, "), std::string::npos) << seen;
}

}  // namespace
}  // namespace dextwin
