#include "core/error.hpp"

#include <cctype>

namespace ddem {
namespace {
std::string one_line(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      static const char hex[] = "0123456789abcdef";
      out += "\\u00";
      out += hex[u >> 4];
      out += hex[u & 15];
    }
  }
  return out;
}

// A position in a text file ("12:5", "3"): joined to the file name without a space.
bool is_text_position(const std::string& where) {
  return !where.empty() && std::isdigit(static_cast<unsigned char>(where[0]));
}

std::string join_lines(const std::vector<std::string>& lines, const std::string& separator) {
  std::string out;
  for (const auto& l : lines) {
    if (!out.empty()) out += separator;
    out += l;
  }
  return out;
}

std::vector<std::string> lines_of(const std::vector<Problem>& problems) {
  std::vector<std::string> out;
  out.reserve(problems.size());
  for (const auto& p : problems) out.push_back(p.line());
  return out;
}
}  // namespace

std::string Problem::line() const {
  std::string out = file;
  if (is_text_position(where)) {
    out += (out.empty() ? "" : ":") + where;
  } else if (!where.empty()) {
    out += (out.empty() ? "" : ": ") + where;
  }
  if (!value.empty()) out += (out.empty() ? "" : where.empty() ? ": " : " = ") + value;
  if (!rule.empty()) out += (out.empty() ? "" : ": ") + rule;
  return one_line(out);
}

InputError::InputError(std::vector<Problem> problems)
    : std::runtime_error(join_lines(lines_of(problems), "\n")), problems_(std::move(problems)) {}

std::vector<std::string> InputError::lines() const { return lines_of(problems_); }

InputError InputError::within(const std::string& prefix) const {
  std::vector<Problem> out = problems_;
  for (auto& p : out) {
    if (p.where.empty())
      p.where = prefix;
    else if (p.where[0] != '/' && !is_text_position(p.where))
      p.where = prefix + "/" + p.where;
  }
  return InputError(std::move(out));
}

InputError InputError::in_file(const std::string& file) const {
  std::vector<Problem> out = problems_;
  for (auto& p : out)
    if (p.file.empty()) p.file = file;
  return InputError(std::move(out));
}

void throw_if_any(std::vector<Problem> problems) {
  if (!problems.empty()) throw InputError(std::move(problems));
}

std::string joined_lines(const InputError& e, const std::string& separator) {
  return join_lines(e.lines(), separator);
}

}  // namespace ddem
