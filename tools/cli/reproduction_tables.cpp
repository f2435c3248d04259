#include "cli/reproduction_tables.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "common/errors.h"
#include "ratsim/text/number_text.h"

namespace ratsim {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool HasMin(const scenarios::Bound& b) { return b.min > -1e300; }
bool HasMax(const scenarios::Bound& b) { return b.max < 1e300; }

double ValueOf(const SeedRun& run, const std::string& path) { return scenarios::MetricValue(run.metrics, path); }

const SeedRun* OwnRun(const ScenarioRuns& s) {
  for (const auto& r : s.runs) {
    if (r.seed == s.own_seed) return &r;
  }
  return nullptr;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(' ');
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(' ') - a + 1);
}

std::string Bold(const std::string& cell) { return cell == "-" ? cell : "**" + cell + "**"; }

std::string Code(const std::string& name) { return "`" + name + "`"; }

// A metric's row title in the seed table: its label with the unit, or its path as code.
std::string RowTitle(const KeyMetric& m) {
  if (m.path == m.label) return Code(m.label);
  return m.unit.empty() ? m.label : m.label + " (" + Trim(m.unit) + ")";
}

// The seeds of every scenario, sorted, once each.
std::vector<std::uint64_t> SeedUnion(const std::vector<ScenarioRuns>& scenarios) {
  std::set<std::uint64_t> seeds;
  for (const auto& s : scenarios) {
    for (const auto& r : s.runs) seeds.insert(r.seed);
  }
  return {seeds.begin(), seeds.end()};
}

std::string Row(const std::vector<std::string>& cells) {
  std::string row = "|";
  for (const auto& c : cells) row += " " + c + " |";
  return row + "\n";
}

std::string Rule(size_t columns) {
  std::string row = "|";
  for (size_t i = 0; i < columns; ++i) row += "---|";
  return row + "\n";
}

// The cells of a Markdown table row ("| a | b |" -> {"a", "b"}); empty for other lines.
std::vector<std::string> Cells(const std::string& line) {
  if (line.size() < 2 || line.front() != '|' || line.back() != '|') return {};
  std::vector<std::string> cells;
  size_t start = 1;
  for (size_t bar; (bar = line.find('|', start)) != std::string::npos; start = bar + 1) {
    cells.push_back(Trim(line.substr(start, bar - start)));
  }
  return cells;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

double CellNumber(std::string cell) {
  cell.erase(std::remove(cell.begin(), cell.end(), '*'), cell.end());
  try {
    size_t used = 0;
    const double v = std::stod(cell, &used);
    return used > 0 ? v : kNaN;
  } catch (const std::exception&) {
    return kNaN;
  }
}

std::string BeginMarker(const std::string& region) { return "<!-- reproduce:" + region + " begin -->"; }
std::string EndMarker(const std::string& region) { return "<!-- reproduce:" + region + " end -->"; }

// [begin of the region's text, its end) in doc.
std::pair<size_t, size_t> RegionSpan(const std::string& doc, const std::string& region, const std::string& doc_name) {
  const std::string begin = BeginMarker(region), end = EndMarker(region);
  const size_t b = doc.find(begin);
  if (b == std::string::npos) throw InputError(doc_name + ": no marker line " + begin);
  const size_t text = doc.find('\n', b);
  const size_t e = doc.find(end, b);
  if (e == std::string::npos || text == std::string::npos || text > e) {
    throw InputError(doc_name + ": no marker line " + end + " after " + begin);
  }
  return {text + 1, e};
}

// The seed table's column titles.
const char* const kSeedTableHead[] = {"scenario", "metric"};
const char* const kSeedTableTail[] = {"min", "max", "spread", "bound"};

}  // namespace

const std::vector<KeyMetric>& KeyMetrics() {
  static const std::vector<KeyMetric> metrics = {
      {"precision_recall.precision", "precision", 3, ""},
      {"precision_recall.recall", "recall", 3, ""},
      {"coverage.recall_all_frames", "recall, all frames", 3, ""},
      {"coverage.frames_lost", "frames lost", 0, ""},
      {"loop_closure.recall", "loop-closure recall", 3, ""},
      {"map.rms_error_m", "map RMS", 2, " m"},
  };
  return metrics;
}

std::string MetricCell(double value, int decimals) {
  return std::isnan(value) ? "-" : FixedDecimals(value, decimals);
}

std::vector<KeyMetric> ScenarioMetrics(const ScenarioRuns& s) {
  std::vector<KeyMetric> metrics = KeyMetrics();
  for (const auto& b : s.bounds) {
    const bool known = std::any_of(metrics.begin(), metrics.end(), [&](const KeyMetric& m) { return m.path == b.metric; });
    if (known) continue;
    // Counts (frames, links) as whole numbers, everything else as a share.
    bool whole = true;
    for (const auto& r : s.runs) {
      const double v = ValueOf(r, b.metric);
      if (!std::isnan(v) && v != std::floor(v)) whole = false;
    }
    metrics.push_back({b.metric, b.metric, whole ? 0 : 3, ""});
  }
  return metrics;
}

std::string BoundCell(const std::vector<scenarios::Bound>& bounds, const std::string& path) {
  for (const auto& b : bounds) {
    if (b.metric != path) continue;
    if (HasMin(b) && HasMax(b)) return ExactNumber(b.min) + "-" + ExactNumber(b.max);
    if (HasMin(b)) return "min " + ExactNumber(b.min);
    if (HasMax(b)) return "max " + ExactNumber(b.max);
  }
  return "-";
}

Spread SpreadOf(const ScenarioRuns& s, const std::string& path) {
  Spread out{kNaN, kNaN, kNaN, 0};
  for (const auto& r : s.runs) {
    const double v = ValueOf(r, path);
    if (std::isnan(v)) continue;
    out.min = out.runs == 0 ? v : std::min(out.min, v);
    out.max = out.runs == 0 ? v : std::max(out.max, v);
    ++out.runs;
  }
  if (out.runs > 0) out.spread = out.max - out.min;
  return out;
}

std::string ChangeTable(const std::vector<ScenarioRuns>& scenarios) {
  std::vector<std::string> head = {"scenario", "learnt first", "seed"};
  for (const auto& m : KeyMetrics()) head.push_back(m.label);
  std::string table = Row(head) + Rule(head.size());
  for (const auto& s : scenarios) {
    if (s.after.empty()) continue;
    std::vector<std::string> row = {Code(s.name), Code(s.after), std::to_string(s.own_seed)};
    const SeedRun* own = OwnRun(s);
    for (const auto& m : KeyMetrics()) {
      const std::string cell = own ? MetricCell(ValueOf(*own, m.path), m.decimals) : "-";
      row.push_back(cell == "-" ? cell : cell + m.unit);
    }
    table += Row(row);
  }
  return table;
}

std::string SeedTable(const std::vector<ScenarioRuns>& scenarios) {
  const std::vector<std::uint64_t> seeds = SeedUnion(scenarios);
  std::vector<std::string> head(std::begin(kSeedTableHead), std::end(kSeedTableHead));
  for (const auto seed : seeds) head.push_back(fmt::format("seed {}", seed));
  head.insert(head.end(), std::begin(kSeedTableTail), std::end(kSeedTableTail));
  std::string table = Row(head) + Rule(head.size());
  for (const auto& s : scenarios) {
    bool first = true;
    for (const auto& m : ScenarioMetrics(s)) {
      std::vector<std::string> row = {first ? Code(s.name) : "", RowTitle(m)};
      first = false;
      for (const auto seed : seeds) {
        auto run = std::find_if(s.runs.begin(), s.runs.end(), [&](const SeedRun& r) { return r.seed == seed; });
        if (run == s.runs.end()) {
          row.push_back("-");
          continue;
        }
        const std::string cell = MetricCell(ValueOf(*run, m.path), m.decimals);
        row.push_back(seed == s.own_seed ? Bold(cell) : cell);
      }
      const Spread sp = SpreadOf(s, m.path);
      row.push_back(MetricCell(sp.min, m.decimals));
      row.push_back(MetricCell(sp.max, m.decimals));
      row.push_back(MetricCell(sp.spread, m.decimals));
      row.push_back(BoundCell(s.bounds, m.path));
      table += Row(row);
    }
  }
  return table;
}

std::map<std::string, std::string> DocRegions(const std::string& suite, const std::vector<ScenarioRuns>& scenarios) {
  return {{suite, ChangeTable(scenarios)}, {suite + "-seeds", SeedTable(scenarios)}};
}

std::string ReproductionMarkdown(const std::string& suite, const std::vector<ScenarioRuns>& scenarios) {
  const auto regions = DocRegions(suite, scenarios);
  return fmt::format(
      "# ratsim reproduce --{0}\n\n"
      "## Recall after a change of conditions (each scenario at its own random_seed)\n\n{1}\n"
      "## Spread over seeds (own seed in bold)\n\n{2}",
      suite, regions.at(suite), regions.at(suite + "-seeds"));
}

std::string ReproductionCsv(const std::vector<ScenarioRuns>& scenarios) {
  std::string csv = "scenario,seed,own_seed,metric,value\n";
  for (const auto& s : scenarios) {
    const auto metrics = ScenarioMetrics(s);
    for (const auto& r : s.runs) {
      for (const auto& m : metrics) {
        const double v = ValueOf(r, m.path);
        csv += fmt::format("{},{},{},{},{}\n", s.name, r.seed, r.seed == s.own_seed ? 1 : 0, m.path,
                           std::isnan(v) ? "" : ExactNumber(v));
      }
    }
  }
  return csv;
}

json ReproductionJson(const std::string& suite, const std::vector<ScenarioRuns>& scenarios) {
  auto number = [](double v) { return std::isnan(v) ? json(nullptr) : json(v); };
  json list = json::array();
  for (const auto& s : scenarios) {
    json bounds = json::array();
    for (const auto& b : s.bounds) {
      json j = {{"metric", b.metric}};
      if (HasMin(b)) j["min"] = b.min;
      if (HasMax(b)) j["max"] = b.max;
      bounds.push_back(j);
    }
    const auto metrics = ScenarioMetrics(s);
    json runs = json::array();
    for (const auto& r : s.runs) {
      json values = json::object();
      for (const auto& m : metrics) values[m.path] = number(ValueOf(r, m.path));
      runs.push_back({{"seed", r.seed}, {"folder", r.folder.string()}, {"metrics", values}});
    }
    json spreads = json::object();
    for (const auto& m : metrics) {
      const Spread sp = SpreadOf(s, m.path);
      spreads[m.path] = {{"min", number(sp.min)}, {"max", number(sp.max)}, {"spread", number(sp.spread)},
                         {"runs", sp.runs}};
    }
    list.push_back({{"scenario", s.name}, {"file", s.file.string()}, {"after", s.after},
                    {"own_seed", s.own_seed}, {"bounds", bounds}, {"runs", runs}, {"spread", spreads}});
  }
  json seeds = json::array();
  for (const auto seed : SeedUnion(scenarios)) seeds.push_back(seed);
  return {{"suite", suite}, {"seeds", seeds}, {"scenarios", list}};
}

std::string DocRegion(const std::string& doc, const std::string& region, const std::string& doc_name) {
  const auto [b, e] = RegionSpan(doc, region, doc_name);
  return doc.substr(b, e - b);
}

std::string ReplaceDocRegions(const std::string& doc, const std::map<std::string, std::string>& regions,
                              const std::string& doc_name) {
  std::string out = doc;
  for (const auto& [region, text] : regions) {
    const auto [b, e] = RegionSpan(out, region, doc_name);
    out.replace(b, e - b, text);
  }
  return out;
}

std::vector<std::string> CompareDoc(const std::string& doc, const std::string& suite,
                                    const std::vector<ScenarioRuns>& scenarios, const std::string& doc_name) {
  std::vector<std::string> diffs;
  // The change table holds own-seed values alone: it must regenerate exactly.
  const std::string change = DocRegion(doc, suite, doc_name);
  const std::string expected_change = ChangeTable(scenarios);
  if (change != expected_change) {
    diffs.push_back(fmt::format("{}: region reproduce:{} differs from the regenerated table:\n{}", doc_name, suite,
                                expected_change));
  }

  // The seed table: header columns by title, rows by scenario (the name cell is blank on the
  // rows after a scenario's first).
  const std::string region = suite + "-seeds";
  const std::vector<std::string> lines = Lines(DocRegion(doc, region, doc_name));
  std::map<std::string, size_t> column;
  std::map<std::string, std::vector<std::vector<std::string>>> rows;
  std::string current;
  for (const auto& line : lines) {
    const auto cells = Cells(line);
    if (cells.empty() || cells[0].rfind("---", 0) == 0) continue;
    if (column.empty()) {
      for (size_t i = 0; i < cells.size(); ++i) column[cells[i]] = i;
      continue;
    }
    if (cells.size() != column.size()) {
      diffs.push_back(fmt::format("{}: reproduce:{}: row '{}' has {} cells, the header {}", doc_name, region, line,
                                  cells.size(), column.size()));
      continue;
    }
    if (!cells[0].empty()) current = cells[0];
    rows[current].push_back(cells);
  }
  for (const char* title : kSeedTableTail) {
    if (!column.count(title)) diffs.push_back(fmt::format("{}: reproduce:{}: no column '{}'", doc_name, region, title));
  }
  if (!diffs.empty() && column.size() < 2) return diffs;

  for (const auto& s : scenarios) {
    const auto metrics = ScenarioMetrics(s);
    const auto found = rows.find(Code(s.name));
    if (found == rows.end()) {
      diffs.push_back(fmt::format("{}: reproduce:{}: no rows for {}", doc_name, region, s.name));
      continue;
    }
    const auto& doc_rows = found->second;
    if (doc_rows.size() != metrics.size()) {
      diffs.push_back(fmt::format("{}: reproduce:{}: {} has {} rows, regenerated {}", doc_name, region, s.name,
                                  doc_rows.size(), metrics.size()));
      continue;
    }
    for (size_t i = 0; i < metrics.size(); ++i) {
      const KeyMetric& m = metrics[i];
      const auto& cells = doc_rows[i];
      const std::string label = RowTitle(m);
      const std::string where = fmt::format("{}: reproduce:{}: {} {}", doc_name, region, s.name, m.label);
      if (cells[1] != label) {
        diffs.push_back(fmt::format("{}: row title '{}', expected '{}'", where, cells[1], label));
        continue;
      }
      for (const auto& r : s.runs) {
        const std::string title = fmt::format("seed {}", r.seed);
        if (!column.count(title)) {
          diffs.push_back(fmt::format("{}: no column '{}'", where, title));
          continue;
        }
        std::string cell = MetricCell(ValueOf(r, m.path), m.decimals);
        if (r.seed == s.own_seed) cell = Bold(cell);
        if (cells[column[title]] != cell) {
          diffs.push_back(fmt::format("{}: {} is '{}', regenerated '{}'", where, title, cells[column[title]], cell));
        }
      }
      // Every seed the doc shows regenerated: its min, max and spread are checked too.
      size_t shown = 0, regenerated = 0;
      for (const auto& [title, at] : column) {
        if (title.rfind("seed ", 0) == 0 && cells[at] != "-") ++shown;
      }
      for (const auto& r : s.runs) regenerated += std::isnan(ValueOf(r, m.path)) ? 0 : 1;
      if (shown == regenerated) {
        const Spread sp = SpreadOf(s, m.path);
        const std::pair<const char*, double> stats[] = {{"min", sp.min}, {"max", sp.max}, {"spread", sp.spread}};
        for (const auto& [title, v] : stats) {
          if (column.count(title) && cells[column[title]] != MetricCell(v, m.decimals)) {
            diffs.push_back(fmt::format("{}: {} is '{}', regenerated '{}'", where, title, cells[column[title]],
                                        MetricCell(v, m.decimals)));
          }
        }
      }
      const std::string bound = BoundCell(s.bounds, m.path);
      if (column.count("bound") && cells[column["bound"]] != bound) {
        diffs.push_back(fmt::format("{}: bound '{}', the scenario file says '{}'", where, cells[column["bound"]], bound));
      }
      // The own seed's value lies within the doc's min and max.
      if (const SeedRun* own = OwnRun(s); own && column.count("min") && column.count("max")) {
        const double v = CellNumber(MetricCell(ValueOf(*own, m.path), m.decimals));
        const double lo = CellNumber(cells[column["min"]]), hi = CellNumber(cells[column["max"]]);
        if (!std::isnan(v) && (std::isnan(lo) || std::isnan(hi) || v < lo || v > hi)) {
          diffs.push_back(fmt::format("{}: own seed's {} outside min {} / max {}", where, v, cells[column["min"]],
                                      cells[column["max"]]));
        }
      }
    }
  }
  // Rows for scenarios the suite no longer has.
  for (const auto& row : rows) {
    const std::string& name = row.first;  // a plain reference: clang 14 cannot capture a binding
    const bool known = std::any_of(scenarios.begin(), scenarios.end(), [&](const ScenarioRuns& s) { return Code(s.name) == name; });
    if (!known) diffs.push_back(fmt::format("{}: reproduce:{}: rows for {}, not in the suite", doc_name, region, name));
  }
  return diffs;
}

}  // namespace ratsim
