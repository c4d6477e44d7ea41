#include "progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <memory>

namespace uavsec::cli {
namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

__attribute__((format(printf, 1, 2))) std::string Printf(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

}  // namespace

ProgressReporter::ProgressReporter(std::FILE* out, bool live, double interval_s, Clock clock,
                                   int columns)
    : out_(out),
      live_(live),
      interval_s_(interval_s),
      clock_(clock ? std::move(clock) : Clock(SteadySeconds)),
      columns_(columns),
      start_s_(clock_()),
      last_s_(start_s_) {}

ProgressReporter ProgressReporter::ForStderr(double interval_s) {
  const bool live = StderrIsTerminal();
  winsize size{};
  const int columns = live && ::ioctl(2, TIOCGWINSZ, &size) == 0 ? size.ws_col : 0;
  return ProgressReporter(stderr, live, interval_s, nullptr, columns);
}

ProgressReporter::~ProgressReporter() { Finish(); }

double ProgressReporter::ElapsedS() const { return clock_() - start_s_; }

void ProgressReporter::Update(const std::function<std::string(double elapsed_s)>& make_line) {
  const std::lock_guard<std::mutex> guard(mutex_);
  const double now = clock_();
  // A terminal shows the first state at once; a log waits a whole interval, so that a short run
  // logs nothing.
  const bool first_live = live_ && last_line_.empty();
  if (!first_live && now - last_s_ < (live_ ? kLiveRedrawS : interval_s_)) return;
  const std::string line = make_line(now - start_s_);
  if (line == last_line_) return;
  last_s_ = now;
  last_line_ = line;
  if (live_) {
    // Back to the line's start, the text, then erase what a longer earlier line left.
    const size_t room = columns_ > 1 ? static_cast<size_t>(columns_ - 1) : line.size();
    std::fprintf(out_, "\r%s\033[K", line.substr(0, room).c_str());
    drawn_ = true;
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
}

void ProgressReporter::Finish() {
  const std::lock_guard<std::mutex> guard(mutex_);
  if (!drawn_) return;
  std::fprintf(out_, "\n");
  std::fflush(out_);
  drawn_ = false;
}

bool StderrIsTerminal() { return ::isatty(2) != 0; }

std::string DurationText(double s) {
  if (s < 10) return Printf("%.1f s", s);
  if (s < 120) return Printf("%.0f s", s);
  if (s < 7200) return Printf("%.1f min", s / 60);
  return Printf("%.1f h", s / 3600);
}

std::string EvaluationProgressLine(const EvaluationProgress& p, double elapsed_s) {
  const double drawn = static_cast<double>(p.samples_drawn);
  const double rate = elapsed_s > 0 ? drawn / elapsed_s : 0.0;
  const std::string eta =
      rate > 0 ? DurationText(static_cast<double>(p.samples_left_max) / rate) : "unknown";
  const std::string timing =
      Printf(", %.3g samples/s, %s, ETA %s%s", rate, DurationText(elapsed_s).c_str(),
             p.precision_target ? "at most " : "", eta.c_str());
  if (p.precision_target) {
    return Printf("evaluate: %d/%d slots at target, %.3g samples drawn", p.slots_done,
                  p.slots_total, drawn) +
           timing;
  }
  const double planned = drawn + static_cast<double>(p.samples_left_max);
  return Printf("evaluate: %lld/%lld samples per slot in %d slots (%.0f%%)",
                static_cast<long long>(p.samples_per_slot_done),
                static_cast<long long>(p.samples_per_slot_target), p.slots_total,
                planned > 0 ? 100.0 * drawn / planned : 100.0) +
         timing;
}

std::function<void(const EvaluationProgress&)> EvaluationProgressCallback(
    ProgressReporter* reporter) {
  return [reporter](const EvaluationProgress& p) {
    reporter->Update([&](double elapsed_s) { return EvaluationProgressLine(p, elapsed_s); });
  };
}

std::string PlanProgressLine(const PlannerProgress& p, double best_ee_bits_per_j,
                             double elapsed_s) {
  return Printf("plan: start %s, BCD iteration %d, EE %.2f bit/J, best so far %.2f bit/J, %s",
                p.start.c_str(), p.iteration, p.ee_bits_per_j, best_ee_bits_per_j,
                DurationText(elapsed_s).c_str());
}

std::function<void(const PlannerProgress&)> PlanProgressCallback(ProgressReporter* reporter) {
  // The best EE is tracked over every call, shown or not.
  struct State {
    std::mutex mutex;
    double best_ee_bits_per_j = 0.0;
  };
  auto state = std::make_shared<State>();
  return [reporter, state](const PlannerProgress& p) {
    const std::lock_guard<std::mutex> guard(state->mutex);
    state->best_ee_bits_per_j = std::max(state->best_ee_bits_per_j, p.ee_bits_per_j);
    reporter->Update([&](double elapsed_s) {
      return PlanProgressLine(p, state->best_ee_bits_per_j, elapsed_s);
    });
  };
}

}  // namespace uavsec::cli
