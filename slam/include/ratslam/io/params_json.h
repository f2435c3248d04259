// Parameters <-> JSON, and a printable listing, all driven by the structs' Visit() field lists.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "ratslam/params.h"
#include "ratslam/seqslam.h"

namespace ratslam {

// Parses JSON text strictly: a syntax error or a key that appears twice in one object (which
// nlohmann::json would settle silently, dropping the first) throws std::invalid_argument
// "SOURCE: problem" on one line.
nlohmann::json ParseJsonStrict(const std::string& text, const std::string& source);
// The same for a file; a missing or unreadable file is an error naming it.
nlohmann::json ReadJsonFile(const std::string& file);

// Every field, defaults included, grouped as in the structs.
nlohmann::json ToJson(const PipelineParams& params);

// Overrides fields of `params` with those present in `j` (a partial object is fine). A key
// "preset" first resets everything to that preset. Unknown keys, wrong types and values out of
// range throw std::invalid_argument naming the field, prefixed with `source` (e.g. a file name).
void ApplyJson(const nlohmann::json& j, PipelineParams* params, const std::string& source);

// Applies "group.field=value" (value parsed as JSON, or taken as a string if that fails).
void ApplyOverride(const std::string& assignment, PipelineParams* params);

// The sequence-matching baseline's parameters (docs/seqslam.md) the same way: every field; and
// "seqslam.field=value" or "field=value" overrides, checked by SeqSlam's own validation.
nlohmann::json ToJson(const SeqSlamParams& params);
void ApplyOverride(const std::string& assignment, SeqSlamParams* params);

// One line per field: "templates.subframe_px = 24    # s: template sub frame size".
std::string ToText(const PipelineParams& params);

}  // namespace ratslam
