// The progress bar without a terminal: the line it draws (bar, percentage, count, time spent and
// left, stage), at most one drawing per 100 ms however often it is updated, nothing at all on no
// stream, and one final line ended by a newline.
#include "progress_bar.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <thread>

namespace dextwin::cli {
namespace {

using namespace std::chrono_literals;
using Clock = ProgressBar::Clock;

TEST(CliProgressBar, LineShowsBarPercentCountTimesAndStage) {
  EXPECT_EQ(formatProgressLine("replay", 400, 800, "batches", "", 2.0, 20),
            "replay [##########----------]  50% 400/800 batches, 2.0 s, 2.0 s left");
  EXPECT_EQ(formatProgressLine("simulate", 1, 4, "", "cutting", 0.5, 8),
            "simulate [##------]  25% 1/4, 0.5 s, 1.5 s left: cutting");
  // Nothing done yet: no time left to say; everything done: none left.
  EXPECT_EQ(formatProgressLine("record", 0, 10, "batches", "", 0.0, 4),
            "record [----]   0% 0/10 batches, 0.0 s");
  EXPECT_EQ(formatProgressLine("record", 10, 10, "batches", "", 75.0, 4),
            "record [####] 100% 10/10 batches, 1 min 15 s");
  // Out of range is clamped, never a bar longer than its width.
  EXPECT_EQ(formatProgressLine("x", 12, 10, "", "", 1.0, 4), "x [####] 100% 10/10, 1.0 s");
  EXPECT_EQ(formatProgressLine("x", -3, 10, "", "", 1.0, 4), "x [----]   0% 0/10, 1.0 s");
}

TEST(CliProgressBar, DrawsAtMostTenTimesASecondWhateverTheUpdates) {
  std::ostringstream out;
  const Clock::time_point t0 = Clock::now();
  ProgressBar bar(&out, "replay", 10000, "batches", t0);
  // 10 000 updates over one second (one every 100 us).
  for (int i = 1; i <= 10000; ++i) bar.update(i, "", t0 + std::chrono::microseconds(100 * i));
  EXPECT_GE(bar.drawings(), 9);
  EXPECT_LE(bar.drawings(), 10);
  const int before_finish = bar.drawings();
  bar.finish(t0 + 1s);
  EXPECT_EQ(bar.drawings(), before_finish + 1);  // the last state, drawn whatever the time
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), bar.drawings());
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  // The final line is the whole run's.
  EXPECT_NE(text.rfind("\rreplay [########################] 100% 10000/10000 batches, 1.0 s"),
            std::string::npos)
      << text;
  // finish() is once: neither a second call nor an update draws again.
  bar.finish(t0 + 2s);
  bar.update(5, "", t0 + 3s);
  EXPECT_EQ(out.str(), text);
}

TEST(CliProgressBar, AnUpdateWithinTheIntervalIsShownByTheNextDrawing) {
  std::ostringstream out;
  const Clock::time_point t0 = Clock::now();
  ProgressBar bar(&out, "simulate", 4, "", t0);
  bar.update(0, "loading the scene", t0);
  bar.update(1, "cutting", t0 + 5ms);  // too soon: not drawn
  EXPECT_EQ(bar.drawings(), 1);
  EXPECT_EQ(out.str().find("cutting"), std::string::npos);
  bar.update(1, "cutting", t0 + 200ms);
  EXPECT_EQ(bar.drawings(), 2);
  EXPECT_NE(out.str().find("1/4, 0.2 s, 0.6 s left: cutting"), std::string::npos) << out.str();
}

TEST(CliProgressBar, WithoutAStreamNothingIsDrawn) {
  const Clock::time_point t0 = Clock::now();
  ProgressBar bar(nullptr, "replay", 10, "batches", t0);
  EXPECT_FALSE(bar.enabled());
  for (int i = 0; i <= 10; ++i) bar.update(i, "", t0 + i * 1s);
  bar.tick();
  bar.finish(t0 + 11s);
  EXPECT_EQ(bar.drawings(), 0);
}

TEST(CliProgressBar, TickingRedrawsTheNewestStageWithoutUpdates) {
  std::ostringstream out;
  const Clock::time_point start = Clock::now();
  {
    ProgressBar bar(&out, "simulate", 3, "", start);
    bar.update(0, "loading the scene");
    bar.tick();
    bar.update(1, "cutting");  // within 100 ms of the first drawing: the ticker shows it
    const auto deadline = Clock::now() + 10s;
    while (out.str().find("cutting") == std::string::npos && Clock::now() < deadline) {
      std::this_thread::sleep_for(10ms);
    }
    EXPECT_NE(out.str().find("1/3"), std::string::npos) << out.str();
    std::this_thread::sleep_for(350ms);
    // Redrawn as the time passes, a drawing per 100 ms at most, whoever draws.
    const double elapsed_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    EXPECT_GE(bar.drawings(), 3);
    EXPECT_LE(bar.drawings(), 1 + static_cast<int>(elapsed_ms / 100));
  }  // the destructor stops the ticker and ends the line
  EXPECT_EQ(out.str().back(), '\n');
}

}  // namespace
}  // namespace dextwin::cli
