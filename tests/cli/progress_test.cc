// The progress reporter of the commands (apps/progress.cc), in process with a fake clock: when it
// prints, what it prints and that it never repeats a line.
#include "progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace uavsec::cli {
namespace {

// A FILE* whose contents the test reads back.
class Capture {
 public:
  Capture() : file_(std::tmpfile()) {}
  ~Capture() { std::fclose(file_); }
  std::FILE* file() { return file_; }
  std::string Text() {
    std::fflush(file_);
    std::rewind(file_);
    std::string text;
    for (int c; (c = std::fgetc(file_)) != EOF;) text += static_cast<char>(c);
    return text;
  }

 private:
  std::FILE* file_;
};

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(ProgressReporter, LogModePrintsOneLinePerIntervalAndNoRepeats) {
  Capture out;
  double now = 100.0;
  ProgressReporter r(out.file(), /*live=*/false, 10.0, [&] { return now; });
  int calls = 0;
  // Updates every 0.5 s for 35 s, the text changing every second: due at 10, 20 and 30 s.
  for (int k = 0; k <= 70; ++k) {
    now = 100.0 + 0.5 * k;
    r.Update([&](double elapsed) {
      ++calls;
      return "t " + std::to_string(static_cast<int>(elapsed));
    });
  }
  r.Finish();
  EXPECT_EQ(Lines(out.Text()), (std::vector<std::string>{"t 10", "t 20", "t 30"}));
  EXPECT_EQ(calls, 3);  // the line is made only when due
  EXPECT_EQ(out.Text().find('\r'), std::string::npos);
}

TEST(ProgressReporter, LogModeNeverPrintsTheSameLineTwice) {
  Capture out;
  double now = 0.0;
  ProgressReporter r(out.file(), false, 0.0, [&] { return now; });
  // With no interval every update is due, but a state that did not change is not printed again.
  for (const char* line : {"a", "a", "b", "b", "b", "a", "c", "c"}) {
    now += 1.0;
    r.Update([&](double) { return std::string(line); });
  }
  EXPECT_EQ(Lines(out.Text()), (std::vector<std::string>{"a", "b", "a", "c"}));
}

TEST(ProgressReporter, LiveModeRedrawsOneLineAndEndsIt) {
  Capture out;
  double now = 0.0;
  ProgressReporter r(out.file(), /*live=*/true, 10.0, [&] { return now; });
  r.Update([](double) { return std::string("first"); });  // at once
  now = kLiveRedrawS / 2;
  r.Update([](double) { return std::string("too soon"); });
  now = 2 * kLiveRedrawS;
  r.Update([](double) { return std::string("second"); });
  EXPECT_EQ(out.Text(), "\rfirst\033[K\rsecond\033[K");
  r.Finish();
  r.Finish();  // a second Finish adds nothing
  EXPECT_EQ(out.Text(), "\rfirst\033[K\rsecond\033[K\n");
}

// A live line longer than the terminal would wrap, and "\r" would then redraw only its last row.
TEST(ProgressReporter, LiveLinesAreCutToTheTerminalWidth) {
  Capture out;
  ProgressReporter r(
      out.file(), true, 10.0, [] { return 0.0; }, /*columns=*/8);
  r.Update([](double) { return std::string("0123456789"); });
  EXPECT_EQ(out.Text(), "\r0123456\033[K");
}

TEST(ProgressReporter, NothingDrawnNothingEnded) {
  Capture out;
  {
    ProgressReporter r(out.file(), true, 10.0, [] { return 0.0; });
  }
  EXPECT_EQ(out.Text(), "");
}

TEST(ProgressLines, EvaluationFixedCountHasSlotsRateAndEta) {
  EvaluationProgress p;
  p.slots_total = 100;
  p.samples_per_slot_done = 250'000;
  p.samples_per_slot_target = 1'000'000;
  p.samples_drawn = 100 * 250'000;
  p.samples_left_max = 100 * 750'000;
  // 2.5e7 samples in 5 s: 5e6 samples/s; 7.5e7 left: 15 s.
  EXPECT_EQ(EvaluationProgressLine(p, 5.0),
            "evaluate: 250000/1000000 samples per slot in 100 slots (25%), 5e+06 samples/s, 5.0 "
            "s, ETA 15 s");
}

TEST(ProgressLines, EvaluationPrecisionTargetHasSlotsAtTargetAndAnUpperBound) {
  EvaluationProgress p;
  p.precision_target = true;
  p.slots_done = 37;
  p.slots_total = 120;
  p.samples_drawn = 12'000'000;
  p.samples_left_max = 1'440'000'000;
  // 1.2e7 in 4 s: 3e6/s; at most 1.44e9 left: 480 s = 8 min.
  EXPECT_EQ(EvaluationProgressLine(p, 4.0),
            "evaluate: 37/120 slots at target, 1.2e+07 samples drawn, 3e+06 samples/s, 4.0 s, ETA "
            "at most 8.0 min");
}

TEST(ProgressLines, PlanHasStartIterationAndBestEe) {
  EXPECT_EQ(PlanProgressLine({"straight-line", 7, 1234.5, 0.0}, 2345.25, 3.0),
            "plan: start straight-line, BCD iteration 7, EE 1234.50 bit/J, best so far 2345.25 "
            "bit/J, 3.0 s");
}

// The best EE is over every report, also those not shown.
TEST(ProgressLines, PlanCallbackTracksTheBestOfEveryStart) {
  Capture out;
  double now = 0.0;
  ProgressReporter r(out.file(), false, 10.0, [&] { return now; });
  const auto callback = PlanProgressCallback(&r);
  callback({"a", 1, 500.0, 0.0});  // not shown: before the first interval
  now = 10.0;
  callback({"b", 1, 200.0, 0.0});
  EXPECT_EQ(Lines(out.Text()), (std::vector<std::string>{
                                   "plan: start b, BCD iteration 1, EE 200.00 bit/J, best so far "
                                   "500.00 bit/J, 10 s"}));
}

TEST(ProgressLines, Durations) {
  EXPECT_EQ(DurationText(0.44), "0.4 s");
  EXPECT_EQ(DurationText(10), "10 s");
  EXPECT_EQ(DurationText(119), "119 s");
  EXPECT_EQ(DurationText(150), "2.5 min");
  EXPECT_EQ(DurationText(3 * 3600), "3.0 h");
}

}  // namespace
}  // namespace uavsec::cli
