#pragma once
// Internal: splits a chunked text stream into words and line ends, counting lines; '(' and ')'
// are words of their own. Words longer than 256 bytes or control bytes are reported as bad.
#include "chunked_input.hpp"

#include <algorithm>
#include <string_view>

namespace imacatch::perception::detail {

class TextScanner {
public:
  enum class Kind { word, newline, end, bad };

  TextScanner(std::unique_ptr<std::istream> in, std::uint64_t start, std::size_t chunk)
      : in_(std::move(in), start, std::max<std::size_t>(chunk, 2 * kMaxWord + 2)) {}

  std::uint64_t line() const noexcept { return line_; }

  Kind next(std::string_view& word) {
    for (;;) {
      if (in_.size() == 0 && !in_.refill()) return Kind::end;
      const char c = *in_.data();
      if (c == ' ' || c == '\t' || c == '\r') {
        in_.consume(1);
        continue;
      }
      if (c == '\n') {
        in_.consume(1);
        ++line_;
        return Kind::newline;
      }
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) return Kind::bad;
      if (c == '(' || c == ')') {
        word = std::string_view(in_.data(), 1);
        in_.consume(1);
        return Kind::word;
      }
      for (;;) {
        const char* p = in_.data();
        const std::size_t size = in_.size();
        std::size_t j = 0;
        while (j < size && j <= kMaxWord && !is_delim(p[j])) ++j;
        if (j > kMaxWord) return Kind::bad;
        if (j == size && !in_.eof() && in_.refill()) continue;  // word may go on: rescan
        word = std::string_view(in_.data(), std::min(j, in_.size()));
        in_.consume(word.size());
        return Kind::word;
      }
    }
  }

private:
  static constexpr std::size_t kMaxWord = 256;
  static bool is_delim(char c) noexcept {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '(' || c == ')' ||
           static_cast<unsigned char>(c) < 0x20 || c == 0x7F;
  }

  ChunkedInput in_;
  std::uint64_t line_ = 1;
};

// Non-negative decimal integer (no sign, no point); false on anything else or overflow.
inline bool parse_uint(std::string_view s, std::uint64_t& v) {
  if (s.empty() || s.size() > 19) return false;
  v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

// Non-negative decimal "123.456789" -> value * 1e6 rounded to the nearest integer (µs from s).
inline bool parse_decimal_micro(std::string_view s, std::int64_t& us) {
  const auto dot = s.find('.');
  std::uint64_t ip = 0;
  const std::string_view a = s.substr(0, dot);
  if (!a.empty() && !parse_uint(a, ip)) return false;
  if (a.size() > 12) return false;
  std::uint64_t frac = 0;  // in units of 1e-9
  if (dot != std::string_view::npos) {
    const std::string_view b = s.substr(dot + 1);
    if (a.empty() && b.empty()) return false;
    std::uint64_t scale = 100000000;
    for (std::size_t i = 0; i < b.size(); ++i) {
      const char c = b[i];
      if (c < '0' || c > '9') return false;
      if (i < 9) {
        frac += static_cast<std::uint64_t>(c - '0') * scale;
        scale /= 10;
      }
    }
  } else if (a.empty()) {
    return false;
  }
  us = static_cast<std::int64_t>(ip * 1000000 + (frac + 500) / 1000);
  return true;
}

}  // namespace imacatch::perception::detail
