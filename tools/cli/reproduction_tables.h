// The tables of `ratsim reproduce` (docs/reproduction.md): from the run folders of a suite's
// scenarios, one per seed, the metrics each bound is set from, their spread over seeds and the
// bounds beside them, as Markdown, CSV and JSON; and the doc's generated regions replaced or
// checked. Plain data in, text out: no run happens here (cli/reproduce.h runs them).
//
// A doc region is the text between two marker lines, e.g. for the CI suite
//   <!-- reproduce:ci begin -->            the "after a change of conditions" table
//   <!-- reproduce:ci-seeds begin -->      the spread-over-seeds table
// each closed by the same marker with "end".
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ratsim/scenarios/scenario.h"

namespace ratsim {

// One finished run of a scenario.
struct SeedRun {
  std::uint64_t seed = 0;
  std::filesystem::path folder;
  nlohmann::json metrics;  // metrics.json, with fusion.json (when present) as "fusion"
};

// A scenario of the suite and its runs, sorted by seed.
struct ScenarioRuns {
  std::string name;            // the file's stem
  std::filesystem::path file;  // as found in the suite's folder
  std::string after;           // stem of the scenario learnt first, "" if none
  std::uint64_t own_seed = 0;  // the file's random_seed (what the scenario test runs)
  std::vector<scenarios::Bound> bounds;
  std::vector<SeedRun> runs;
};

// A metric every table shows (a "-" where a run lacks it).
struct KeyMetric {
  std::string path;   // dotted path into metrics.json ("map.rms_error_m")
  std::string label;  // column or row title
  int decimals = 3;
  std::string unit;   // appended to cells of the change table ("m")
};
// Precision, recall (over delivered frames and over all frames), frames lost, loop-closure
// recall and map RMS; fusion.dark.recall is added for scenarios that bound it.
const std::vector<KeyMetric>& KeyMetrics();

// The cell text of one value: "-" for NaN, else `decimals` decimals.
std::string MetricCell(double value, int decimals);

// Every metric a scenario's spread rows show: the key metrics, then each bounded metric not
// among them, in the file's order.
std::vector<KeyMetric> ScenarioMetrics(const ScenarioRuns& scenario);

// "min 0.9", "max 15", "0.9-1" (both) or "-" for the bound on `path`.
std::string BoundCell(const std::vector<scenarios::Bound>& bounds, const std::string& path);

// Min, max and max - min over the runs that have the metric (NaN when none has).
struct Spread {
  double min = 0, max = 0, spread = 0;
  int runs = 0;
};
Spread SpreadOf(const ScenarioRuns& scenario, const std::string& path);

// The "recall after a change of conditions" table: each scenario with `after`, at its own seed.
std::string ChangeTable(const std::vector<ScenarioRuns>& scenarios);
// The spread-over-seeds table: a row per scenario and metric, a column per seed of the union
// (the scenario's own seed in bold, "-" where a seed was not run), min, max, spread and bound.
std::string SeedTable(const std::vector<ScenarioRuns>& scenarios);

// The generated regions of a suite ("ci", "full"): region name -> Markdown.
std::map<std::string, std::string> DocRegions(const std::string& suite, const std::vector<ScenarioRuns>& scenarios);
// reproduction_<suite>.md: both tables with headings.
std::string ReproductionMarkdown(const std::string& suite, const std::vector<ScenarioRuns>& scenarios);
// reproduction_<suite>.csv: scenario,seed,own_seed,metric,value (value empty when missing).
std::string ReproductionCsv(const std::vector<ScenarioRuns>& scenarios);
// reproduction_<suite>.json: per scenario its file, after, own seed, bounds, runs and spreads.
nlohmann::json ReproductionJson(const std::string& suite, const std::vector<ScenarioRuns>& scenarios);

// The text between the region's begin and end markers (exclusive of the marker lines).
// Throws InputError naming `doc_name` when a marker is missing or out of order.
std::string DocRegion(const std::string& doc, const std::string& region, const std::string& doc_name);
// `doc` with each given region's text replaced. Throws InputError like DocRegion.
std::string ReplaceDocRegions(const std::string& doc, const std::map<std::string, std::string>& regions,
                              const std::string& doc_name);

// What a regeneration from `scenarios`' runs (often the scenario tests' own-seed runs alone) can
// check in the doc, and every difference found, one line each (empty: the doc agrees):
// - the change table: the whole region, which holds own-seed values only;
// - the seed table: for each scenario, the same metric rows in the same order; in each row the
//   cell of every seed that was regenerated and the bound; min <= own <= max; and when the row's
//   seeds were all regenerated (as many values as the doc shows), min, max and spread exactly.
std::vector<std::string> CompareDoc(const std::string& doc, const std::string& suite,
                                    const std::vector<ScenarioRuns>& scenarios, const std::string& doc_name);

}  // namespace ratsim
