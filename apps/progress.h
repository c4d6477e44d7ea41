#ifndef UAVSEC_APPS_PROGRESS_H_
#define UAVSEC_APPS_PROGRESS_H_

// Progress of the long commands (evaluate, plan, campaign run) on stderr. The library reports
// counts through callbacks and never writes; this turns them into lines. Progress only reads
// what it is given, so results are the same with or without it.

#include <cstdio>
#include <functional>
#include <mutex>
#include <string>

#include "uavsec/options.h"
#include "uavsec/plan/planner.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec::cli {

struct ProgressOptions {
  bool quiet = false;  // no progress and no summary on stderr (errors and some warnings remain)
  // Seconds between progress lines when stderr is not a terminal (a log file, a Slurm output).
  double interval_s = 10.0;
};

inline constexpr OptionTable<ProgressOptions, 2> kProgressKeys{{
    {.name = "quiet",
     .flag = "quiet,q",
     .member = &ProgressOptions::quiet,
     .help = "no progress or summary on stderr"},
    {.name = "interval_s",
     .flag = "progress-interval",
     .member = &ProgressOptions::interval_s,
     .range = {0, 86400},
     .unit = "s",
     .help = "least time between progress lines when stderr is not a terminal"},
}};

// Least time between two redraws of the live line: fast enough to look live, slow enough that
// drawing never costs anything measurable.
inline constexpr double kLiveRedrawS = 0.1;

// One progress line, redrawn in place (carriage return) on a terminal, at once and then at most
// every kLiveRedrawS; otherwise a new line when interval_s has passed since the last one (or the
// start), never the same text twice. Thread-safe.
class ProgressReporter {
 public:
  using Clock = std::function<double()>;  // seconds from any fixed origin, non-decreasing
  // `clock` defaults to the steady clock; tests pass a fake one. A live line is cut to
  // `columns` - 1 characters (0 = not cut), so that it never wraps: "\r" returns to the start
  // of the terminal's last row only.
  ProgressReporter(std::FILE* out, bool live, double interval_s, Clock clock = nullptr,
                   int columns = 0);
  // For a command: live when stderr is a terminal, cut to its width.
  static ProgressReporter ForStderr(double interval_s);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  // Seconds since construction.
  double ElapsedS() const;
  // Shows `line` if one is due; `make_line` is called only then (with the elapsed seconds).
  void Update(const std::function<std::string(double elapsed_s)>& make_line);
  // Ends the live line, so that what follows starts on a line of its own.
  void Finish();

 private:
  std::FILE* out_;
  bool live_;
  double interval_s_;
  Clock clock_;
  int columns_;
  double start_s_;
  double last_s_;  // when the last line was shown (start_s_ before the first)
  std::string last_line_;
  bool drawn_ = false;  // the live line holds text not yet ended by a newline
  std::mutex mutex_;
};

// Whether stderr is a terminal (progress is then drawn live).
bool StderrIsTerminal();

// "4.2 s", "42 s", "3.5 min", "1.2 h".
std::string DurationText(double s);

// The evaluation's line: samples drawn of those planned (per slot for a fixed count; slots at
// their target for --rel-stderr), samples/s and the ETA (an upper bound for --rel-stderr: the
// remaining slots could stop early).
std::string EvaluationProgressLine(const EvaluationProgress& p, double elapsed_s);

// The planner's line: the start just iterated, its BCD iteration and EE, and the best EE of any
// start so far (`best_ee_bits_per_j`: starts run in parallel and each reports its own).
std::string PlanProgressLine(const PlannerProgress& p, double best_ee_bits_per_j, double elapsed_s);

// The commands' progress callbacks, drawing on `reporter` (which must outlive them).
std::function<void(const EvaluationProgress&)> EvaluationProgressCallback(
    ProgressReporter* reporter);
std::function<void(const PlannerProgress&)> PlanProgressCallback(ProgressReporter* reporter);

}  // namespace uavsec::cli

#endif  // UAVSEC_APPS_PROGRESS_H_
