#include "io/json_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <utility>

#include <sys/stat.h>

#include "core/error.hpp"
#include "io/json_schema.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"

namespace ddem {

// --- reading ---------------------------------------------------------------------------------

void require_regular_file(const std::string& path, const std::string& expected) {
  // stat before open: opening a FIFO would block until someone writes to it.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(file_problem(path, std::string("cannot open: ") + std::strerror(errno)));
  if (!S_ISREG(st.st_mode))
    throw InputError(file_problem(path, "not a regular file (a folder, device or pipe); give " + expected));
}

InputError at_reference(const InputError& e, const std::string& file, const std::string& pointer,
                        const nlohmann::json& given, const std::string& path) {
  std::vector<Problem> placed;
  for (const Problem& p : e.problems())
    placed.push_back(p.file == path && p.where.empty()
                         ? Problem{pointer, display_value(given), path + ": " + p.rule, file}
                         : p);
  return InputError(placed);
}

// std::fopen/std::fread rather than iostreams: POSIX guarantees errno for them, so the message
// can say *why* ("No such file or directory", "Permission denied", "Is a directory").
// Only regular files are read (a FIFO, a device or /dev/zero would be read without bound), and
// at most kMaxInputBytes of them.
std::string read_input_text(const std::string& path, const std::string& expected) {
  require_regular_file(path, expected);
  struct stat st {};
  errno = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) throw InputError(file_problem(path, std::string("cannot open: ") + std::strerror(errno)));
  if (::fstat(::fileno(file.get()), &st) != 0)
    throw InputError(file_problem(path, std::string("cannot open: ") + std::strerror(errno)));
  if (!S_ISREG(st.st_mode))
    throw InputError(file_problem(path, "not a regular file (a folder, device or pipe); give " + expected));
  if (static_cast<std::uint64_t>(st.st_size) > kMaxInputBytes)
    throw InputError(Problem{"", std::to_string(st.st_size) + " bytes",
                             "larger than the limit of " + std::to_string(kMaxInputBytes) + " bytes for an input file",
                             path});
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buffer, 1, sizeof buffer, file.get());
    text.append(buffer, n);
    if (text.size() > kMaxInputBytes)
      throw InputError(file_problem(path, "larger than the limit of " + std::to_string(kMaxInputBytes) +
                                            " bytes for an input file"));
    if (n < sizeof buffer) break;
  }
  if (std::ferror(file.get())) {
    const int err = errno;
    throw InputError(file_problem(path, std::string("cannot read: ") + std::strerror(err != 0 ? err : EIO)));
  }
  return text;
}

namespace {

using nlohmann::json;

// A SAX consumer that builds nothing and remembers where parsing stopped. The DOM parser
// reports the byte offset of syntax errors but not of number overflows (out_of_range.406);
// the SAX interface reports both, so a failed parse is re-run through this to locate it.
class ErrorLocator : public nlohmann::json_sax<json> {
 public:
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const json::exception& ex) override {
    // `position` counts the characters read, the offending one included. A syntax error is at
    // the last one; an overflowing number (406) has been read whole, so point to its start.
    constexpr int kNumberOverflow = 406;
    failed_ = true;
    if (ex.id == kNumberOverflow && position >= last_token.size()) {
      offset_ = position - last_token.size();
    } else {
      offset_ = position == 0 ? 0 : position - 1;
    }
    message_ = ex.what();
    return false;
  }

  bool failed() const { return failed_; }
  /// 0-based byte offset of the error.
  std::size_t offset() const { return offset_; }
  const std::string& message() const { return message_; }

 private:
  bool failed_ = false;
  std::size_t offset_ = 0;
  std::string message_;
};

// Duplicate keys: JSON leaves open which one holds (nlohmann keeps the last, silently), so an
// input that says two things at one place is refused at the key's pointer. The parser callback
// sees every event once; a frame per open object (its keys so far) or array (the index of the
// element being read) gives the pointer.
class DuplicateKeys {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames_.push_back({false, 0, {}, {}});
        break;
      case json::parse_event_t::array_start:
        frames_.push_back({true, 0, {}, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        element_read();
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.key = parsed.get_ref<const std::string&>();
        if (!f.keys.insert(f.key).second) found_.push_back(pointer());
        break;
      }
      case json::parse_event_t::value:
        element_read();
        break;
    }
    return true;
  }
  /// Pointers of the second and later occurrences of a key, in document order.
  const std::vector<std::string>& found() const { return found_; }

 private:
  struct Frame {
    bool array;
    std::size_t index;           // array: the element being read
    std::set<std::string> keys;  // object: the keys so far
    std::string key;             // object: the key being read
  };
  void element_read() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
  std::string pointer() const {
    std::string out;
    for (const Frame& f : frames_) out += "/" + (f.array ? std::to_string(f.index) : escape_token(f.key));
    return out;
  }
  std::vector<Frame> frames_;
  std::vector<std::string> found_;
};

bool is_utf8_continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// 1-based line and column (in characters) of the byte at `offset` (== text.size() means the end).
std::pair<std::size_t, std::size_t> line_column(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  std::size_t column = 1;
  for (std::size_t i = line_start; i < offset; ++i) {
    if (!is_utf8_continuation(text[i])) ++column;
  }
  return {line, column};
}

// nlohmann's what() is "[json.exception.parse_error.101] parse error at line 3, column 3: syntax
// error while parsing object key - unexpected '}'; expected string literal". Keep only the part
// a user acts on ("unexpected '}'; expected string literal"), with a long "last read" cut short.
std::string short_reason(std::string message) {
  if (message.rfind("[json.exception.", 0) == 0) {
    const auto close = message.find("] ");
    if (close != std::string::npos) message.erase(0, close + 2);
  }
  if (message.rfind("parse error", 0) == 0) {
    const auto colon = message.find(": ");
    if (colon != std::string::npos) message.erase(0, colon + 2);
  }
  if (message.rfind("syntax error while parsing", 0) == 0) {
    const auto dash = message.find(" - ");
    if (dash != std::string::npos) message.erase(0, dash + 3);
  }
  const std::string kLastRead = "last read: '";
  const auto start = message.find(kLastRead);
  if (start != std::string::npos) {
    const auto from = start + kLastRead.size();
    const auto to = message.find('\'', from);
    constexpr std::size_t kMaxToken = 30;
    if (to != std::string::npos && to - from > kMaxToken) {
      std::size_t cut = from + kMaxToken;
      while (cut > from && is_utf8_continuation(message[cut])) --cut;
      message.replace(cut, to - cut, "...");
    }
  }
  return message;
}

// --- display ---------------------------------------------------------------------------------

std::string format_number(const json& v) {
  if (v.is_number_unsigned()) return std::to_string(v.get<json::number_unsigned_t>());
  if (v.is_number_integer()) return std::to_string(v.get<json::number_integer_t>());
  const double x = v.get<double>();
  if (!std::isfinite(x)) return std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  // "%g" writes exponents as e+09 / e-05; people write 1e9 / 1e-5.
  std::string s = buf;
  const auto e = s.find('e');
  if (e != std::string::npos) {
    std::string mantissa = s.substr(0, e), exponent = s.substr(e + 1);
    std::string sign;
    if (exponent[0] == '+' || exponent[0] == '-') {
      if (exponent[0] == '-') sign = "-";
      exponent.erase(0, 1);
    }
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    s = mantissa + "e" + sign + exponent;
  }
  return s;
}

// Appends the compact form of `v` to `out`, stopping early once `out` is longer than `limit`.
void append_compact(const json& v, std::string& out, std::size_t limit) {
  if (out.size() > limit) return;
  switch (v.type()) {
    case json::value_t::object: {
      out += '{';
      bool first = true;
      for (auto it = v.begin(); it != v.end() && out.size() <= limit; ++it) {
        if (!first) out += ',';
        first = false;
        append_compact(json(it.key()), out, limit);
        out += ':';
        append_compact(it.value(), out, limit);
      }
      out += '}';
      break;
    }
    case json::value_t::array: {
      out += '[';
      bool first = true;
      for (auto it = v.begin(); it != v.end() && out.size() <= limit; ++it) {
        if (!first) out += ',';
        first = false;
        append_compact(*it, out, limit);
      }
      out += ']';
      break;
    }
    case json::value_t::string: {
      // Only the head of a long string can be shown; do not escape megabytes to cut them.
      const auto& s = v.get_ref<const std::string&>();
      if (s.size() > 4 * limit) {
        std::size_t cut = 4 * limit;
        while (cut > 0 && is_utf8_continuation(s[cut])) --cut;
        out += json_text(json(s.substr(0, cut)));
      } else {
        out += json_text(v);
      }
      break;
    }
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      out += format_number(v);
      break;
    default:  // null, boolean, binary, discarded
      out += json_text(v);
      break;
  }
}

}  // namespace

nlohmann::json read_json_file(const std::string& path, nlohmann::json* fingerprint) {
  const std::string text = read_input_text(path, "a JSON file");
  if (fingerprint) *fingerprint = fingerprint_of(path, text);
  try {
    DuplicateKeys duplicates;
    json doc = json::parse(text, std::ref(duplicates));
    if (!duplicates.found().empty()) {
      std::vector<Problem> problems;
      for (const auto& where : duplicates.found())
        problems.push_back({where, "", "duplicate key: given more than once in its object (which one holds would be arbitrary)"});
      throw capped(std::move(problems), path);
    }
    return doc;
  } catch (const json::exception& first) {
    ErrorLocator locator;
    json::sax_parse(text, &locator);
    // The locator sees the same input, so it fails too; fall back to the DOM's message if not.
    const std::size_t offset = locator.failed() ? locator.offset() : 0;
    const std::string message = locator.failed() ? locator.message() : first.what();
    const auto [line, column] = line_column(text, offset);
    throw InputError(Problem{std::to_string(line) + ":" + std::to_string(column), "",
                             "syntax error: " + short_reason(message), path});
  }
}

std::string display_value(const nlohmann::json& value) {
  std::string out;
  append_compact(value, out, kDisplayWidth);
  if (out.size() > kDisplayWidth) {
    std::size_t cut = kDisplayWidth - 3;
    while (cut > 0 && is_utf8_continuation(out[cut])) --cut;
    out.resize(cut);
    out += "...";
  }
  return out;
}

std::string json_text(const json& value, int indent) {
  return value.dump(indent, ' ', false, json::error_handler_t::replace);
}

void write_json_file(const std::string& path, const json& value, int indent) {
  write_text_file(path, json_text(value, indent) + "\n");
}

std::string escape_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

}  // namespace ddem
