#pragma once
// Error types shared by all stages. The CLI maps each to a documented exit code:
//   InputError -> 2 (invalid input), NumericalError -> 3 (numerical failure).
#include <stdexcept>
#include <utility>
#include <string>
#include <vector>

namespace ddem {

/// One problem with an input: where it is, the value found there and the rule that value
/// breaks. Every layer raises these; none formats a message line itself. A layer that knows only
/// its own parameters gives `where` relative to them ("rmin", "box/lx"); the layer above places
/// it (InputError::within) and io names the file (InputError::in_file), so the line a user reads
/// is "FILE: /json/pointer = value: rule".
struct Problem {
  Problem() = default;
  Problem(std::string where_, std::string value_, std::string rule_, std::string file_ = "")
      : where(std::move(where_)), value(std::move(value_)), rule(std::move(rule_)), file(std::move(file_)) {}

  std::string where;  ///< JSON pointer ("/time/dt"), relative path ("rmin"), a text position
                      ///< ("12:5", "line 3" of a file that is not JSON) or "" (the whole input)
  std::string value;  ///< the value found there, as text ("" when no single value is at fault)
  std::string rule;   ///< what must hold, or what is wrong
  std::string file;   ///< the input file, set by io ("" for inputs that are no file)

  /// "file: where = value: rule" (parts that are empty left out; a text position joins the file
  /// name as "file:12:5"), on one line whatever the parts hold: control characters (a key or
  /// file name with a newline, say) are shown escaped, as \n, \r, \t or \u00XX, and bytes
  /// that are not part of a UTF-8 character (a file name's, or a syntax error's last read) as
  /// \xNN, so that the line is valid UTF-8.
  std::string line() const;
};

/// A problem with a whole file (cannot open it, too large, ...).
inline Problem file_problem(std::string file, std::string rule) {
  return {"", "", std::move(rule), std::move(file)};
}

/// Invalid input: one or more problems, all that a stage found before it stopped.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Problem> problems);
  explicit InputError(Problem problem) : InputError(std::vector<Problem>{std::move(problem)}) {}
  const std::vector<Problem>& problems() const { return problems_; }
  /// One line per problem (Problem::line).
  std::vector<std::string> lines() const;

  /// The same problems placed under `prefix`, a pointer or a relative path: relative `where`s are
  /// appended to it ("rmin" under "/sample/random" is "/sample/random/rmin"), empty ones become
  /// it, absolute pointers and text positions stay as they are.
  InputError within(const std::string& prefix) const;
  /// The same problems with `file` as the file of those that name none.
  InputError in_file(const std::string& file) const;

 private:
  std::vector<Problem> problems_;
};

/// Throws InputError(problems) when there are any.
void throw_if_any(std::vector<Problem> problems);

/// The problems' lines joined by `separator` (for a reason recorded in a table or journal).
std::string joined_lines(const InputError& e, const std::string& separator = "; ");

/// The computation failed although the input was valid (blow-up, singular system, ...).
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ddem
