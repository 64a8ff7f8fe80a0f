// Numbers as the contract spells them (datasets/FORMAT.md, Conventions:
// Numbers): decimal only, as YAML 1.2 and JSON read them. YAML 1.1 readers
// (yaml-cpp's own conversions among them) take `0640` for octal 416 and
// `0x1A` for hex 26, so one file would mean two things to two readers; such
// spellings are refused here, with the reason, rather than guessed at.
// Every reader of user text (YAML and JSON files, flag values, the
// importers' text files) parses numbers through these two functions.
#ifndef ACTIVECAL_ESTIMATION_IO_STRICT_NUMBER_H_
#define ACTIVECAL_ESTIMATION_IO_STRICT_NUMBER_H_

#include <cstddef>
#include <cstdint>
#include <string>

namespace activecal {

enum class NumberSyntax {
  kOk,
  kNotANumber,   // anything but the grammar below (hex, octal 0o17, 1_000, text)
  kLeadingZero,  // 0640, 00.5: octal to YAML 1.1, decimal to YAML 1.2, invalid JSON
  kOutOfRange,   // beyond a double (1e999) or the integer type
  kNaN,          // .nan, nan, NaN
  kInf,          // .inf, -.inf, inf, Infinity
};

// A decimal number: [-+]? (0 | [1-9][0-9]*) (. [0-9]*)? ([eE] [-+]? [0-9]+)?,
// or [-+]? . [0-9]+ with an optional exponent. A value too small for a
// double reads as 0 (its nearest double). NaN and infinities are named (kNaN,
// kInf) so that callers can say which was refused; *value is then unset.
NumberSyntax ParseDecimalNumber(const std::string& text, double* value);

// A decimal integer: [-+]? (0 | [1-9][0-9]*), within int64.
NumberSyntax ParseDecimalInteger(const std::string& text, int64_t* value);

// `value` on one line for a message: control characters as '?', a newline
// as \n, cut to `max_shown` characters with "..." (a file's raw bytes must
// not break a program's one-line messages).
std::string PrintableValue(const std::string& value, size_t max_shown = 40);

// `value` as inert Markdown text (report.md): valid UTF-8 kept, other bytes
// and control characters as '?', line breaks as spaces, and the characters
// Markdown or HTML would read as markup (\ ` * _ [ ] < > | # and &)
// escaped, so that a dataset's names and messages render as written and
// never as links, tables, HTML or code.
std::string MarkdownText(const std::string& value);
// The same for inside a code span (`...`): no escapes there, so a backtick
// becomes '?'.
std::string MarkdownCode(const std::string& value);
// `value` with every byte that is not part of a valid UTF-8 character
// replaced by '?' (YAML's \N and \_ escapes decode to lone bytes 0x85 and
// 0xA0; a Latin-1 name): what a page or file in UTF-8 may contain.
std::string ValidUtf8(const std::string& value);

// Why `text` was refused, for messages: "not a number: '0x1A'", "a leading
// zero is ambiguous (octal in YAML 1.1): '0640'", ... `what` is "number" or
// "integer".
std::string NumberSyntaxMessage(NumberSyntax syntax, const std::string& text, const char* what);

}  // namespace activecal

#endif  // ACTIVECAL_ESTIMATION_IO_STRICT_NUMBER_H_
