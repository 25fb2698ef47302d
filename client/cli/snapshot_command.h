// `dextwin snapshot`: one image of a live session from a dextwin-server's /snapshot — PNG, JPEG
// or EXR as the output file's extension says — written to a file, with the scene version and
// the last sample sequence it shows.
#pragma once

#include "server_args.h"
#include "view_args.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace dextwin::cli {

struct SnapshotArgs {
  ServerArgs server;
  std::string session_id;
  std::string out_path;  // .png, .jpg/.jpeg or .exr
  ViewArgs view;
  std::optional<std::uint64_t> min_version;  // wait (at most --timeout) for this scene version
};

void addSnapshotCommand(CLI::App& app, SnapshotArgs& args, int& exit_code);

// The server's format for an output file's extension (case ignored): "png", "jpg" or "exr";
// an error naming the file and the extension otherwise.
sim::Result<std::string> snapshotFormatOf(const std::string& path);

// 0: written; 1: an error reply (its message printed) or a file that cannot be written; 2: a bad
// option; 3: the server cannot be reached.
int runSnapshot(const SnapshotArgs& args);

}  // namespace dextwin::cli
