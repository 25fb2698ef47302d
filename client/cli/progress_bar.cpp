#include "progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <utility>

namespace dextwin::cli {
namespace {

// "0.4 s", "12.3 s", "2 min 05 s": a person's reading of a duration.
std::string duration(double seconds) {
  char text[32];
  if (!(seconds >= 0)) seconds = 0;
  if (seconds < 60) {
    std::snprintf(text, sizeof text, "%.1f s", seconds);
  } else {
    const long s = std::lround(seconds);
    std::snprintf(text, sizeof text, "%ld min %02ld s", s / 60, s % 60);
  }
  return text;
}

std::string count(double n) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f", n);
  return text;
}

}  // namespace

std::string formatProgressLine(std::string_view label, double done, double total,
                               std::string_view unit, std::string_view stage, double elapsed_s,
                               int bar_width) {
  const double fraction = total > 0 ? std::clamp(done / total, 0.0, 1.0) : 1.0;
  const double clamped = fraction * total;
  const int filled = static_cast<int>(std::floor(fraction * bar_width));
  std::string line(label);
  line += " [";
  line.append(static_cast<std::size_t>(filled), '#');
  line.append(static_cast<std::size_t>(bar_width - filled), '-');
  char percent[8];
  std::snprintf(percent, sizeof percent, "%3d%%", static_cast<int>(std::floor(fraction * 100)));
  line += "] ";
  line += percent;
  line += " " + count(clamped) + "/" + count(total);
  if (!unit.empty()) line += " " + std::string(unit);
  line += ", " + duration(elapsed_s);
  if (clamped > 0 && fraction < 1) {
    line += ", " + duration(elapsed_s * (total - clamped) / clamped) + " left";
  }
  if (!stage.empty()) line += ": " + std::string(stage);
  return line;
}

ProgressBar::ProgressBar(std::ostream* out, std::string label, double total, std::string unit,
                         Clock::time_point start)
    : out_(out), label_(std::move(label)), unit_(std::move(unit)), total_(total), start_(start) {}

ProgressBar ProgressBar::onStderr(std::string label, double total, std::string unit) {
  return ProgressBar(isatty(STDERR_FILENO) == 1 ? &std::cerr : nullptr, std::move(label), total,
                     std::move(unit));
}

ProgressBar::ProgressBar(ProgressBar&& other) noexcept
    : out_(std::exchange(other.out_, nullptr)),
      label_(std::move(other.label_)),
      unit_(std::move(other.unit_)),
      stage_(std::move(other.stage_)),
      total_(other.total_),
      done_(other.done_),
      start_(other.start_),
      last_drawn_(other.last_drawn_),
      drawings_(other.drawings_),
      finished_(std::exchange(other.finished_, true)) {}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::update(double done, std::string_view stage, Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (finished_) return;
  done_ = done;
  stage_ = stage;
  if (out_ == nullptr) return;
  if (drawings_ > 0 && now - last_drawn_ < kMinInterval) return;
  drawLocked(now);
}

void ProgressBar::tick() {
  if (out_ == nullptr || ticker_.joinable()) return;
  ticker_ = std::jthread([this](std::stop_token stop) {
    std::unique_lock lock(mutex_);
    while (!stop.stop_requested() && !finished_) {
      const Clock::time_point now = Clock::now();
      if (drawings_ == 0 || now - last_drawn_ >= kMinInterval) drawLocked(now);
      wake_.wait_until(lock, stop, last_drawn_ + kMinInterval, [] { return false; });
    }
  });
}

void ProgressBar::finish(Clock::time_point now) {
  if (ticker_.joinable()) {
    ticker_.request_stop();
    ticker_.join();
  }
  const std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (out_ == nullptr) return;
  drawLocked(now);
  *out_ << "\n" << std::flush;
}

int ProgressBar::drawings() const {
  const std::lock_guard lock(mutex_);
  return drawings_;
}

void ProgressBar::drawLocked(Clock::time_point now) {
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  // Back to the line's start, the line, then erase what a longer line before left.
  *out_ << "\r" << formatProgressLine(label_, done_, total_, unit_, stage_, elapsed_s) << "\x1b[K"
        << std::flush;
  last_drawn_ = now;
  ++drawings_;
}

}  // namespace dextwin::cli
