#include "estimation/dataset/json_emit.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace activecal {
namespace {

bool IsNumber(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0';
}

void Quoted(const std::string& s, std::ostream& out) {
  out << '"';
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (c == '\n') {
      out << "\\n";
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", u);
      out << buf;
    } else {
      out << c;
    }
  }
  out << '"';
}

void Emit(const YAML::Node& n, std::ostream& out, int indent) {
  const std::string pad(indent, ' ');
  if (n.IsMap()) {
    out << "{";
    bool first = true;
    for (const auto& kv : n) {
      out << (first ? "\n" : ",\n") << pad << "  ";
      Quoted(kv.first.as<std::string>(), out);
      out << ": ";
      Emit(kv.second, out, indent + 2);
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
      Emit(e, out, indent + 2);
      first = false;
    }
    out << (!scalars && !first ? "\n" + pad + "]" : "]");
  } else if (n.IsScalar()) {
    const std::string s = n.as<std::string>();
    // JSON has no inf or nan: they are written as strings, never bare.
    if ((IsNumber(s) && s.find_first_of("iInN") == std::string::npos) || s == "true" || s == "false") {
      out << s;
    } else {
      Quoted(s, out);
    }
  } else {
    out << "null";
  }
}

}  // namespace

std::string ToJson(const YAML::Node& node) {
  std::ostringstream out;
  Emit(node, out, 0);
  return out.str();
}

}  // namespace activecal
