// ProgressBar: one line on a terminal that says how far a long run has come (replay, record,
// offline simulate) — a bar, the percentage, the count with its unit, the time spent and left,
// the stage — redrawn at most ten times a second, and nothing at all when its stream is not a
// terminal (a script's log gets no control characters).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <ostream>
#include <stop_token>
#include <string>
#include <string_view>
#include <thread>

namespace dextwin::cli {

// The line drawn for `done` of `total` units, `elapsed_s` seconds in (no control characters):
//   "replay [##########----------]  50% 400/800 batches, 2.0 s, 2.0 s left: cut"
// `done` is clamped to [0, total]; the time left is left out until something is done, and the
// count when `unit` is empty (a run counted in stages shows "3/6" then).
std::string formatProgressLine(std::string_view label, double done, double total,
                               std::string_view unit, std::string_view stage, double elapsed_s,
                               int bar_width = 24);

class ProgressBar {
 public:
  using Clock = std::chrono::steady_clock;
  // The shortest time between two drawings: at most ten a second.
  static constexpr Clock::duration kMinInterval = std::chrono::milliseconds(100);

  // Draws on `out` when it is not null (silent otherwise); `total` units of work (> 0).
  ProgressBar(std::ostream* out, std::string label, double total, std::string unit,
              Clock::time_point start = Clock::now());
  // On stderr when stderr is a terminal (isatty), else silent.
  static ProgressBar onStderr(std::string label, double total, std::string unit);

  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  // Moving is for making one (onStderr): not once it ticks.
  ProgressBar(ProgressBar&& other) noexcept;
  ProgressBar& operator=(ProgressBar&&) = delete;
  ~ProgressBar();  // finish()

  // `done` units so far, and what is being done (may be empty). Drawn unless the last drawing
  // is less than kMinInterval before `now` (then the next drawing shows it).
  void update(double done, std::string_view stage = {}, Clock::time_point now = Clock::now());
  // Redraws every kMinInterval from a thread of its own until finish(): for a run whose updates
  // come seconds apart (a stage at a time), so that the line shows the newest stage and time.
  void tick();
  // Draws the last state and ends the line; once (later calls do nothing). Call it before
  // printing anything else on the terminal.
  void finish(Clock::time_point now = Clock::now());

  bool enabled() const { return out_ != nullptr; }
  int drawings() const;  // how many times the line was drawn

 private:
  void drawLocked(Clock::time_point now);

  std::ostream* out_;
  std::string label_, unit_, stage_;
  double total_;
  double done_ = 0;
  Clock::time_point start_;
  Clock::time_point last_drawn_{};
  int drawings_ = 0;
  bool finished_ = false;
  mutable std::mutex mutex_;  // the state above, between update() and the ticking thread
  std::condition_variable_any wake_;
  std::jthread ticker_;  // last: stopped and joined first
};

}  // namespace dextwin::cli
