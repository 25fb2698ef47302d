#include "replay_command.h"

#include "progress_bar.h"
#include "server_args.h"
#include "server_client.h"

#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/sample_load.h"

#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

namespace dextwin::cli {
namespace {

using Clock = std::chrono::steady_clock;

int fail(int code, const std::string& message) {
  std::cerr << "dextwin replay: " << message << "\n";
  return code;
}

// The session to stream into: the one named (created from the recording's scene when the server
// lacks it), or a new one the server names. Its id, or the exit code and message.
struct SessionChoice {
  std::string id;
  int exit_code = 0;
  std::string message;
};

SessionChoice chooseSession(const ServerUrl& url, const ReplayArgs& args,
                            const sim::Recording& recording, std::chrono::milliseconds timeout) {
  if (!args.session_id.empty()) {
    auto found = httpRequest(url, "GET", "/api/v1/sessions/" + args.session_id, "", timeout);
    if (!found.ok()) return {"", found.error.unreachable ? 3 : 1, found.error.message};
    if (found.value->status == 200) return {args.session_id, 0, ""};
    if (found.value->status != 404) {
      return {"", 1,
              "GET /api/v1/sessions/" + args.session_id + ": HTTP " +
                  std::to_string(found.value->status) + " " + found.value->body};
    }
  }
  std::string body = "{";
  if (!args.session_id.empty()) {
    body += "\"id\":" + boost::json::serialize(boost::json::value(args.session_id)) + ",";
  }
  body += "\"scene\":" + recording.scene_json + "}";
  auto made = httpRequest(url, "POST", "/api/v1/sessions", body, timeout);
  if (!made.ok()) return {"", made.error.unreachable ? 3 : 1, made.error.message};
  if (made.value->status != 201) {
    return {"", 1,
            "POST /api/v1/sessions: HTTP " + std::to_string(made.value->status) + " " +
                made.value->body};
  }
  boost::system::error_code ec;
  const boost::json::value reply = boost::json::parse(made.value->body, ec);
  if (ec || !reply.is_object() || !reply.as_object().contains("id") ||
      !reply.at("id").is_string()) {
    return {"", 1, "POST /api/v1/sessions: a reply without an id: " + made.value->body};
  }
  return {std::string(reply.at("id").as_string()), 0, ""};
}

}  // namespace

void addReplayCommand(CLI::App& app, ReplayArgs& args, int& exit_code) {
  CLI::App* cmd = app.add_subcommand("replay", "Stream a recording's batches to a dextwin-server");
  cmd->add_option("recording", args.recording_path, "Recording file (dextwin record)")->required();
  cmd->add_option("--server", args.server_url,
                  "dextwin-server URL (http://HOST:PORT, or https://HOST:PORT with TLS)");
  cmd->add_option("--ca-file", args.ca_file,
                  "CA certificates (PEM) to trust for an https:// server, besides the system's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--speed", args.speed,
                  "Pace: a factor of the recorded time (1: machine speed), or max");
  cmd->add_option("--session", args.session_id,
                  "Session to stream into (created from the recording's scene if missing; "
                  "default: a new one)");
  cmd->add_option("--token-file", args.token_file,
                  "File whose first line is the server's control token (or $DEXTWIN_TOKEN)");
  cmd->add_option("--window", args.window, "Batches in flight at most")->check(CLI::Range(1, 4096));
  cmd->add_option("--timeout", args.timeout_s, "Seconds to wait for the server at most")
      ->check(CLI::Range(0.1, 3600.0));
  cmd->callback([&args, &exit_code] { exit_code = runReplay(args); });
}

int runReplay(const ReplayArgs& args) {
  double speed = 0;  // 0: max
  if (args.speed != "max") {
    const char* end = args.speed.data() + args.speed.size();
    const auto [p, ec] = std::from_chars(args.speed.data(), end, speed);
    if (ec != std::errc() || p != end || !std::isfinite(speed) || speed <= 0) {
      return fail(2, "--speed " + args.speed + ": a factor > 0 or max");
    }
  }
  auto url = parseServerUrl(args.server_url);
  if (!url) return fail(2, url.error().message);
  url->ca_file = args.ca_file;
  if (!args.token_file.empty()) {
    auto token = readTokenFile(args.token_file);
    if (!token) return fail(2, token.error().message);
    url->token = std::move(token).value();
  } else if (const char* env = std::getenv("DEXTWIN_TOKEN"); env != nullptr) {
    url->token = env;
  }
  auto recording = sim::readRecording(args.recording_path);
  if (!recording) return fail(2, recording.error().message);
  if (!recording->dropped_tail.empty()) {
    std::cerr << "dextwin replay: " << args.recording_path << ": " << recording->dropped_tail
              << "; replaying the " << recording->batches.size() << " whole batches before it\n";
  }
  const auto timeout = std::chrono::milliseconds(static_cast<long>(args.timeout_s * 1000));
  const SessionChoice session = chooseSession(*url, args, *recording, timeout);
  if (session.exit_code != 0) return fail(session.exit_code, session.message);
  auto stream = IngestStream::open(*url, session.id, timeout);
  if (!stream.ok()) return fail(stream.error.unreachable ? 3 : 1, stream.error.message);

  const auto& batches = recording->batches;
  const std::int64_t t0 = batches.empty() || batches.front().trajectory.empty()
                              ? 0
                              : batches.front().trajectory.front().time_ns;
  const auto dueOf = [&](const sim::SampleBatch& b, Clock::time_point start) {
    if (speed == 0 || b.trajectory.empty()) return start;
    const double seconds = 1e-9 * static_cast<double>(b.trajectory.back().time_ns - t0) / speed;
    return start +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  };
  const Clock::time_point start = Clock::now();
  ProgressBar bar = ProgressBar::onStderr("replay", static_cast<double>(batches.size()), "batches");
  // A message after the bar's line, not inside it.
  const auto stop = [&bar](int code, const std::string& message) {
    bar.finish();
    return fail(code, message);
  };
  std::size_t sent = 0, acked = 0, samples = 0, duplicates = 0;
  std::uint64_t version = 0;
  while (acked < batches.size()) {
    const bool can_send = sent < batches.size() && sent - acked < args.window;
    if (can_send && (sent == acked || Clock::now() >= dueOf(batches[sent], start))) {
      if (sent == acked) std::this_thread::sleep_until(dueOf(batches[sent], start));
      if (ClientError e = stream.value->send(sim::serializeSampleBatch(batches[sent]));
          !e.message.empty()) {
        return stop(3, e.message);
      }
      samples += batches[sent].trajectory.size();
      ++sent;
      continue;
    }
    std::string bytes;
    if (ClientError e = stream.value->receive(bytes); !e.message.empty()) return stop(3, e.message);
    auto ack = sim::parseBatchAck(bytes);
    if (!ack) return stop(1, ack.error().message);
    const sim::SampleBatch& expected = batches[acked];
    if (ack->outcome.sequence != expected.sequence) {
      return stop(1, "an acknowledgement of sequence " + std::to_string(ack->outcome.sequence) +
                         " where " + std::to_string(expected.sequence) + " was due");
    }
    if (!ack->outcome.accepted) {
      return stop(1, "batch " + std::to_string(expected.sequence) +
                         " refused: " + ack->outcome.field + ": " + ack->outcome.reason);
    }
    if (ack->outcome.duplicate) ++duplicates;
    version = ack->outcome.version;
    ++acked;
    bar.update(static_cast<double>(acked));
  }
  stream.value->close();
  bar.finish();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::cout << "dextwin replay: session " << session.id << ": " << acked << " batches ("
            << duplicates << " already held), " << samples << " samples in " << seconds << " s ("
            << (seconds > 0 ? static_cast<double>(samples) / seconds : 0.0)
            << " samples/s), version " << version << "\n";
  return 0;
}

}  // namespace dextwin::cli
