// Number parsing and formatting the emulated controllers share. The emulator has its own
// on purpose: a protocol mistake shared by a driver and its emulator would pass every test.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace otf::emu {

// The whole of text as a finite number.
inline bool parse(const std::string& text, double& value) {
    char* end = nullptr;
    value = std::strtod(text.c_str(), &end);
    return !text.empty() && *end == '\0' && std::isfinite(value);
}

inline std::string fixed(double value, int decimals) {
    char text[48];
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
    return text;
}

}  // namespace otf::emu
