#pragma once

// A warning on stderr, "derrick <subcommand>: warning: <message>", written in one piece: the cases
// of a sweep run side by side on threads, and a warning streamed in parts interleaved with another
// case's ("warning: derrick simulate: warning: ...").

#include <iostream>
#include <string>
#include <string_view>

namespace derrick::app {

inline void PrintWarning(std::string_view subcommand, const std::string& message) {
  std::cerr << ("derrick " + std::string(subcommand) + ": warning: " + message + "\n");
}

}  // namespace derrick::app
