// Reading the run folder's tables for the report: CSV with a header line (every error names the
// file, line and column) and optional JSON files.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/errors.h"

namespace ratsim::plots {

// The fields of one CSV line, split at commas (no quoting: ratsim's own tables have none).
std::vector<std::string> SplitCsv(const std::string& line);

// Reads a CSV with a header line: header(names), then row(fields, line_number) per data line.
template <typename Header, typename Row>
void ReadCsv(const std::filesystem::path& file, Header header_fn, Row row) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::string line;
  if (!std::getline(in, line))
    throw InputError(file.string() + ": line 1: empty file, expected a header");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = SplitCsv(line);
  header_fn(header);
  int64_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    auto fields = SplitCsv(line);
    if (fields.size() != header.size()) {
      throw InputError(fmt::format("{}: line {}: {} fields, the header has {}", file.string(), n,
                                   fields.size(), header.size()));
    }
    row(fields, n);
  }
}

// One field of a CSV row, by column name, with the file and line for errors.
struct Field {
  const std::filesystem::path& file;
  int64_t line;
  const std::string& column;
  const std::string& text;

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(
        fmt::format("{}: line {}: column {}: '{}' {}", file.string(), line, column, text, what));
  }
  double Number() const {  // empty or nan: NaN
    if (text.empty() || text == "nan" || text == "NaN") return NAN;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0') Fail("is not a number");
    return v;
  }
  int64_t Integer(int64_t missing = -1) const {
    if (text.empty()) return missing;
    const double v = Number();
    if (!std::isfinite(v) || v != std::floor(v)) Fail("is not an integer");
    return static_cast<int64_t>(v);
  }
  bool Flag() const {
    if (text.empty()) return false;
    if (text == "0" || text == "false") return false;
    if (text == "1" || text == "true") return true;
    Fail("is not 0 or 1");
  }
};

// The parsed file, or null when it does not exist; InputError when it cannot be read or parsed.
nlohmann::json ReadJsonIfPresent(const std::filesystem::path& file);
// The number at `path` in j, or fallback when a key is missing or the value is not a number.
double JsonNumber(const nlohmann::json& j, const std::vector<std::string>& path, double fallback);

}  // namespace ratsim::plots
