#include "sawopt/error.hpp"

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <utility>

#include "physics/check.hpp"

namespace sawopt {
namespace {

// A JSON pointer holds object keys verbatim, so a key with a control character in it would
// break the one-line-per-problem promise; show such characters escaped instead.
std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

std::string join_lines(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const auto& d : diagnostics) {
    if (!out.empty()) out += '\n';
    out += d.line();
  }
  return out;
}

}  // namespace

std::string json_pointer_token(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (const char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Diagnostic::line() const {
  std::string out = file;
  out += ": ";
  if (!pointer.empty()) {
    out += printable(pointer);
    out += ": ";
  }
  out += message;
  return out;
}

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_lines(diagnostics)), diagnostics_(std::move(diagnostics)) {
  assert(!diagnostics_.empty() && "an InputError names at least one problem");
}

InputError::InputError(std::string file, std::string pointer, std::string message)
    : InputError(std::vector<Diagnostic>{
          Diagnostic{std::move(file), std::move(pointer), std::move(message)}}) {}

namespace detail {

// A name as a JSON string literal (quotes, escapes, invalid UTF-8 replaced by U+FFFD), cut
// after about max_bytes bytes like every value a message shows.
std::string quoted(const std::string& s, std::size_t max_bytes) {
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\b': out += "\\b"; break;
        case '\f': out += "\\f"; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default:
          if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
          } else {
            out += static_cast<char>(c);
          }
      }
      ++i;
      continue;
    }
    const int len = c >= 0xF0 && c < 0xF5 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
    bool ok = len > 0 && i + len <= s.size();
    for (int j = 1; ok && j < len; ++j)
      ok = (static_cast<unsigned char>(s[i + j]) & 0xC0) == 0x80;
    if (ok) {
      out.append(s, i, len);
      i += len;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  out += '"';
  if (out.size() > max_bytes) {
    std::size_t n = max_bytes;
    while (n > 0 && (static_cast<unsigned char>(out[n]) & 0xC0) == 0x80) --n;
    out.resize(n);
    out += "...";
  }
  return out;
}


std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(value);
}

void throw_size_mismatch(const char* function, const char* name, long long actual,
                         long long expected, const char* owner, const char* source,
                         const char* unit) {
  std::string units = unit;
  if (actual == 1) {
    if (units == "entries") units = "entry";
    else if (!units.empty() && units.back() == 's') units.pop_back();
  }
  throw ArgumentError(std::string(function) + ": " + name + " has " + std::to_string(actual) +
                      " " + units + ", " + owner + " needs " + std::to_string(expected) + " (" +
                      source + ")");
}

void throw_not_finite(const char* function, const std::string& name, double value) {
  throw ArgumentError(std::string(function) + ": " + name + " must be finite, got " +
                      format_number(value));
}

void throw_argument(const char* function, const std::string& message) {
  throw ArgumentError(std::string(function) + ": " + message);
}

}  // namespace detail
}  // namespace sawopt
