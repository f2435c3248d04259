// Error kinds the command line maps to exit codes: bad input -> 2, anything else -> 1.
#pragma once

#include <stdexcept>
#include <string>

namespace ratsim {

// The user's input is wrong: a missing or unreadable file, a malformed field, an out-of-range
// value. The message names the file (and line or field) and the problem, on one line.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace ratsim
