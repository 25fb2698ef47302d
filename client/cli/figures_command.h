// `dextwin figures`: a live session's figures (GET /api/v1/sessions/{id}/figures: the keys of
// `dextwin simulate`'s report, with the version and samples they cover) as indented JSON, on
// stdout or into a file.
#pragma once

#include "server_args.h"

#include <CLI/CLI.hpp>

#include <boost/json/value.hpp>

#include <string>

namespace dextwin::cli {

struct FiguresArgs {
  ServerArgs server;
  std::string session_id;
  std::string out_path;  // "" or "-": stdout
};

void addFiguresCommand(CLI::App& app, FiguresArgs& args, int& exit_code);

// `value` as JSON indented by two spaces a level, one member or element a line, ending in a
// newline; numbers and strings as boost::json::serialize writes them (so it reads back equal).
std::string prettyJson(const boost::json::value& value);

// 0: written; 1: an error reply (its message printed) or a file that cannot be written; 2: a bad
// option; 3: the server cannot be reached.
int runFigures(const FiguresArgs& args);

}  // namespace dextwin::cli
