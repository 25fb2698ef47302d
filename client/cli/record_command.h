// `dextwin record`: a scene's toolpaths and revolving passes (their vibration as series) as the
// timed sample batches a machine would stream,
// written as a recording file (sim/scene/recording_file.h) for `dextwin replay`.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>

namespace dextwin::cli {

struct RecordArgs {
  std::string scene_path;
  std::string out_path;
  double rate_hz = 2000;
  double feed_mm_per_min = 3000;
  double vibration_rate_hz = 10000;
  std::size_t batch_samples = 100;
  std::string producer_id = "recording";
};

void addRecordCommand(CLI::App& app, RecordArgs& args, int& exit_code);
// 0, 1 (the file cannot be written) or 2 (a bad scene or option).
int runRecord(const RecordArgs& args);

}  // namespace dextwin::cli
