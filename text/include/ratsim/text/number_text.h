// Numbers as text: every format ratsim writes numbers in, each named for what it does, in one
// place. Outputs are compared byte for byte (tests/scenarios/golden), so a format is never
// changed in place: a new need gets a new function.
//
//   ExactNumber             CSV and text outputs: shortest round trip, "nan"
//   ExactNumberUnsignedZero dataset files: shortest round trip, "nan", -0 as "0"
//   JsonNumberText          JSON written by hand (MCAP messages): non-finite as null, -0 as 0
//   YamlNumber              YAML scalars (scenario files): infinities as .inf / -.inf
//   TrimmedFixed4           MJCF of the outdoor worlds: <= 4 decimals, trailing zeros trimmed
//   FixedDecimals           MJCF of the indoor worlds: printf's %.*f
#pragma once

#include <string>

namespace ratsim {

// The shortest text that reads back to the same double ("0.1", "1e-07", "100000", "-0", "inf");
// NaN of either sign as "nan". The same bytes on every run and platform.
std::string ExactNumber(double v);

// ExactNumber with -0 written as "0".
std::string ExactNumberUnsignedZero(double v);

// A JSON number: shortest round trip, -0 as 0; NaN and infinities (which JSON cannot hold) as
// null.
std::string JsonNumberText(double v);

// A YAML scalar that reads back to the same double: shortest round trip, infinities as YAML's
// .inf / -.inf; NaN as "nan" (or "-nan" when its sign bit is set).
std::string YamlNumber(double v);

// At most 4 decimals with trailing zeros (and a trailing point) trimmed: "0.25", "3", "-1.5";
// |v| < 5e-5 as "0", never "-0".
std::string TrimmedFixed4(double v);

// Exactly `decimals` decimals, as printf's "%.*f": "0.500", "-0.000".
std::string FixedDecimals(double v, int decimals);

}  // namespace ratsim
