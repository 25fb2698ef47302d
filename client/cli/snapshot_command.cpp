#include "snapshot_command.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace dextwin::cli {
namespace {

// The longest min_version wait the server takes (timeout_ms).
constexpr long long kMaxServerWaitMs = 600000;

int fail(int code, const std::string& message) {
  std::cerr << "dextwin snapshot: " << message << "\n";
  return code;
}

}  // namespace

void addSnapshotCommand(CLI::App& app, SnapshotArgs& args, int& exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "snapshot", "Write an image of a live session (PNG, JPEG or EXR, by the file's extension)");
  addServerOptions(*cmd, args.server,
                   "Seconds to wait for the server at most, --min-version included");
  cmd->add_option("--session", args.session_id, "Session id")->required();
  cmd->add_option("--out", args.out_path, "Image file to write: .png, .jpg (.jpeg) or .exr")
      ->required();
  addViewOptions(*cmd, args.view);
  cmd->add_option("--min-version", args.min_version,
                  "Wait until the session has reached this scene version (at most --timeout)")
      ->check(CLI::NonNegativeNumber);  // CLI11 would read -3 as 2^64 - 3
  cmd->callback([&args, &exit_code] { exit_code = runSnapshot(args); });
}

sim::Result<std::string> snapshotFormatOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return std::string("png");
  if (ext == ".jpg" || ext == ".jpeg") return std::string("jpg");
  if (ext == ".exr") return std::string("exr");
  return sim::Error{"--out " + path + ": the extension \"" + ext +
                    "\" is not .png, .jpg, .jpeg or .exr"};
}

int runSnapshot(const SnapshotArgs& args) {
  auto format = snapshotFormatOf(args.out_path);
  if (!format) return fail(kExitRefused, format.error().message);
  auto query = viewQuery(args.view);
  if (!query) return fail(kExitRefused, query.error().message);
  auto url = sessionServerUrl(args.server, args.session_id);
  if (!url) return fail(kExitRefused, url.error().message);

  const auto wait = timeoutOf(args.server);
  std::string target =
      "/api/v1/sessions/" + args.session_id + "/snapshot?format=" + *format + *query +
      "&timeout_ms=" + std::to_string(std::min<long long>(wait.count(), kMaxServerWaitMs));
  if (args.min_version) target += "&min_version=" + std::to_string(*args.min_version);
  // The server waits up to timeout_ms for the version and then renders: the reply a little later.
  auto reply = httpRequest(*url, "GET", target, "", wait + std::chrono::seconds(10));
  if (!reply.ok()) return fail(exitCodeOf(reply.error), reply.error.message);
  if (reply.value->status != 200) {
    return fail(kExitFailed, describeErrorReply("GET " + target, *reply.value));
  }
  {
    std::ofstream out(args.out_path, std::ios::binary | std::ios::trunc);
    out.write(reply.value->body.data(), static_cast<std::streamsize>(reply.value->body.size()));
    out.close();
    if (!out) return fail(kExitFailed, "--out " + args.out_path + ": cannot write the image");
  }
  const auto header = [&](const std::string& name) {
    const auto it = reply.value->headers.find(name);
    return it == reply.value->headers.end() ? std::string("?") : it->second;
  };
  std::cout << "dextwin snapshot: session " << args.session_id << " version "
            << header("x-dextwin-version") << " sequence " << header("x-dextwin-sequence") << ": "
            << reply.value->body.size() << " bytes of " << *format << " -> " << args.out_path
            << "\n";
  return kExitOk;
}

}  // namespace dextwin::cli
