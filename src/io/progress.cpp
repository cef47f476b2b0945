#include "io/progress.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace ddem {

ProgressLine late_progress(std::string what) {
  return [what = std::move(what), start = std::chrono::steady_clock::now()](const std::string& line) {
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(2))
      std::fprintf(stderr, "%s: %s\n", what.c_str(), line.c_str());
  };
}

std::string format_duration(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t < 60)
    std::snprintf(buf, sizeof buf, "%ld s", t);
  else if (t < 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

ProgressPrinter::ProgressPrinter(std::string what, bool quiet)
    : what_(std::move(what)), quiet_(quiet), terminal_(::isatty(STDERR_FILENO) == 1) {}

ProgressPrinter::~ProgressPrinter() {
  if (drawn_) std::fprintf(stderr, "\n");
}

void ProgressPrinter::operator()(const Progress& p) {
  if (quiet_) return;
  const bool last = p.done == p.total;
  const std::string eta = last ? "done" : p.done ? "ETA " + format_duration(p.eta) : "ETA unknown";
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = p.total ? static_cast<int>(kWidth * p.done / p.total) : kWidth;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%s [%s] %zu/%zu, %zu failed, %s elapsed, %s   ", what_.c_str(),
                 bar.c_str(), p.done, p.total, p.failed, format_duration(p.elapsed).c_str(),
                 eta.c_str());
    std::fflush(stderr);
    drawn_ = true;
    return;
  }
  if (!last && p.elapsed - last_plain_ < 5) return;
  last_plain_ = p.elapsed;
  std::fprintf(stderr, "%s: %zu/%zu points, %zu failed, %s elapsed, %s\n", what_.c_str(), p.done,
               p.total, p.failed, format_duration(p.elapsed).c_str(), eta.c_str());
}

}  // namespace ddem
