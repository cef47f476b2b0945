#pragma once
// Shared by the end-to-end tests: `ddem ARGS` run as a process (exit code, stdout, stderr), a
// scratch folder per test process, a file's text and a text's lines.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ddem::test {

/// A command's outcome: its exit code (-1 if it did not exit) and what it printed.
struct Command {
  int code = -1;
  std::string out, err;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// The lines of a text, empty ones included.
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

/// temp/ddem-test-TAG-PID, created: one per test process, so parallel test processes do not meet.
inline std::filesystem::path scratch(const std::string& tag) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("ddem-test-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

/// `ddem ARGS` (the build's binary), its stdout and stderr kept in `dir`.
inline Command ddem(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = std::string(DDEM_BINARY) + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return {status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
}

}  // namespace ddem::test
