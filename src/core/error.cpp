#include "core/error.hpp"

#include <cctype>

namespace ddem {
namespace {
// Length of the well-formed multi-byte UTF-8 sequence at text[k] (RFC 3629: no overlong forms,
// no surrogates, nothing above U+10FFFF); 0 if the byte there does not start one.
std::size_t utf8_length(const std::string& text, std::size_t k) {
  const auto at = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char b = at(k);
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xbf;  // the range of the second byte
  if (b >= 0xc2 && b <= 0xdf) {
    n = 2;
  } else if (b >= 0xe0 && b <= 0xef) {
    n = 3;
    if (b == 0xe0) lo = 0xa0;  // overlong
    if (b == 0xed) hi = 0x9f;  // surrogates
  } else if (b >= 0xf0 && b <= 0xf4) {
    n = 4;
    if (b == 0xf0) lo = 0x90;  // overlong
    if (b == 0xf4) hi = 0x8f;  // above U+10FFFF
  } else {
    return 0;
  }
  if (k + n > text.size() || at(k + 1) < lo || at(k + 1) > hi) return 0;
  for (std::size_t i = 2; i < n; ++i)
    if (at(k + i) < 0x80 || at(k + i) > 0xbf) return 0;
  return n;
}

std::string one_line(const std::string& text) {
  static const char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (std::size_t k = 0; k < text.size();) {
    const char c = text[k];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) {  // a UTF-8 character as it is; a byte outside one as \xNN
      const std::size_t n = utf8_length(text, k);
      if (n > 0) {
        out.append(text, k, n);
        k += n;
      } else {
        out += "\\x";
        out += hex[u >> 4];
        out += hex[u & 15];
        ++k;
      }
      continue;
    }
    ++k;
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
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
