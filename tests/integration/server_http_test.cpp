// dextwin-server as a program, over HTTP and WebSockets on 127.0.0.1 at ports it picks: the pocket
// scene recorded at 2 kHz (`dextwin record`) and streamed over /ws/ingest (`dextwin replay`) ends
// with the figures of the same batches applied in-process; a viewer's frames rise in sequence and
// change where the tool passed; a snapshot with min_version shows the finished pocket; every class
// of bad input is refused with the field named, and the session goes on; a shader uniform
// annotated in a file of --shaders DIR while the server runs is listed, set and drawn; the
// session's environment is a parameter too.
#include "server_client.h"

#include "dextwin/render/builtin_shaders.h"
#include "dextwin/render/frame_encode.h"
#include "dextwin/sim/process/analyses.h"
#include "dextwin/sim/process/figures.h"
#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/process/session.h"
#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"
#include "frame_header.h"
#include "scene_json.h"
#include "server_process.h"
#include "server_requests.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

namespace dextwin {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr double kH = 0.5;  // mm: the pocket's lattice here (coarse: a fast test on 2 cores)

// Built with AddressSanitizer (GCC says so with a macro, clang with __has_feature).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

using test::readFile;

// The pocket scene with the test's lattice.
std::string pocketJson() {
  return test::standardSceneJson("pocket", kH);
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("dextwin-server-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class ServerHttp : public ::testing::Test {
 protected:
  void SetUp() override { start({}); }
  void start(const std::vector<std::string>& extra) {
    std::vector<std::string> args{"--no-demo",      "--no-grpc", "--http",      "127.0.0.1:0",
                                  "--max-sessions", "3",         "--log-level", "info"};
    args.insert(args.end(), extra.begin(), extra.end());
    if (server_) server_->stop();
    server_ =
        std::make_unique<test::ServerProcess>(DEXTWIN_SERVER, args, scratch("server.log").string());
    url_.host = "127.0.0.1";
    url_.port = std::to_string(server_->httpPort());
  }
  void TearDown() override {
    if (HasFailure()) std::cerr << "dextwin-server log:\n" << server_->log() << "\n";
    const int status = server_->stop();
    EXPECT_FALSE(server_->killed()) << "dextwin-server did not stop on SIGTERM within 20 s";
    EXPECT_EQ(status, 0) << "dextwin-server's exit status";
  }

  cli::HttpReply request(const std::string& method, const std::string& target,
                         const std::string& body = "") {
    return test::request(url_, method, target, body);
  }
  boost::json::value json(const cli::HttpReply& r) { return test::json(r); }
  std::string serverUrl() const { return "http://127.0.0.1:" + url_.port; }
  std::string makeSession(const std::string& id) {
    const cli::HttpReply r = request("POST", "/api/v1/sessions",
                                     "{\"id\":\"" + id + "\",\"scene\":" + pocketJson() + "}");
    EXPECT_EQ(r.status, 201) << r.body;
    return id;
  }

  std::unique_ptr<test::ServerProcess> server_;
  cli::ServerUrl url_;
};

// The next text (JSON) message a viewer gets, skipping frames
// ("" after 20 messages without one, or when the stream fails).
std::string textReply(cli::ViewerStream& viewer) {
  std::string message;
  for (int i = 0; i < 20; ++i) {
    if (!viewer.receive(message).message.empty()) return "";
    if (message.starts_with("{")) return message;
  }
  return "";
}

// The first `count` batches of the pocket recorded at 2 kHz, 100 samples a batch.
std::vector<sim::SampleBatch> pocketBatches(std::size_t count = SIZE_MAX) {
  auto scene = sim::loadSceneJson(pocketJson());
  EXPECT_TRUE(scene) << scene.error().message;
  sim::RecordOptions options;
  options.producer_id = "test";
  auto batches = sim::recordScene(*scene, options);
  EXPECT_TRUE(batches) << batches.error().message;
  if (batches->size() > count) batches->resize(count);
  return *batches;
}

TEST_F(ServerHttp, ReplayedPocketEqualsTheSameBatchesAppliedInProcess) {
  // `dextwin record` writes the recording as a user would; the batches in it are the test's too.
  const fs::path scene_path = scratch("pocket.json");
  std::ofstream(scene_path) << pocketJson();
  const fs::path recording = scratch("pocket.dxr");
  ASSERT_EQ(run(std::string(DEXTWIN_CLI) + " record " + scene_path.string() + " --out " +
                recording.string() + " > /dev/null"),
            0);
  auto recorded = sim::readRecording(recording.string());
  ASSERT_TRUE(recorded) << recorded.error().message;
  ASSERT_GT(recorded->batches.size(), 300u);

  makeSession("pocket");
  // A viewer watches while the batches arrive.
  // Each read waits 3 s at most: the watcher sees `stop` once the frames end (a stream is used
  // by one thread at a time: it is closed only after the watcher has finished).
  auto viewer = cli::ViewerStream::open(url_, "pocket", "&width=320&height=180", 3s);
  ASSERT_TRUE(viewer.ok()) << viewer.error.message;
  std::vector<server::FrameHeader> headers;
  std::vector<std::string> images;
  std::atomic<bool> stop{false};
  std::thread watcher([&] {
    const auto deadline = std::chrono::steady_clock::now() + 120s;
    while (!stop && std::chrono::steady_clock::now() < deadline) {
      std::string bytes;
      if (!viewer.value->receive(bytes).message.empty()) return;
      auto header = server::readFrameHeader(
          std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
      if (!header) return;
      headers.push_back(*header);
      images.push_back(bytes.substr(server::kFrameHeaderBytes));
    }
  });

  ASSERT_EQ(run(std::string(DEXTWIN_CLI) + " replay " + recording.string() + " --server " +
                serverUrl() + " --session pocket --speed max > " + scratch("replay.out").string()),
            0)
      << readFile(scratch("replay.out").string());

  // The finished pocket: a snapshot that waits for the last batch's version.
  const cli::HttpReply status = request("GET", "/api/v1/sessions/pocket");
  ASSERT_EQ(status.status, 200) << status.body;
  const std::uint64_t version = json(status).at("version").to_number<std::uint64_t>();
  EXPECT_GE(version, recorded->batches.size());
  const cli::HttpReply png =
      request("GET", "/api/v1/sessions/pocket/snapshot?width=320&height=180&min_version=" +
                         std::to_string(version));
  ASSERT_EQ(png.status, 200) << png.body;
  EXPECT_EQ(png.content_type, "image/png");
  ASSERT_GE(png.body.size(), 8u);
  EXPECT_EQ(png.body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GE(std::stoull(png.headers.at("x-dextwin-version")), version);
  EXPECT_EQ(std::stoull(png.headers.at("x-dextwin-sequence")), recorded->batches.back().sequence);

  // A version not reached: refused after the timeout asked for, naming min_version.
  const auto t0 = std::chrono::steady_clock::now();
  const cli::HttpReply late = request(
      "GET", "/api/v1/sessions/pocket/snapshot?min_version=" + std::to_string(version + 1000) +
                 "&timeout_ms=300");
  EXPECT_EQ(late.status, 504) << late.body;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);
  EXPECT_NE(late.body.find("min_version"), std::string::npos) << late.body;

  // Figures: the same as the same batches applied by an in-process Session (the offline
  // engine), to 1e-9 relative; and near the exact pocket (48 655.23 mm³) for this lattice.
  const boost::json::value figures = json(request("GET", "/api/v1/sessions/pocket/figures"));
  auto scene = sim::loadSceneJson(pocketJson());
  ASSERT_TRUE(scene);
  auto offline = sim::Session::create(*scene);
  ASSERT_TRUE(offline) << offline.error().message;
  for (const sim::SampleBatch& b : recorded->batches) ASSERT_TRUE(offline->apply(b).accepted);
  const boost::json::object expected =
      sim::figures(*scene, offline->simulation(), nullptr, sim::ProcessAnalyses{}, 1, {});
  const double removed = figures.at("removed_volume_mm3").to_number<double>();
  const double removed_offline = expected.at("removed_volume_mm3").to_number<double>();
  EXPECT_NEAR(removed, removed_offline, 1e-9 * removed_offline);
  EXPECT_NEAR(removed, 48655.23, 2e-3 * 48655.23);
  EXPECT_EQ(figures.at("trajectory_samples").to_number<std::uint64_t>(),
            offline->trajectorySamples());

  // The viewer saw the cut advance: frame numbers and sequences rise, and the image changed.
  std::this_thread::sleep_for(500ms);
  stop = true;
  watcher.join();
  viewer.value->close();
  ASSERT_GE(headers.size(), 2u);
  for (std::size_t i = 1; i < headers.size(); ++i) {
    EXPECT_EQ(headers[i].frame_number, headers[i - 1].frame_number + 1);
    EXPECT_GE(headers[i].last_sequence, headers[i - 1].last_sequence);
    EXPECT_GE(headers[i].scene_version, headers[i - 1].scene_version);
  }
  EXPECT_GT(headers.back().last_sequence, headers.front().last_sequence);
  EXPECT_EQ(headers.back().width, 320);
  EXPECT_EQ(images.front().substr(0, 2), "\xff\xd8");
  EXPECT_NE(images.front(), images.back());

  // Replaying again: every batch is acknowledged as already held, nothing applied twice.
  ASSERT_EQ(run(std::string(DEXTWIN_CLI) + " replay " + recording.string() + " --server " +
                serverUrl() + " --session pocket --speed max > " + scratch("replay2.out").string()),
            0);
  EXPECT_NE(readFile(scratch("replay2.out").string())
                .find("(" + std::to_string(recorded->batches.size()) + " already held)"),
            std::string::npos)
      << readFile(scratch("replay2.out").string());
  const boost::json::value again = json(request("GET", "/api/v1/sessions/pocket/figures"));
  EXPECT_EQ(again.at("removed_volume_mm3").to_number<double>(), removed);
}

TEST_F(ServerHttp, EveryBadInputIsRefusedByFieldAndTheSessionGoesOn) {
  makeSession("bad");
  const std::vector<sim::SampleBatch> batches = pocketBatches(3);
  const auto post = [&](const std::string& body) {
    return request("POST", "/api/v1/sessions/bad/samples", body);
  };
  const auto errorOf = [&](const cli::HttpReply& r) {
    const boost::json::value v = json(r);
    return v.is_object() && v.as_object().contains("error") ? v.at("error").as_object()
                                                            : boost::json::object{};
  };

  ASSERT_EQ(post(sim::sampleBatchJson(batches[0])).status, 200);

  // Malformed JSON.
  cli::HttpReply r = post("{\"producerId\": \"test\", \"sequence\": ");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_NE(errorOf(r).at("message").as_string().find("SampleBatch JSON"), std::string::npos);

  // NaN position (protobuf JSON spells it "NaN"): refused at its index and field.
  sim::SampleBatch nan = batches[1];
  nan.trajectory[7].position_mm.y = std::nan("");
  r = post(sim::sampleBatchJson(nan));
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(errorOf(r).at("field").as_string(), "trajectory[7].position_mm") << r.body;

  // A position outside the stock's reach.
  sim::SampleBatch far = batches[1];
  far.trajectory[3].position_mm.x = 1e7;
  r = post(sim::sampleBatchJson(far));
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(errorOf(r).at("field").as_string(), "trajectory[3].position_mm") << r.body;

  // Time going backwards within the batch.
  sim::SampleBatch back = batches[1];
  back.trajectory[5].time_ns = back.trajectory[4].time_ns - 1;
  r = post(sim::sampleBatchJson(back));
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(errorOf(r).at("field").as_string(), "trajectory[5].time_ns") << r.body;

  // An unknown tool.
  sim::SampleBatch tool = batches[1];
  tool.trajectory[2].tool_id = 99;
  r = post(sim::sampleBatchJson(tool));
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(errorOf(r).at("field").as_string(), "trajectory[2].tool_id") << r.body;

  // A producer sequence gap.
  r = post(sim::sampleBatchJson(batches[2]));
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_EQ(errorOf(r).at("field").as_string(), "sequence") << r.body;

  // An unknown session; a body over the limit; a bad view.
  r = request("POST", "/api/v1/sessions/nobody/samples", sim::sampleBatchJson(batches[1]));
  EXPECT_EQ(r.status, 404) << r.body;
  r = post(std::string(sim::kMaxSampleBatchBytes + 16, ' '));
  EXPECT_EQ(r.status, 413) << r.body;
  r = request("GET", "/api/v1/sessions/bad/snapshot?mode=shiny");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(errorOf(r).at("field").as_string(), "mode") << r.body;

  // Too many sessions (--max-sessions 3).
  makeSession("second");
  makeSession("third");
  r = request("POST", "/api/v1/sessions", "{\"id\":\"fourth\",\"scene\":" + pocketJson() + "}");
  EXPECT_EQ(r.status, 429) << r.body;
  // A bad scene names its field.
  r = request("POST", "/api/v1/sessions",
              R"({"id":"x","scene":{"name":"x","stock":{"box":{"minMm":{"x":0,"y":0,"z":0},)"
              R"("maxMm":{"x":-1,"y":1,"z":1}}}}})");
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_NE(errorOf(r).at("field").as_string().find("scene."), std::string::npos) << r.body;

  // Over the binary ingest: garbage is refused in its ack, the stream and the session go on.
  auto ingest = cli::IngestStream::open(url_, "bad", 30s);
  ASSERT_TRUE(ingest.ok()) << ingest.error.message;
  ASSERT_TRUE(ingest.value->send("\xff\xff\xff\xff not protobuf").message.empty());
  std::string ack_bytes;
  ASSERT_TRUE(ingest.value->receive(ack_bytes).message.empty());
  auto ack = sim::parseBatchAck(ack_bytes);
  ASSERT_TRUE(ack) << ack.error().message;
  EXPECT_FALSE(ack->outcome.accepted);
  EXPECT_EQ(ack->outcome.field, "batch");
  ASSERT_TRUE(ingest.value->send(sim::serializeSampleBatch(batches[1])).message.empty());
  ASSERT_TRUE(ingest.value->receive(ack_bytes).message.empty());
  ack = sim::parseBatchAck(ack_bytes);
  ASSERT_TRUE(ack);
  EXPECT_TRUE(ack->outcome.accepted) << ack->outcome.field << ": " << ack->outcome.reason;
  EXPECT_EQ(ack->outcome.sequence, batches[1].sequence);
  ingest.value->close();

  // Nothing half-applied: the session holds exactly the two good batches' samples.
  const boost::json::value figures = json(request("GET", "/api/v1/sessions/bad/figures"));
  EXPECT_EQ(figures.at("trajectory_samples").to_number<std::uint64_t>(),
            batches[0].trajectory.size() + batches[1].trajectory.size());
  // And the server counted the refusals.
  const std::string metrics = request("GET", "/metrics").body;
  EXPECT_NE(metrics.find("dextwin_batches_rejected_total{reason=\"trajectory\"} 4"),
            std::string::npos)
      << metrics;
  EXPECT_NE(metrics.find("dextwin_batches_rejected_total{reason=\"sequence\"} 1"),
            std::string::npos);
}

// Shader parameters per material: listed, set all-or-nothing, shown by the next snapshot, and the
// session's material list grows as tools cut.
TEST_F(ServerHttp, ParamsAreListedSetAndDrawn) {
  const auto errorOf = [&](const cli::HttpReply& r) { return json(r).at("error").as_object(); };
  makeSession("look");
  const std::string snapshot = "/api/v1/sessions/look/snapshot?width=160&height=90&mode=tool";
  cli::HttpReply params = request("GET", "/api/v1/sessions/look/params");
  ASSERT_EQ(params.status, 200) << params.body;
  EXPECT_EQ(json(params).at("materials").as_array().size(), 1u);  // the stock, nothing cut yet

  // Two batches cut: the tool's material is listed too.
  const std::vector<sim::SampleBatch> batches = pocketBatches(2);
  for (const sim::SampleBatch& b : batches) {
    const cli::HttpReply r =
        request("POST", "/api/v1/sessions/look/samples", sim::sampleBatchJson(b));
    ASSERT_EQ(r.status, 200) << r.body;
  }
  // (An ack may come before the state showing it is published: wait for its sequence.)
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (json(request("GET", "/api/v1/sessions/look"))
                 .at("last_sequence")
                 .to_number<std::uint64_t>() != batches.back().sequence &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  params = request("GET", "/api/v1/sessions/look/params");
  const boost::json::value listed = json(params);
  const boost::json::array& materials = listed.at("materials").as_array();
  ASSERT_EQ(materials.size(), 2u) << params.body;
  EXPECT_EQ(materials[1].at("name").as_string(), "milled tool 1 tooth 0");
  const std::string before = request("GET", snapshot).body;
  EXPECT_TRUE(request("GET", snapshot).body == before) << "the same state drawn twice differs";

  // Refused whole: a bad value among good ones changes nothing, naming the field.
  cli::HttpReply refused =
      request("PUT", "/api/v1/sessions/look/params",
              R"({"materials": {"stock": {"tag_color": [0.9, 0.1, 0.1], "roughness": 7}}})");
  EXPECT_EQ(refused.status, 400) << refused.body;
  EXPECT_EQ(errorOf(refused).at("field").as_string(), "materials.stock.roughness") << refused.body;
  refused = request("PUT", "/api/v1/sessions/look/params", R"({"materials": {"steel": {}}})");
  EXPECT_EQ(refused.status, 404) << refused.body;
  EXPECT_EQ(request("PUT", "/api/v1/sessions/look/params", "{not json").status, 400);
  EXPECT_EQ(request("POST", "/api/v1/sessions/look/params", "{}").status, 405);
  EXPECT_TRUE(request("GET", snapshot).body == before) << "a refused change was drawn";

  // Set: the reply and the next GET carry it, and the stock is drawn in its new colour.
  const cli::HttpReply set = request("PUT", "/api/v1/sessions/look/params",
                                     R"({"materials": {"stock": {"tag_color": [0.9, 0.1, 0.1]}}})");
  ASSERT_EQ(set.status, 200) << set.body;
  EXPECT_EQ(json(set).at("generation").to_number<std::uint64_t>(), 1u);
  const boost::json::value now = json(request("GET", "/api/v1/sessions/look/params"));
  for (const auto& p : now.at("materials").as_array()[0].at("params").as_array()) {
    if (p.at("name").as_string() != "tag_color") continue;
    EXPECT_NEAR(p.at("value").as_array()[0].to_number<double>(), 0.9, 1e-6);
  }
  EXPECT_TRUE(request("GET", snapshot).body != before) << "the change was not drawn";

  // A viewer sets them too ({"params": what PUT takes}); a refusal comes back as text, by field.
  auto viewer = cli::ViewerStream::open(url_, "look", "&width=64&height=36", 30s);
  ASSERT_TRUE(viewer.ok()) << viewer.error.message;
  ASSERT_TRUE(viewer.value->sendText(R"({"params": {"materials": {"stock": {"shininess": 0}}}})")
                  .message.empty());
  const std::string text = textReply(*viewer.value);
  EXPECT_NE(text.find("params.materials.stock.shininess"), std::string::npos) << text;
  ASSERT_TRUE(
      viewer.value
          ->sendText(R"({"zoom": 1.5, "params": {"materials": {"stock": {"shininess": 300}}}})")
          .message.empty());
  const auto deadline2 = std::chrono::steady_clock::now() + 30s;
  double shininess = 0;
  while (shininess != 300 && std::chrono::steady_clock::now() < deadline2) {
    const boost::json::value p = json(request("GET", "/api/v1/sessions/look/params"));
    for (const auto& q : p.at("materials").as_array()[0].at("params").as_array()) {
      if (q.at("name").as_string() == "shininess") shininess = q.at("value").to_number<double>();
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(shininess, 300.0);
  viewer.value->close();
}

// A shader file edited on disk while the server runs (--shaders DIR, a copy of the shipped
// shaders): a uniform annotated there joins /params at the hot reload (shader_revision rises),
// PUT sets it on the stock and the next snapshot shows it where the stock is and nowhere else;
// a narrowed range clamps the value set (logged). Every wait is bounded.
TEST_F(ServerHttp, AShaderUniformAddedOnDiskIsListedSetAndDrawn) {
  const fs::path dir = scratch("shaders");
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const render::BuiltinShader& s : render::builtinShaders())
    std::ofstream(dir / std::string(s.name)) << s.source;
  // The procedural studio, whatever is installed: the bounds on the grain's change below were
  // measured in it (blender-data's interior, the default where installed, lights the stock so
  // brightly that a blend towards white moves only 1808 of its 2703 pixels by > 40 levels).
  start({"--shaders", dir.string(), "--environment", "procedural"});
  makeSession("grain");
  const std::string params = "/api/v1/sessions/grain/params";
  const std::string snapshot = "/api/v1/sessions/grain/snapshot?width=160&height=90&mode=metal";
  const auto paramsOf = [](const boost::json::value& list) -> const boost::json::array& {
    return list.at("materials").as_array()[0].at("params").as_array();  // the stock's
  };
  const auto find = [](const boost::json::array& list, std::string_view name) {
    const boost::json::object* found = nullptr;
    for (const auto& p : list)
      if (p.at("name").as_string() == name) found = &p.as_object();
    return found;
  };
  const boost::json::value first = json(request("GET", params));
  const std::uint64_t revision = first.at("shader_revision").to_number<std::uint64_t>();
  EXPECT_EQ(find(paramsOf(first), "grain"), nullptr);
  EXPECT_NE(find(first.at("frame").at("params").as_array(), "exposure"), nullptr);
  cli::HttpReply refused = request("PUT", params, R"({"materials": {"stock": {"grain": 1}}})");
  EXPECT_EQ(refused.status, 400) << refused.body;
  const auto decoded = [&](const cli::HttpReply& r) {
    EXPECT_EQ(r.status, 200) << r.body.substr(0, 200);
    const std::vector<std::uint8_t> bytes(r.body.begin(), r.body.end());
    auto frame = render::decodeImage(bytes);
    EXPECT_TRUE(frame) << frame.error().message;
    return frame ? frame->rgba8 : std::vector<std::uint8_t>{};
  };
  // The background plain (no contact shadow), so that the stock is what differs from it.
  ASSERT_EQ(request("PUT", params, R"({"frame": {"contact_shadow": 0}})").status, 200);
  const std::vector<std::uint8_t> before = decoded(request("GET", snapshot));
  ASSERT_EQ(before.size(), 160u * 90u * 4u);

  // The shader author's edit: a material uniform that blends the look towards white.
  const fs::path file = dir / "surface_shading.glsl";
  const std::string shipped = readFile(file.string());
  const auto edited = [&](const std::string& range) {
    std::string text = shipped;
    const std::string declare = "// Analysis views.";
    const std::string finish = "  return vec4(displayColor(color, u_exposure), 1.0);\n}";
    text.replace(text.rfind(finish), finish.size(),
                 "  color = mix(color, vec3(1.0), u_grain);\n" + finish);
    text.replace(
        text.find(declare), declare.size(),
        "uniform float u_grain = 0.0;  // @range(" + range + ") @label(\"Grain\")\n" + declare);
    return text;
  };
  int bump_s = 0;
  const auto write = [&](const std::string& text) {
    std::ofstream(file, std::ios::trunc) << text;
    bump_s += 2;  // a later mtime however coarse the file system's clock
    fs::last_write_time(file, fs::last_write_time(file) + std::chrono::seconds(bump_s));
  };
  // The list as soon as its revision reaches `want` (the server checks every 250 ms; 30 s bound).
  const auto listedAt = [&](std::uint64_t want) {
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    boost::json::value list = json(request("GET", params));
    while (list.at("shader_revision").to_number<std::uint64_t>() < want &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(50ms);
      list = json(request("GET", params));
    }
    return list;
  };
  write(edited("0, 1"));
  const boost::json::value grown = listedAt(revision + 1);
  ASSERT_EQ(grown.at("shader_revision").to_number<std::uint64_t>(), revision + 1)
      << "the edit was not picked up in 30 s";
  const boost::json::object* grain = find(paramsOf(grown), "grain");
  ASSERT_NE(grain, nullptr) << boost::json::serialize(grown);
  EXPECT_EQ(paramsOf(grown).size(), paramsOf(first).size() + 1);
  EXPECT_EQ(grain->at("type").as_string(), "float");
  EXPECT_EQ(grain->at("min").to_number<double>(), 0.0);
  EXPECT_EQ(grain->at("max").to_number<double>(), 1.0);
  EXPECT_EQ(grain->at("label").as_string(), "Grain");
  EXPECT_EQ(grain->at("value").to_number<double>(), 0.0);
  // Its default (0) draws what was drawn before (within a level).
  const std::vector<std::uint8_t> reloaded = decoded(request("GET", snapshot));
  ASSERT_EQ(reloaded.size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i)
    ASSERT_LE(std::abs(int(reloaded[i]) - int(before[i])), 1) << "byte " << i;

  // Out of range: refused by field; in range: set, listed and drawn.
  refused = request("PUT", params, R"({"materials": {"stock": {"grain": 1.5}}})");
  EXPECT_EQ(refused.status, 400) << refused.body;
  EXPECT_EQ(json(refused).at("error").at("message").as_string(),
            "materials.stock.grain: 1.5 is outside 0 ... 1");
  const cli::HttpReply set = request("PUT", params, R"({"materials": {"stock": {"grain": 1}}})");
  ASSERT_EQ(set.status, 200) << set.body;
  EXPECT_EQ(find(paramsOf(json(set)), "grain")->at("value").to_number<double>(), 1.0);
  const std::vector<std::uint8_t> after = decoded(request("GET", snapshot));
  ASSERT_EQ(after.size(), before.size());
  // The background is the corner's colour; the stock is everything else.
  const std::array<std::uint8_t, 3> background{before[0], before[1], before[2]};
  std::size_t stock = 0, changed = 0, background_changed = 0;
  for (std::size_t i = 0; i < before.size(); i += 4) {
    const bool is_background = before[i] == background[0] && before[i + 1] == background[1] &&
                               before[i + 2] == background[2];
    int most = 0;
    for (std::size_t c = 0; c < 3; ++c)
      most = std::max(most, std::abs(int(after[i + c]) - int(before[i + c])));
    if (is_background) {
      background_changed += most > 0 ? 1 : 0;
    } else {
      ++stock;
      changed += most > 40 ? 1 : 0;
    }
  }
  EXPECT_GT(stock, 160u * 90u / 10) << "the stock covers at least a tenth of the frame";
  // (llvmpipe: 2970 of the stock's 3180 pixels, 93 %, the rest already near white.)
  EXPECT_GE(changed, stock * 85 / 100) << "grain 1 moves 85 % of the stock's pixels by > 40 levels";
  EXPECT_EQ(background_changed, 0u);

  // The range narrows to 0 ... 0.5: the value set is clamped to 0.5 and logged.
  write(edited("0, 0.5"));
  const boost::json::value narrowed = listedAt(revision + 2);
  ASSERT_EQ(narrowed.at("shader_revision").to_number<std::uint64_t>(), revision + 2);
  EXPECT_EQ(find(paramsOf(narrowed), "grain")->at("value").to_number<double>(), 0.5);
  EXPECT_NE(server_->log().find("materials.stock.grain clamped from 1 to 0.5"), std::string::npos)
      << server_->log();
}

// An equirectangular environment as OpenEXR (half floats): a warm window, 40 degrees high,
// across half the azimuths above the horizon (radiance 24, 18, 10), a dim blue sky elsewhere
// above it and a dark floor below: nothing like the procedural studio's grey sweep.
void writeWindowEnvironment(const fs::path& file) {
  constexpr int kWidth = 256, kHeight = 128;
  render::Frame frame = render::Frame::blank(kWidth, kHeight, render::PixelType::RgbaFloat);
  for (int y = 0; y < kHeight; ++y) {
    const double elevation_deg = 90.0 - 180.0 * (y + 0.5) / kHeight;
    for (int x = 0; x < kWidth; ++x) {
      float* px = &frame.rgba_float[(static_cast<std::size_t>(y) * kWidth + x) * 4];
      const bool window = elevation_deg > 5.0 && elevation_deg < 45.0 && x < kWidth / 2;
      const std::array<float, 3> rgb = window                ? std::array{24.0f, 18.0f, 10.0f}
                                       : elevation_deg > 0.0 ? std::array{0.05f, 0.08f, 0.15f}
                                                             : std::array{0.02f, 0.02f, 0.02f};
      px[0] = rgb[0];
      px[1] = rgb[1];
      px[2] = rgb[2];
      px[3] = 1.0f;
    }
  }
  render::EncodeOptions options;
  options.format = render::ImageFormat::Exr;
  auto bytes = render::encodeImage(frame, options);
  ASSERT_TRUE(bytes) << bytes.error().message;
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes->data()),
             static_cast<std::streamsize>(bytes->size()));
}

// Mean absolute difference of two RGBA8 images' colour channels, in levels (0 ... 255).
double meanAbsDifference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  EXPECT_EQ(a.size(), b.size());
  if (a.size() != b.size() || a.empty()) return 255.0;
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i % 4 != 3) sum += std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
  }
  return sum / static_cast<double>(a.size() / 4 * 3);
}

std::vector<std::uint8_t> pixelsOf(const std::string& image) {
  const std::vector<std::uint8_t> bytes(image.begin(), image.end());
  auto frame = render::decodeImage(bytes);
  EXPECT_TRUE(frame) << frame.error().message;
  return frame ? frame->rgba8 : std::vector<std::uint8_t>{};
}

// The session's environment as a parameter: listed with the names of --environment-dir (a window
// generated here, and a file that is no image) and blender-data's where installed; an unknown
// name refused whole, naming the field and the value; each one set is shown by the next snapshot
// and by a viewer's next frames; one that cannot be made leaves the old one, with the error in
// GET; --environment is checked at start.
TEST_F(ServerHttp, TheEnvironmentIsAParameterListedSetAndDrawn) {
  // Measured here (llvmpipe, the uncut pocket at 160 x 90 in the metal view; the background,
  // most of the frame, is the same in both): procedural against the window 12.3 levels apart on
  // average (a viewer's JPEG stills 12.6); the same environment drawn twice, 0.
  constexpr double kDifferent = 6.0;  // levels of 255, mean over the colour channels
  constexpr double kSame = 0.5;
  const fs::path dir = scratch("environments");
  fs::create_directories(dir);
  writeWindowEnvironment(dir / "window.exr");
  if (HasFatalFailure()) return;
  std::ofstream(dir / "broken.exr") << "not an image\n";
  start({"--environment-dir", dir.string(), "--environment", "procedural"});
  makeSession("env");
  const std::string params = "/api/v1/sessions/env/params";
  const std::string snapshot = "/api/v1/sessions/env/snapshot?width=160&height=90&mode=metal";
  const auto environment = [&] { return json(request("GET", params)).at("environment"); };

  boost::json::value listed = environment();
  EXPECT_EQ(listed.at("value").as_string(), "procedural");
  EXPECT_EQ(listed.at("label").as_string(), "Environment");
  EXPECT_FALSE(listed.as_object().contains("error"));
  const boost::json::array& options = listed.at("options").as_array();
  ASSERT_GE(options.size(), 3u) << listed;
  EXPECT_EQ(options[0].as_string(), "procedural");
  EXPECT_NE(std::find(options.begin(), options.end(), boost::json::value("window")), options.end());
  EXPECT_NE(std::find(options.begin(), options.end(), boost::json::value("broken")), options.end());
  const std::vector<std::uint8_t> procedural = pixelsOf(request("GET", snapshot).body);
  ASSERT_EQ(procedural.size(), 160u * 90u * 4u);
  const double procedural_twice =
      meanAbsDifference(procedural, pixelsOf(request("GET", snapshot).body));
  EXPECT_LE(procedural_twice, kSame);

  // Refused whole: the exposure beside the unknown name is not applied either.
  const cli::HttpReply refused =
      request("PUT", params, R"({"environment": "indoor-nowhere", "frame": {"exposure": 3}})");
  ASSERT_EQ(refused.status, 400) << refused.body;
  const boost::json::value refusal = json(refused);
  const boost::json::object& error = refusal.at("error").as_object();
  EXPECT_EQ(error.at("field").as_string(), "environment");
  const std::string message(error.at("message").as_string());
  EXPECT_NE(message.find("\"indoor-nowhere\""), std::string::npos) << message;
  EXPECT_NE(message.find("procedural, broken, "), std::string::npos) << message;
  EXPECT_NE(message.find("window"), std::string::npos) << message;
  const boost::json::value after_refusal = json(request("GET", params));
  EXPECT_EQ(after_refusal.at("generation").to_number<std::uint64_t>(), 0u);
  EXPECT_EQ(after_refusal.at("environment").at("value").as_string(), "procedural");
  for (const auto& p : after_refusal.at("frame").at("params").as_array()) {
    if (p.at("name").as_string() == "exposure") {
      EXPECT_EQ(p.at("value").to_number<double>(), 1.0);
    }
  }
  EXPECT_LE(meanAbsDifference(procedural, pixelsOf(request("GET", snapshot).body)), kSame)
      << "a refused change was drawn";

  // The window: GET shows it, and the snapshots differ from the studio's.
  cli::HttpReply set = request("PUT", params, R"({"environment": "window"})");
  ASSERT_EQ(set.status, 200) << set.body;
  EXPECT_EQ(json(set).at("environment").at("value").as_string(), "window");
  EXPECT_EQ(environment().at("value").as_string(), "window");
  const std::vector<std::uint8_t> window = pixelsOf(request("GET", snapshot).body);
  const double window_twice = meanAbsDifference(window, pixelsOf(request("GET", snapshot).body));
  const double apart = meanAbsDifference(procedural, window);
  std::printf("environment: procedural against window %.2f levels; each drawn twice %.2f, %.2f\n",
              apart, procedural_twice, window_twice);
  EXPECT_GT(apart, kDifferent);
  EXPECT_LE(window_twice, kSame);
  EXPECT_FALSE(environment().as_object().contains("error"));

  // Back to procedural: the studio's image again.
  set = request("PUT", params, R"({"environment": "procedural"})");
  ASSERT_EQ(set.status, 200) << set.body;
  EXPECT_EQ(environment().at("value").as_string(), "procedural");
  EXPECT_LE(meanAbsDifference(procedural, pixelsOf(request("GET", snapshot).body)), kSame);

  // A file, as given: listed, and drawn as the window by name was.
  const std::string file = (dir / "window.exr").string();
  set = request("PUT", params, boost::json::serialize(boost::json::object{{"environment", file}}));
  ASSERT_EQ(set.status, 200) << set.body;
  EXPECT_EQ(environment().at("value").as_string(), file);
  EXPECT_EQ(environment().at("options").as_array().back().as_string(), file);
  EXPECT_LE(meanAbsDifference(window, pixelsOf(request("GET", snapshot).body)), kSame);

  // One that cannot be made: accepted (it is a file), then the session keeps the window, says
  // why in GET and logs it.
  set = request("PUT", params, R"({"environment": "broken"})");
  ASSERT_EQ(set.status, 200) << set.body;
  EXPECT_LE(meanAbsDifference(window, pixelsOf(request("GET", snapshot).body)), kSame);
  listed = environment();
  EXPECT_EQ(listed.at("value").as_string(), file) << listed;
  ASSERT_TRUE(listed.as_object().contains("error")) << listed;
  EXPECT_NE(std::string(listed.at("error").as_string()).find("broken.exr"), std::string::npos)
      << listed;
  EXPECT_NE(server_->log().find("broken.exr"), std::string::npos) << server_->log();

  // A viewer sets it too; its next frames show it.
  auto viewer = cli::ViewerStream::open(url_, "env", "&width=160&height=90&mode=metal", 30s);
  ASSERT_TRUE(viewer.ok()) << viewer.error.message;
  const auto nextStill = [&]() -> std::vector<std::uint8_t> {
    for (int i = 0; i < 50; ++i) {
      std::string bytes;
      if (!viewer.value->receive(bytes).message.empty()) return {};
      if (bytes.starts_with("{")) continue;  // a text reply
      const auto header = server::readFrameHeader(
          std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
      if (header && header->quality == 90) return pixelsOf(bytes.substr(server::kFrameHeaderBytes));
    }
    return {};
  };
  const std::vector<std::uint8_t> live_window = nextStill();
  ASSERT_EQ(live_window.size(), window.size());
  ASSERT_TRUE(viewer.value->sendText(R"({"params": {"environment": "nowhere"}})").message.empty());
  const std::string text = textReply(*viewer.value);
  EXPECT_NE(text.find("params.environment"), std::string::npos) << text;
  EXPECT_NE(text.find("nowhere"), std::string::npos) << text;
  ASSERT_TRUE(
      viewer.value->sendText(R"({"params": {"environment": "procedural"}})").message.empty());
  const std::vector<std::uint8_t> live_procedural = nextStill();
  const double live_apart = meanAbsDifference(live_window, live_procedural);
  std::printf("environment: a viewer's still frames (JPEG q 90) %.2f levels apart\n", live_apart);
  EXPECT_GT(live_apart, kDifferent);
  EXPECT_EQ(environment().at("value").as_string(), "procedural");
  viewer.value->close();

  // --environment at start: an unknown name, naming the option and listing the names.
  const fs::path out = scratch("environment-start.out");
  const std::string server =
      std::string(DEXTWIN_SERVER) + " --no-demo --no-grpc --http 127.0.0.1:0";
  EXPECT_EQ(run(server + " --environment-dir " + dir.string() + " --environment nowhere > " +
                out.string() + " 2>&1"),
            1);
  EXPECT_NE(readFile(out).find("--environment: environment \"nowhere\": no such environment; "
                               "installed: procedural, broken, "),
            std::string::npos)
      << readFile(out);
  EXPECT_EQ(run(server + " --environment " + (dir / "missing.exr").string() + " > " + out.string() +
                " 2>&1"),
            1);
  EXPECT_NE(readFile(out).find("missing.exr\": no such image file"), std::string::npos)
      << readFile(out);
  EXPECT_EQ(run(server + " --environment-dir " + (dir / "none").string() + " > " + out.string() +
                " 2>&1"),
            2);
  EXPECT_NE(readFile(out).find("--environment-dir"), std::string::npos) << readFile(out);
}

TEST_F(ServerHttp, ReplayExitCodesSayWhatWentWrong) {
  const fs::path recording = scratch("short.dxr");
  ASSERT_TRUE(sim::writeRecording(recording.string(), pocketJson(), 0, pocketBatches(2)));
  const std::string cli = std::string(DEXTWIN_CLI) + " replay " + recording.string();
  // Nobody listens on port 1: unreachable.
  EXPECT_EQ(run(cli + " --server http://127.0.0.1:1 2> /dev/null"), 3);
  // Not a recording: a refused input.
  const fs::path junk = scratch("junk.dxr");
  std::ofstream(junk) << "hello";
  EXPECT_EQ(run(std::string(DEXTWIN_CLI) + " replay " + junk.string() + " --server " + serverUrl() +
                " 2> /dev/null"),
            2);
  // A bad speed.
  EXPECT_EQ(run(cli + " --speed fast --server " + serverUrl() + " 2> /dev/null"), 2);
  // A good one into a new session the server names.
  EXPECT_EQ(run(cli + " --server " + serverUrl() + " --speed max > /dev/null"), 0);
}

// Three viewers read every frame while a fourth reads nothing (a 4 KiB receive window): the
// three see the whole cut, the server's memory stays within a bound, and when the slow one reads
// again it gets the newest picture after at most the few frames its socket held, not a queue.
TEST_F(ServerHttp, ThrottledViewerGetsTheNewestFrameAndCostsNoMemory) {
  makeSession("slow");
  const fs::path recording = scratch("slow.dxr");
  const std::vector<sim::SampleBatch> batches = pocketBatches();
  ASSERT_TRUE(sim::writeRecording(recording.string(), pocketJson(), 0, batches));

  auto throttled = cli::ViewerStream::open(url_, "slow", "&width=640&height=480", 30s, 4096);
  ASSERT_TRUE(throttled.ok()) << throttled.error.message;
  std::vector<std::atomic<std::size_t>> counts(3);
  std::vector<std::uint64_t> last_sequence(3, 0);
  std::atomic<bool> stop{false};
  std::vector<std::thread> readers;
  for (int i = 0; i < 3; ++i) {
    readers.emplace_back([&, i] {
      auto v = cli::ViewerStream::open(url_, "slow", "&width=160&height=120", 5s);
      if (!v.ok()) return;
      while (!stop) {
        std::string bytes;
        if (!v.value->receive(bytes).message.empty()) break;
        auto h = server::readFrameHeader(
            std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
        if (!h) break;
        ++counts[static_cast<std::size_t>(i)];
        last_sequence[static_cast<std::size_t>(i)] = h->last_sequence;
      }
    });
  }
  // The baseline once every viewer has had a frame: the session's renderer and its environment
  // (an HDRI read and prefiltered, slower on a loaded machine) are made by then.
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < deadline &&
         std::any_of(counts.begin(), counts.end(), [](const auto& c) { return c.load() == 0; }))
    std::this_thread::sleep_for(50ms);
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(json(request("GET", "/api/v1/sessions/slow")).at("viewers").to_number<int>(), 4);
  const long rss_before = server_->rssKiB();
  // About 4 s of cutting (the recording at 4× machine speed).
  ASSERT_EQ(run(std::string(DEXTWIN_CLI) + " replay " + recording.string() + " --server " +
                serverUrl() + " --session slow --speed 4 > /dev/null"),
            0);
  std::this_thread::sleep_for(1s);
  const long rss_after = server_->rssKiB();
  stop = true;
  for (auto& t : readers) t.join();

  const std::uint64_t final_sequence = batches.back().sequence;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(counts[static_cast<std::size_t>(i)].load(), 5u) << "viewer " << i;
    EXPECT_EQ(last_sequence[static_cast<std::size_t>(i)], final_sequence) << "viewer " << i;
  }
  // Bounded: the slow viewer holds at most one frame in the server. Asserted without
  // AddressSanitizer only: its quarantine of freed memory (256 MiB), redzones and shadow grow
  // the RSS with the load (262 to 446 MiB over this test on 2 cores), whatever the server holds.
  if (!kAddressSanitizer) {
    EXPECT_LT(rss_after - rss_before, 64 * 1024)
        << rss_before << " KiB before, " << rss_after << " KiB after";
  }

  // The slow viewer now reads: after the frames the sockets held (the server's 64 KiB send
  // buffer and the client's 4 KiB window, both doubled by Linux) and the one pending in the
  // server, the newest state.
  std::size_t stale = 0, smallest = SIZE_MAX;
  bool newest = false;
  for (int i = 0; i < 64 && !newest; ++i) {
    std::string bytes;
    ASSERT_TRUE(throttled.value->receive(bytes).message.empty());
    auto h = server::readFrameHeader(
        std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    ASSERT_TRUE(h);
    smallest = std::min(smallest, bytes.size());
    if (h->last_sequence == final_sequence) {
      newest = true;
    } else {
      ++stale;
    }
  }
  EXPECT_TRUE(newest) << "after " << stale << " older frames";
  const std::size_t held = (2 * 64 * 1024 + 2 * 4096) / smallest + 2;
  EXPECT_LE(stale, held) << "frames of at least " << smallest << " bytes";
}

// A bounded fuzz of the protocol handlers: raw bytes on the HTTP port, requests with random
// methods, paths, queries and bodies, random binary messages on /ws/ingest and random text on
// /ws. Every request gets an answer or a closed connection; the server stays up and its
// session keeps serving. Seeded: a failure names the seed.
TEST_F(ServerHttp, FuzzedRequestsAndMessagesNeverBringItDown) {
  makeSession("fz");
  const std::uint32_t seed = ::testing::UnitTest::GetInstance()->random_seed();
  std::mt19937 rng(seed);
  const auto randomBytes = [&](std::size_t n) {
    std::string b(n, '\0');
    for (char& c : b) c = static_cast<char>(rng() & 0xFF);
    return b;
  };
  const std::vector<std::string> paths{
      "/",
      "/healthz",
      "/metrics",
      "/api/v1/sessions",
      "/api/v1/sessions/fz",
      "/api/v1/sessions/fz/samples",
      "/api/v1/sessions/fz/snapshot",
      "/api/v1/sessions/fz/figures",
      "/api/v1/sessions/fz/params",
      "/api/v1/sessions/%00/x",
      "/api/v1/sessions/fz/snapshot?width=-1&height=1e9&mode=%ff",
      "/api/v1/sessions/fz/snapshot?min_version=99999999999999999999"};
  const std::vector<std::string> methods{"GET", "POST", "PUT", "DELETE", "PATCH", "HEAD"};
  const std::string good = sim::sampleBatchJson(pocketBatches(1)[0]);
  for (int i = 0; i < 150; ++i) {
    SCOPED_TRACE("seed " + std::to_string(seed) + ", request " + std::to_string(i));
    std::string body;
    switch (rng() % 4) {
      case 0:
        body = randomBytes(rng() % 512);
        break;
      case 1:
        body = good.substr(0, rng() % good.size());
        break;  // truncated JSON
      case 2: {
        body = good;
        for (int k = 0; k < 8; ++k) body[rng() % body.size()] = static_cast<char>(rng() & 0xFF);
        break;
      }
      default:
        body = "{\"id\": " + std::to_string(rng()) + ", \"scene\": [1, {\"x\": null}]}";
    }
    std::string path = paths[rng() % paths.size()];
    if (path.find("snapshot") != std::string::npos)
      path += (path.find('?') == std::string::npos ? "?" : "&") +
              std::string("timeout_ms=50&width=32&height=32");
    const std::string method = methods[rng() % methods.size()];
    if (method == "DELETE" && path == "/api/v1/sessions/fz") continue;  // the session stays
    auto r = cli::httpRequest(url_, method, path, body, 30s);
    if (r.ok()) {
      EXPECT_GE(r.value->status, 200);
    }
  }
  // Raw garbage on the socket: malformed HTTP.
  for (int i = 0; i < 20; ++i) {
    auto r = cli::httpRequest(url_, "GET", "/\r\n" + randomBytes(64), "", 10s);
    if (r.ok()) {
      EXPECT_GE(r.value->status, 400);
    }
  }
  // Random binary messages on the ingest stream: each refused in an ack, in order.
  auto ingest = cli::IngestStream::open(url_, "fz", 30s);
  ASSERT_TRUE(ingest.ok()) << ingest.error.message;
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(ingest.value->send(randomBytes(1 + rng() % 2048)).message.empty());
    std::string ack;
    ASSERT_TRUE(ingest.value->receive(ack).message.empty()) << "message " << i;
    ASSERT_TRUE(sim::parseBatchAck(ack)) << "message " << i;
  }
  ingest.value->close();
  // Random text on a viewer stream.
  auto viewer = cli::ViewerStream::open(url_, "fz", "&width=32&height=32", 30s);
  ASSERT_TRUE(viewer.ok()) << viewer.error.message;
  for (int i = 0; i < 50; ++i) {
    const std::string text = rng() % 2
                                 ? "{\"zoom\": " + std::to_string(static_cast<int>(rng())) + "}"
                                 : randomBytes(rng() % 256);
    if (!viewer.value->sendText(text).message.empty()) break;  // the server may close on junk
  }
  viewer.value->close();

  EXPECT_TRUE(server_->running());
  EXPECT_EQ(request("GET", "/healthz").status, 200);
  EXPECT_EQ(request("GET", "/api/v1/sessions/fz/snapshot?width=32&height=32").status, 200);
}

TEST_F(ServerHttp, TokensGuardIngestControlAndViewing) {
  const fs::path tokens = scratch("tokens.txt");
  std::ofstream(tokens)
      << "# test tokens\ncontrol http-control-token-0001\nview http-view-token-00002\n";
  start({"--token-file", tokens.string()});
  const auto as = [&](const std::string& token, const std::string& method,
                      const std::string& target, const std::string& body = "") {
    cli::ServerUrl url = url_;
    url.token = token;
    auto r = cli::httpRequest(url, method, target, body, 30s);
    EXPECT_TRUE(r.ok()) << r.error.message;
    return r.ok() ? r.value->status : 0;
  };
  const std::string create = "{\"id\":\"t\",\"scene\":" + pocketJson() + "}";
  EXPECT_EQ(as("", "GET", "/healthz"), 200);  // probes stay open
  EXPECT_EQ(as("", "GET", "/api/v1/sessions"), 401);
  EXPECT_EQ(as("", "GET", "/metrics"), 401);
  EXPECT_EQ(as("http-view-token-0000", "GET", "/api/v1/sessions"), 401);  // one short
  EXPECT_EQ(as("http-view-token-00002", "GET", "/api/v1/sessions"), 200);
  EXPECT_EQ(as("http-view-token-00002", "GET", "/metrics"), 200);
  EXPECT_EQ(as("http-view-token-00002", "POST", "/api/v1/sessions", create), 403);
  EXPECT_EQ(as("http-control-token-0001", "POST", "/api/v1/sessions", create), 201);
  EXPECT_EQ(
      as("", "GET", "/api/v1/sessions/t/snapshot?width=64&height=64&token=http-view-token-00002"),
      200);  // the query form, as a browser's page uses it
  EXPECT_EQ(as("http-view-token-00002", "POST", "/api/v1/sessions/t/samples", "{}"), 403);

  // WebSockets: the ingest needs control, a viewer a view token.
  cli::ServerUrl view = url_, control = url_;
  view.token = "http-view-token-00002";
  control.token = "http-control-token-0001";
  auto refused = cli::IngestStream::open(view, "t", 30s);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error.message.find("HTTP 403"), std::string::npos) << refused.error.message;
  EXPECT_FALSE(cli::ViewerStream::open(url_, "t", "", 30s).ok());
  auto viewer = cli::ViewerStream::open(view, "t", "&width=64&height=64", 30s);
  ASSERT_TRUE(viewer.ok()) << viewer.error.message;
  std::string frame;
  EXPECT_TRUE(viewer.value->receive(frame).message.empty());
  EXPECT_TRUE(frame.starts_with("DXTF"));
  // A view token may watch, not set the session's parameters (over /ws or REST).
  ASSERT_TRUE(viewer.value->sendText(R"({"params": {"materials": {"stock": {"roughness": 0.4}}}})")
                  .message.empty());
  const std::string text = textReply(*viewer.value);
  EXPECT_NE(text.find("\"forbidden\""), std::string::npos) << text;
  EXPECT_EQ(as("http-view-token-00002", "PUT", "/api/v1/sessions/t/params",
               R"({"materials": {"stock": {"roughness": 0.4}}})"),
            403);
  viewer.value->close();

  // dextwin replay: refused without the token (an error reply: 1), streams with it.
  const fs::path recording = scratch("tokens.dxr");
  ASSERT_TRUE(sim::writeRecording(recording.string(), pocketJson(), 0, pocketBatches(3)));
  const std::string replay = std::string(DEXTWIN_CLI) + " replay " + recording.string() +
                             " --session t --speed max --server " + serverUrl();
  EXPECT_EQ(run(replay + " 2> /dev/null"), 1);
  const fs::path control_file = scratch("control.txt");
  std::ofstream(control_file) << "http-control-token-0001\n";
  EXPECT_EQ(run(replay + " --token-file " + control_file.string() + " > /dev/null"), 0);
}

}  // namespace
}  // namespace dextwin

namespace dextwin {
namespace {

// The browser monitor's files are served from the binary, each with its type, and every module
// one of them imports is among them; the surface data the plots read and the legends of the
// analysis views are served for a turning session.
TEST_F(ServerHttp, ServesTheMonitorAndItsSurfaceData) {
  const cli::HttpReply page = request("GET", "/");
  ASSERT_EQ(page.status, 200);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_NE(page.body.find(R"(<script type="module" src="/monitor.js">)"), std::string::npos);
  EXPECT_EQ(request("GET", "/index.html").body, page.body);
  EXPECT_EQ(request("POST", "/").status, 405);
  EXPECT_EQ(request("GET", "/nothing.js").status, 404);
  const cli::HttpReply uplot = request("GET", "/vendor/uPlot.iife.min.js");
  ASSERT_EQ(uplot.status, 200);
  EXPECT_EQ(uplot.content_type, "text/javascript; charset=utf-8");
  EXPECT_NE(uplot.body.find("uPlot"), std::string::npos);
  EXPECT_NE(request("GET", "/vendor/uPlot.LICENSE.txt").body.find("MIT"), std::string::npos);
  EXPECT_EQ(request("GET", "/style.css").content_type, "text/css; charset=utf-8");
  // Every `from "./x.js"` of every module, followed from monitor.js.
  std::vector<std::string> pending{"/monitor.js"}, seen;
  while (!pending.empty()) {
    const std::string path = pending.back();
    pending.pop_back();
    if (std::find(seen.begin(), seen.end(), path) != seen.end()) continue;
    seen.push_back(path);
    const cli::HttpReply module = request("GET", path);
    ASSERT_EQ(module.status, 200) << path;
    EXPECT_EQ(module.content_type, "text/javascript; charset=utf-8") << path;
    for (std::size_t at = module.body.find("from \"./"); at != std::string::npos;
         at = module.body.find("from \"./", at + 1)) {
      const std::size_t start = at + 8, end = module.body.find('"', start);
      pending.push_back("/" + module.body.substr(start, end - start));
    }
  }
  EXPECT_GE(seen.size(), 6u);  // monitor.js and the modules it imports

  // The pocket has no analysed surface; turning has one.
  makeSession("pocket");
  ASSERT_EQ(
      json(request("GET", "/api/v1/sessions/pocket/surfaces")).at("surfaces").as_array().size(),
      0u);
  ASSERT_EQ(request("POST", "/api/v1/sessions",
                    "{\"id\":\"turning\",\"scene\":" + test::standardSceneJson("turning", kH) + "}")
                .status,
            201);
  boost::json::value list;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  do {  // the writer analyses the scene's processes after the session is made
    list = json(request("GET", "/api/v1/sessions/turning/surfaces"));
    if (!list.at("surfaces").as_array().empty()) break;
    std::this_thread::sleep_for(100ms);
  } while (std::chrono::steady_clock::now() < deadline);
  ASSERT_EQ(list.at("surfaces").as_array().size(), 1u);
  const auto& surface = list.at("surfaces").as_array()[0].as_object();
  EXPECT_EQ(surface.at("kind").as_string(), "turning");
  const auto profiles = surface.at("profiles").to_number<std::size_t>();
  ASSERT_GE(profiles, 2u);
  // The figures report the same surface's Ra and profile count.
  const boost::json::value figures = json(request("GET", "/api/v1/sessions/turning/figures"));
  const auto& roughness = figures.at("roughness").as_array()[0].as_object();
  EXPECT_EQ(roughness.at("profiles").to_number<std::size_t>(), profiles);
  // (the surface's is the renderer's float)
  EXPECT_NEAR(roughness.at("Ra_um").to_number<double>(), surface.at("ra_um").to_number<double>(),
              1e-6 * roughness.at("Ra_um").to_number<double>());

  const boost::json::value data =
      json(request("GET", "/api/v1/sessions/turning/surfaces/0?max_points=100&max_cells=4096"));
  const auto& series = data.at("profiles").at("series").as_array();
  EXPECT_EQ(series.size(), profiles);
  const std::size_t points = data.at("profiles").at("u_mm").as_array().size();
  EXPECT_LE(points, 100u);
  EXPECT_GE(points, 90u);
  for (const auto& s : series) EXPECT_EQ(s.at("heights_um").as_array().size(), points);
  const auto& heights = data.at("heights").as_object();
  const auto cells =
      heights.at("rows").to_number<std::size_t>() * heights.at("cols").to_number<std::size_t>();
  EXPECT_LE(cells, 4096u);
  EXPECT_EQ(heights.at("values_um").as_array().size(), cells);
  EXPECT_LT(heights.at("min_um").to_number<double>(), heights.at("max_um").to_number<double>());

  const cli::HttpReply few = request("GET", "/api/v1/sessions/turning/surfaces/0?max_points=1");
  EXPECT_EQ(few.status, 400);
  EXPECT_EQ(json(few).at("error").at("field").as_string(), "max_points");
  EXPECT_EQ(request("GET", "/api/v1/sessions/turning/surfaces/1").status, 404);
  EXPECT_EQ(request("GET", "/api/v1/sessions/turning/surfaces/x").status, 404);
  EXPECT_EQ(request("PUT", "/api/v1/sessions/turning/surfaces").status, 405);

  // The legends span the display patch's heights (2 % to spare) and 1.25 x its highest Ra.
  const boost::json::value info = json(request("GET", "/api/v1/sessions/turning"));
  const auto& legends = info.at("legends").as_object();
  const auto& height = legends.at("height_um").as_array();
  EXPECT_LT(height[0].to_number<double>(), heights.at("min_um").to_number<double>());
  EXPECT_GT(height[1].to_number<double>(), heights.at("max_um").to_number<double>());
  const auto& ra = legends.at("ra_um").as_array();
  EXPECT_EQ(ra[0].to_number<double>(), 0.0);
  EXPECT_GE(ra[1].to_number<double>(), 1.25 * surface.at("ra_um").to_number<double>() * (1 - 1e-6));
}

}  // namespace
}  // namespace dextwin
