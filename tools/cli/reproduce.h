// `ratsim reproduce --ci|--full --out DIR`: every scenario of a suite run once per seed, and the
// tables docs/reproduction.md shows made from those runs (cli/reproduction_tables.h).
//
//   ratsim reproduce --ci --out runs/repro --seeds 1,2,3 --jobs 1
//   ratsim reproduce --ci --from-runs runs/repro --write-doc docs/reproduction.md
//
// The suites: --ci, scenarios/ci/*.yaml then scenarios/stress/*.yaml; --full, scenarios/*.yaml
// (hours). Each scenario runs for each seed of --seeds and for its own random_seed (added when
// not among them), as `ratsim run FILE --seed N --quiet --out DIR/runs/NAME_sN` would: the seed
// replaces the scored scenario's random_seed, a scenario named by `after:` is run first with its
// own, as in every run. DIR then holds reproduction_<suite>.json, .csv and .md. The same seeds
// give the same bytes (timing.json and report.html aside, as for every run).
//
// --from-runs DIR reads finished run folders instead of running (any folder directly in DIR or
// DIR/runs with summary.json and metrics.json, matched by the scenario name and random_seed in
// summary.json): the scenario tests' folders, say, or an earlier reproduce's.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/reproduction_tables.h"

namespace ratsim {

struct ReproduceOptions {
  std::string suite;                        // "ci" or "full"
  std::filesystem::path scenarios_dir = "scenarios";
  std::vector<std::uint64_t> seeds;         // each scenario's own seed is added
  std::filesystem::path out;                // "": no output folder (only with from_runs)
  std::filesystem::path from_runs;          // read these run folders instead of running
  std::filesystem::path write_doc;          // replace the suite's regions of this Markdown file
  std::filesystem::path check_doc;          // compare this Markdown file with the regenerated tables
  bool resume = false;                      // keep finished run folders of an earlier reproduce in out
  bool allow_missing = false;               // from_runs: a run not found is "-" (never the own seed's)
  int jobs = 0;                             // runs at once; 0: one per core
  bool quiet = false;
  bool force = false;
  const std::atomic<bool>* stop = nullptr;
};

// "1,2,3" -> {1, 2, 3}; "own" -> {} (each scenario's own seed alone). Throws InputError.
std::vector<std::uint64_t> ParseSeeds(const std::string& text);

// The suite's scenario files, in the order the tables list them. Throws InputError.
std::vector<std::filesystem::path> SuiteFiles(const std::string& suite, const std::filesystem::path& scenarios_dir);

// Runs (or reads) every run, writes the tables, the doc. Returns {"text", "doc_differences",
// "runs", ...}; "doc_differences" lists what --check-doc found (empty: the doc agrees).
nlohmann::json RunReproduce(const ReproduceOptions& options);

}  // namespace ratsim
