// Fuzzes the flag-file parser (apps/common/app.h ParseFlagFileText) and the
// strict number parser every flag value goes through
// (estimation/io/strict_number.h): any bytes must give settings or a
// one-line Status, never a crash, and a number that parses must be finite.
#include <cmath>
#include <cstdint>
#include <string>

#include "apps/common/app.h"
#include "estimation/io/strict_number.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto settings = activecal::app::ParseFlagFileText(text, "fuzz.flags");
  if (!settings.ok()) {
    if (settings.message().find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  for (const auto& s : *settings) {
    if (s.name.empty() || s.name.find('\n') != std::string::npos) __builtin_trap();
    double v = 0.0;
    if (activecal::ParseDecimalNumber(s.value, &v) == activecal::NumberSyntax::kOk && !std::isfinite(v)) {
      __builtin_trap();
    }
    int64_t i = 0;
    activecal::ParseDecimalInteger(s.value, &i);
    (void)activecal::NumberSyntaxMessage(activecal::NumberSyntax::kNotANumber, s.value, "number");
  }
  return 0;
}
