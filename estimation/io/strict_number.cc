#include "estimation/io/strict_number.h"

#include <string_view>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

namespace activecal {
namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// The spellings of NaN and infinity that YAML (1.1 and 1.2) and the common
// JSON extensions use, so that a refusal can name them.
bool IsNaNSpelling(const std::string& s) {
  for (const char* n : {".nan", ".NaN", ".NAN", "nan", "NaN", "NAN"})
    if (s == n) return true;
  return false;
}

bool IsInfSpelling(std::string s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s = s.substr(1);
  for (const char* n : {".inf", ".Inf", ".INF", "inf", "Inf", "INF", "infinity", "Infinity", "INFINITY"})
    if (s == n) return true;
  return false;
}

// Scans the grammar of ParseDecimalNumber; `integer_only` stops at the
// digits. Returns kOk, kNotANumber or kLeadingZero.
NumberSyntax Scan(const std::string& s, bool integer_only) {
  size_t i = 0;
  const size_t n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  const size_t int_start = i;
  while (i < n && IsDigit(s[i])) ++i;
  const size_t int_digits = i - int_start;
  if (integer_only) {
    if (int_digits == 0 || i != n) return NumberSyntax::kNotANumber;
    return (int_digits > 1 && s[int_start] == '0') ? NumberSyntax::kLeadingZero : NumberSyntax::kOk;
  }
  size_t frac_digits = 0;
  if (i < n && s[i] == '.') {
    ++i;
    const size_t frac_start = i;
    while (i < n && IsDigit(s[i])) ++i;
    frac_digits = i - frac_start;
  }
  if (int_digits == 0 && frac_digits == 0) return NumberSyntax::kNotANumber;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    const size_t exp_start = i;
    while (i < n && IsDigit(s[i])) ++i;
    if (i == exp_start) return NumberSyntax::kNotANumber;
  }
  if (i != n) return NumberSyntax::kNotANumber;
  if (int_digits > 1 && s[int_start] == '0') return NumberSyntax::kLeadingZero;
  return NumberSyntax::kOk;
}

}  // namespace

NumberSyntax ParseDecimalNumber(const std::string& text, double* value) {
  if (IsNaNSpelling(text)) return NumberSyntax::kNaN;
  if (IsInfSpelling(text)) return NumberSyntax::kInf;
  const NumberSyntax syntax = Scan(text, false);
  if (syntax != NumberSyntax::kOk) return syntax;
  // from_chars: independent of the C locale (strtod's decimal point is not),
  // and without a leading '+'.
  const char* begin = text.c_str() + (text[0] == '+' ? 1 : 0);
  const char* end = text.c_str() + text.size();
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow; strtod tells which (the grammar has been
    // checked, so the locale's decimal point is the only difference, and a
    // number without one parses the same).
    errno = 0;
    const double approx = std::strtod(text.c_str(), nullptr);
    if (std::isinf(approx) || std::abs(approx) > 1.0) return NumberSyntax::kOutOfRange;
    *value = (text[0] == '-') ? -0.0 : 0.0;
    return NumberSyntax::kOk;
  }
  if (ec != std::errc() || ptr != end) return NumberSyntax::kNotANumber;
  if (!std::isfinite(v)) return NumberSyntax::kOutOfRange;
  *value = v;
  return NumberSyntax::kOk;
}

NumberSyntax ParseDecimalInteger(const std::string& text, int64_t* value) {
  const NumberSyntax syntax = Scan(text, true);
  if (syntax != NumberSyntax::kOk) return syntax;
  const char* begin = text.c_str() + (text[0] == '+' ? 1 : 0);
  const char* end = text.c_str() + text.size();
  int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec == std::errc::result_out_of_range) return NumberSyntax::kOutOfRange;
  if (ec != std::errc() || ptr != end) return NumberSyntax::kNotANumber;
  *value = v;
  return NumberSyntax::kOk;
}

namespace {

// The length of the valid UTF-8 sequence at s[i], or 0.
size_t Utf8Length(const std::string& s, size_t i) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  const size_t n = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c <= 0xdf ? 2 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return 0;
  }
  return n;
}

}  // namespace

std::string PrintableValue(const std::string& value, size_t max_shown) {
  std::string out;
  size_t shown = 0, i = 0;
  for (; i < value.size() && shown < max_shown; ++shown) {
    const unsigned char c = static_cast<unsigned char>(value[i]);
    if (c == '\n') {
      out += "\\n";
      ++i;
    } else if (c < 0x20 || c == 0x7f) {
      out += '?';
      ++i;
    } else if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else if (const size_t n = Utf8Length(value, i); n > 0) {
      out += value.substr(i, n);  // a valid UTF-8 character (a folder named café)
      i += n;
    } else {
      out += '?';  // a byte that is not UTF-8
      ++i;
    }
  }
  if (i < value.size()) out += "...";
  return out;
}

std::string ValidUtf8(const std::string& value) {
  std::string out;
  out.reserve(value.size());
  for (size_t i = 0; i < value.size();) {
    const unsigned char c = static_cast<unsigned char>(value[i]);
    if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else if (const size_t n = Utf8Length(value, i); n > 0) {
      out += value.substr(i, n);
      i += n;
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

namespace {

// ValidUtf8 with control characters as '?', line breaks and tabs as
// spaces; `escape` writes every other ASCII character.
template <typename Escape>
std::string InertText(const std::string& value, Escape escape) {
  std::string out;
  for (const char ch : ValidUtf8(value)) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c >= 0x80) {
      out += ch;  // part of a valid UTF-8 character
    } else if (c == '\n' || c == '\r' || c == '\t') {
      out += ' ';
    } else if (c < 0x20 || c == 0x7f) {
      out += '?';
    } else {
      escape(ch, &out);
    }
  }
  return out;
}

}  // namespace

std::string MarkdownText(const std::string& value) {
  return InertText(value, [](char c, std::string* out) {
    if (c == '&') {
      *out += "&amp;";
    } else if (std::string_view("\\`*_[]<>|#").find(c) != std::string_view::npos) {
      *out += '\\';
      *out += c;
    } else {
      *out += c;
    }
  });
}

std::string MarkdownCode(const std::string& value) {
  return InertText(value, [](char c, std::string* out) { *out += c == '`' ? '?' : c; });
}

std::string NumberSyntaxMessage(NumberSyntax syntax, const std::string& text, const char* what) {
  const std::string quoted = "'" + PrintableValue(text) + "'";
  switch (syntax) {
    case NumberSyntax::kOk:
      return "";
    case NumberSyntax::kNotANumber:
      return std::string("not a decimal ") + what + ": " + quoted;
    case NumberSyntax::kLeadingZero:
      return std::string("a leading zero is ambiguous (octal to YAML 1.1 readers, decimal to YAML 1.2, "
                         "invalid JSON): ") + quoted;
    case NumberSyntax::kOutOfRange:
      return std::string(what) + " out of range: " + quoted;
    case NumberSyntax::kNaN:
      return "NaN is not allowed (every number must be finite)";
    case NumberSyntax::kInf:
      return "Inf is not allowed (every number must be finite)";
  }
  return "not a number";
}

}  // namespace activecal
