#include "record_command.h"

#include "progress_bar.h"

#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/scene_load.h"

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

namespace dextwin::cli {

void addRecordCommand(CLI::App& app, RecordArgs& args, int& exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "record",
      "Turn a scene's toolpaths and turning/grinding passes (with their vibration) into timed "
      "sample batches (a recording to replay)");
  cmd->add_option("scene", args.scene_path, "Scene JSON (dextwin.v1.Scene)")->required();
  cmd->add_option("--out", args.out_path, "Recording file to write")->required();
  cmd->add_option("--rate-hz", args.rate_hz, "Trajectory samples per second")
      ->check(CLI::Range(1.0, 1e7));
  cmd->add_option("--feed-mm-min", args.feed_mm_per_min,
                  "Feed along every toolpath, mm/min (passes keep their own feed per revolution)")
      ->check(CLI::Range(1e-3, 1e7));
  cmd->add_option("--vibration-rate-hz", args.vibration_rate_hz,
                  "Samples per second of the passes' vibration series")
      ->check(CLI::Range(1.0, 1e7));
  cmd->add_option("--batch-samples", args.batch_samples, "Samples per batch")
      ->check(CLI::Range(1, 10'000'000));
  cmd->add_option("--producer", args.producer_id, "Producer id of the batches");
  cmd->callback([&args, &exit_code] { exit_code = runRecord(args); });
}

int runRecord(const RecordArgs& args) {
  std::ifstream in(args.scene_path, std::ios::binary);
  if (!in) {
    std::cerr << "dextwin record: " << args.scene_path << ": cannot open the scene file\n";
    return 2;
  }
  std::ostringstream text;
  text << in.rdbuf();
  auto scene = sim::loadSceneJson(text.str());
  if (!scene) {
    std::cerr << "dextwin record: " << args.scene_path << ": " << scene.error().message << "\n";
    return 2;
  }
  sim::RecordOptions options;
  options.rate_hz = args.rate_hz;
  options.feed_mm_per_min = args.feed_mm_per_min;
  options.batch_samples = args.batch_samples;
  options.vibration_rate_hz = args.vibration_rate_hz;
  options.producer_id = args.producer_id;
  auto batches = sim::recordScene(*scene, options);
  if (!batches) {
    std::cerr << "dextwin record: " << batches.error().message << "\n";
    return 2;
  }
  const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();
  // sim::writeRecording's file, a record at a time under the progress bar.
  auto start = sim::encodeRecordingStart(text.str(), now);
  if (!start) {
    std::cerr << "dextwin record: " << args.scene_path << ": " << start.error().message << "\n";
    return 2;
  }
  {
    std::ofstream out(args.out_path, std::ios::binary | std::ios::trunc);
    if (!out) {
      std::cerr << "dextwin record: " << args.out_path << ": cannot open for writing\n";
      return 1;
    }
    ProgressBar bar =
        ProgressBar::onStderr("record", static_cast<double>(batches->size()), "batches");
    out << *start;
    for (std::size_t i = 0; i < batches->size() && out; ++i) {
      out << sim::encodeBatchRecord((*batches)[i]);
      bar.update(static_cast<double>(i + 1));
    }
    out.close();
    bar.finish();
    if (!out) {
      std::cerr << "dextwin record: " << args.out_path << ": writing failed (disk full?)\n";
      return 1;
    }
  }
  std::size_t samples = 0;
  std::size_t vibration_values = 0;
  for (const auto& b : *batches) {
    samples += b.trajectory.size();
    for (const auto& v : b.vibration) vibration_values += v.values.size();
  }
  const double seconds =
      batches->empty() ? 0.0
                       : 1e-9 * static_cast<double>(batches->back().trajectory.back().time_ns -
                                                    batches->front().trajectory.front().time_ns);
  std::cout << "dextwin record: " << batches->size() << " batches, " << samples << " samples, "
            << vibration_values << " vibration values, " << seconds << " s of machining at "
            << args.rate_hz << " Hz -> " << args.out_path << "\n";
  return 0;
}

}  // namespace dextwin::cli
