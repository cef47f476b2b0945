#pragma once
// Where a long computation stands, one line at a time ("FIRE iteration 12000: ..."); empty:
// silent. The caller decides where the lines go and when: ddem's commands print them on stderr
// once the command has run 2 s (late_progress, io/progress.hpp), so a short run stays silent.
#include <functional>
#include <string>

namespace ddem {

using ProgressLine = std::function<void(const std::string&)>;

}  // namespace ddem
