#include "estimation/io/json_emit.h"

#include <cstdio>
#include <sstream>

namespace activecal {
namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// JSON's number grammar: -? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [-+]? [0-9]+)?
bool IsJsonNumber(const std::string& s) {
  size_t i = 0;
  const size_t n = s.size();
  if (i < n && s[i] == '-') ++i;
  if (i >= n || !IsDigit(s[i])) return false;
  if (s[i] == '0') {
    ++i;
  } else {
    while (i < n && IsDigit(s[i])) ++i;
  }
  if (i < n && s[i] == '.') {
    ++i;
    if (i >= n || !IsDigit(s[i])) return false;
    while (i < n && IsDigit(s[i])) ++i;
  }
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (i >= n || !IsDigit(s[i])) return false;
    while (i < n && IsDigit(s[i])) ++i;
  }
  return i == n;
}

void Quoted(const std::string& s, std::ostream& out) {
  out << '"';
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (c == '\n') {
      out << "\\n";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", u);
      out << buf;
    } else {
      out << c;
    }
  }
  out << '"';
}

void Json(const YAML::Node& n, std::ostream& out, int indent) {
  const std::string pad(indent, ' ');
  if (n.IsMap()) {
    out << "{";
    bool first = true;
    for (const auto& kv : n) {
      out << (first ? "\n" : ",\n") << pad << "  ";
      Quoted(kv.first.Scalar(), out);
      out << ": ";
      Json(kv.second, out, indent + 2);
      first = false;
    }
    out << (first ? "}" : "\n" + pad + "}");
  } else if (n.IsSequence()) {
    bool scalars = true;
    for (const auto& e : n) scalars = scalars && e.IsScalar();
    out << "[";
    bool first = true;
    for (const auto& e : n) {
      if (!first) out << (scalars ? ", " : ",");
      if (!scalars) out << "\n" << pad << "  ";
      Json(e, out, indent + 2);
      first = false;
    }
    out << (!scalars && !first ? "\n" + pad + "]" : "]");
  } else if (n.IsScalar()) {
    if (IsBareScalar(n)) {
      out << n.Scalar();
    } else {
      Quoted(n.Scalar(), out);
    }
  } else {
    out << "null";
  }
}

// A key written plain would be read back as something else (a number, a
// boolean, null: also YAML 1.1's yes, no, on, off and its octal, hex and
// sexagesimal numbers, which all start with a digit, a sign or a dot).
bool KeyNeedsQuotes(const YAML::Node& key) {
  if (key.Tag() == "!") return true;
  const std::string& s = key.Scalar();
  if (s.empty()) return true;
  std::string lower;
  for (char c : s) lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  for (const char* word : {"true", "false", "null", "~", "yes", "no", "on", "off", "y", "n"}) {
    if (lower == word) return true;
  }
  return IsDigit(s[0]) || s[0] == '-' || s[0] == '+' || s[0] == '.';
}

void Yaml(const YAML::Node& n, YAML::Emitter& out) {
  if (n.IsMap()) {
    if (n.Style() == YAML::EmitterStyle::Flow) out << YAML::Flow;
    out << YAML::BeginMap;
    for (const auto& kv : n) {
      out << YAML::Key;
      if (kv.first.IsScalar()) {
        if (KeyNeedsQuotes(kv.first)) out << YAML::DoubleQuoted;
        out << kv.first.Scalar();
      } else {
        Yaml(kv.first, out);
      }
      out << YAML::Value;
      Yaml(kv.second, out);
    }
    out << YAML::EndMap;
  } else if (n.IsSequence()) {
    if (n.Style() == YAML::EmitterStyle::Flow) out << YAML::Flow;
    out << YAML::BeginSeq;
    for (const auto& e : n) Yaml(e, out);
    out << YAML::EndSeq;
  } else if (n.IsScalar()) {
    if (IsBareScalar(n)) {
      out << n.Scalar();
    } else {
      out << YAML::DoubleQuoted << n.Scalar();
    }
  } else {
    out << YAML::Null;
  }
}

}  // namespace

YAML::Node StringNode(const std::string& value) {
  YAML::Node n(value);
  n.SetTag("!");
  return n;
}

bool IsBareScalar(const YAML::Node& scalar) {
  if (!scalar.IsScalar() || scalar.Tag() == "!") return false;
  const std::string& s = scalar.Scalar();
  return IsJsonNumber(s) || s == "true" || s == "false" || s == "null";
}

std::string ToJson(const YAML::Node& node) { return ToJson(node, 0); }

std::string ToJson(const YAML::Node& node, int indent) {
  std::ostringstream out;
  Json(node, out, indent);
  return out.str();
}

std::string ToYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetIndent(2);
  Yaml(node, out);
  return out.c_str();
}

}  // namespace activecal
