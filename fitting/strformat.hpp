#pragma once
// printf-style formatting into a std::string of any length, for the fits' text output.
#include <fmt/printf.h>

#include <string>

namespace bb::fit {

template <typename... Args>
std::string strformat(const char* format, const Args&... args) {
    return fmt::sprintf(format, args...);
}

}  // namespace bb::fit
