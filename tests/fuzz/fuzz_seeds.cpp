// Writes the fuzz targets' seed corpora from real data: the pocket scene recorded at 2 kHz
// (`dextwin record`'s batches) as a recording, its batches as protobuf bytes and JSON, a turning
// batch with spindle angles and vibration, viewer messages, and HTTP requests and WebSocket
// sessions against the fuzzed server's session "s". Usage: fuzz_seeds DIR (DIR/<target>/ made).
#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace dextwin;

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::vector<sim::SampleBatch> record(const std::string& scene_json, std::size_t batch_samples) {
  auto scene = sim::loadSceneJson(scene_json);
  if (!scene) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", scene.error().message.c_str());
    std::exit(1);
  }
  sim::RecordOptions options;
  options.batch_samples = batch_samples;
  auto batches = sim::recordScene(*scene, options);
  if (!batches) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", batches.error().message.c_str());
    std::exit(1);
  }
  return std::move(batches).value();
}

// A client's WebSocket frame (masked, as RFC 6455 asks of clients).
std::string frame(unsigned char opcode, const std::string& payload) {
  std::string out{static_cast<char>(0x80 | opcode)};
  if (payload.size() < 126) {
    out += static_cast<char>(0x80 | payload.size());
  } else {
    out += static_cast<char>(0x80 | 126);
    out += static_cast<char>(payload.size() >> 8);
    out += static_cast<char>(payload.size() & 0xFF);
  }
  const char mask[4] = {0x11, 0x22, 0x33, 0x44};
  out.append(mask, 4);
  for (std::size_t i = 0; i < payload.size(); ++i)
    out += static_cast<char>(payload[i] ^ mask[i % 4]);
  return out;
}

std::string upgrade(const std::string& target) {
  return "GET " + target +
         " HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
}

std::string request(const std::string& method, const std::string& target,
                    const std::string& body = "") {
  return method + " " + target +
         " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n" +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const fs::path dir = argv[1];
  for (const char* target : {"recording", "sample_batch", "viewer_message", "http"}) {
    fs::create_directories(dir / "seeds" / target);
    fs::create_directories(dir / "corpus" / target);
  }
  const std::string scenes = DEXTWIN_SCENES_DIR;
  const std::string pocket_json = readFile(scenes + "/pocket.json");
  const std::vector<sim::SampleBatch> pocket = record(pocket_json, 20);
  const std::vector<sim::SampleBatch> turning = record(readFile(scenes + "/turning.json"), 8);

  // Recordings: the pocket's first batches, whole and with a torn last record.
  const fs::path recordings = dir / "seeds" / "recording";
  const std::vector<sim::SampleBatch> few(pocket.begin(), pocket.begin() + 4);
  const fs::path whole = recordings / "pocket-4.dxr";
  if (sim::Status s = sim::writeRecording(whole.string(), pocket_json, 1, few); !s) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", s.error().message.c_str());
    return 1;
  }
  const std::string bytes = readFile(whole);
  write(recordings, "pocket-4-torn.dxr", bytes.substr(0, bytes.size() - 7));

  // Batches: protobuf bytes and JSON, milling and turning (spindle angle, vibration).
  const fs::path batches = dir / "seeds" / "sample_batch";
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, pocket.size() / 2}) {
    write(batches, "pocket-" + std::to_string(i) + ".pb", sim::serializeSampleBatch(pocket[i]));
  }
  write(batches, "pocket-0.json", sim::sampleBatchJson(pocket[0]));
  for (const auto& b : turning) {
    if (!b.vibration.empty()) {
      write(batches, "turning.pb", sim::serializeSampleBatch(b));
      write(batches, "turning.json", sim::sampleBatchJson(b));
      break;
    }
  }

  const fs::path viewer = dir / "seeds" / "viewer_message";
  write(viewer, "camera.json", R"({"view": "top", "mode": "pbr", "width": 320, "height": 180,
    "zoom": 2, "azimuth_rad": 0.5, "elevation_rad": -0.25})");
  write(
      viewer, "params.json",
      R"({"params": {"materials": {"stock": {"roughness": 0.3, "tag_color": [0.9, 0.1, 0.1]}}}})");

  // HTTP against the fuzzed server's session "s" (a 20 x 20 x 10 mm block, flat end mill 1).
  sim::SampleBatch cut;
  cut.producer_id = "fuzz";
  cut.sequence = 1;
  for (int i = 0; i < 5; ++i) {
    sim::TrajectorySample sample;
    sample.time_ns = 1'000'000 * i;
    sample.tool_id = 1;
    sample.position_mm = {4.0 + 3.0 * i, 10.0, 8.0};
    cut.trajectory.push_back(sample);
  }
  const fs::path http = dir / "seeds" / "http";
  write(http, "healthz", request("GET", "/healthz"));
  write(http, "sessions", request("GET", "/api/v1/sessions"));
  write(http, "figures", request("GET", "/api/v1/sessions/s/figures"));
  write(http, "snapshot",
        request("GET", "/api/v1/sessions/s/snapshot?width=16&height=16&mode=pbr"));
  write(http, "params",
        request("PUT", "/api/v1/sessions/s/params",
                R"({"materials": {"stock": {"roughness": 0.4}}})"));
  write(http, "samples", request("POST", "/api/v1/sessions/s/samples", sim::sampleBatchJson(cut)));
  write(http, "create",
        request("POST", "/api/v1/sessions",
                R"({"id": "t", "scene": {"name": "b", "stock": {"box": {"minMm":
      {"x": 0, "y": 0, "z": 0}, "maxMm": {"x": 5, "y": 5, "z": 5}}}, "settings": {"resolutionMm": 1}}})"));
  write(http, "delete", request("DELETE", "/api/v1/sessions/t"));
  write(http, "ingest", upgrade("/ws/ingest?session=s") + frame(2, sim::serializeSampleBatch(cut)));
  write(
      http, "viewer",
      upgrade("/ws?session=s&width=16&height=16") + frame(1, R"({"zoom": 1.5, "mode": "height"})"));
  return 0;
}
