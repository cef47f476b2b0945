#pragma once
// Progress of a long run on stderr: a bar redrawn in place on a terminal, plain lines (at most
// one every few seconds, and the last) when stderr is a file or a pipe; and the lines of a
// computation that reports them (ProgressLine).
#include <string>

#include "core/progress_line.hpp"
#include "study/runner.hpp"

namespace ddem {

class ProgressPrinter {
 public:
  /// `what` prefixes every line ("ddem study"). quiet: print nothing.
  ProgressPrinter(std::string what, bool quiet);
  ~ProgressPrinter();  ///< ends a bar's line
  void operator()(const Progress& p);

 private:
  std::string what_;
  bool quiet_ = false, terminal_ = false, drawn_ = false;
  double last_plain_ = -1e300;
};

/// Lines on stderr as "WHAT: line", once 2 s have passed since this call: a short computation
/// (or one that ends in an input error) stays silent.
ProgressLine late_progress(std::string what);

/// "1:02:03" / "4:05" / "6 s".
std::string format_duration(double seconds);

}  // namespace ddem
