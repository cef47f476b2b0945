#pragma once
// Error types shared by all stages. The CLI maps each to a documented exit code:
//   InputError -> 2 (invalid input), NumericalError -> 3 (numerical failure).
#include <stdexcept>
#include <string>
#include <vector>

namespace ddem {

/// Invalid input. Holds one line per problem: "file: /json/path = value: rule". Each problem is
/// kept to one line whatever the input holds: control characters in it (a key or file name with
/// a newline, say) are shown escaped, as \n, \r, \t or \u00XX.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<std::string> problems);
  explicit InputError(const std::string& problem) : InputError(std::vector<std::string>{problem}) {}
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// The computation failed although the input was valid (blow-up, singular system, ...).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ddem
