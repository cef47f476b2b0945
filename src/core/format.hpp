#pragma once
// The one number formatter of messages and canonical texts: the shortest text that reads back
// as the same double (std::to_chars), so a message never shows 1e-8 as "0.000000" or 2^31 as a
// negative number, and "nan" and "inf" stay what they are.
#include <charconv>
#include <string>

namespace ddem {

inline std::string format_number(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace ddem
