// `ratsim sweep`: a grid of slam parameters run over one recording of a scenario.
//
//   ratsim sweep scenarios/aerial_park_5loops.yaml --out runs/sweep
//       --param templates.default_threshold=0.02:0.10:0.01 --param templates.expectation=true,false
//
// The scenario is recorded once into OUT/recording (or --recording DIR is reused); every trial
// replays it with its overrides into OUT/trials/NNN (a normal run folder), locally on --jobs
// threads, or as one command per trial for GNU parallel or a Slurm job array (--emit), merged
// afterwards with `ratsim sweep --merge OUT`. The merge writes trials.csv, sweep.json (per group:
// PR AUC, best recall at the precision floor) and the papers' figures.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ratsim {

// One swept parameter: "group.field=a:b:step" (inclusive range) or "group.field=v1,v2,...".
struct SweepParam {
  std::string field;
  std::vector<std::string> values;  // as text, applied as --set field=value
};
// Throws InputError for a malformed spec (naming it).
SweepParam ParseSweepParam(const std::string& spec);

struct SweepTrial {
  int index = 0;
  std::string name;                    // "007"
  std::vector<std::string> overrides;  // field=value, one per swept parameter
  std::string group;                   // values of every parameter but the first ("" if one)
  std::string x;                       // value of the first parameter
};
// The Cartesian product, the first parameter varying fastest.
std::vector<SweepTrial> SweepTrials(const std::vector<SweepParam>& params);

struct SweepOptions {
  std::filesystem::path scenario;   // "": the built-in default
  std::filesystem::path recording;  // reuse this recording instead of recording the scenario
  std::vector<SweepParam> params;
  std::vector<std::string> fixed_overrides;  // applied to every trial
  int jobs = 0;                      // local threads; 0: one per core
  std::string emit;                  // "", "gnu-parallel" or "slurm": write job lists, run nothing
  double min_precision = 0.99;       // the floor for "best recall at precision"
  bool quiet = false;
  bool force = false;                // --out may replace a ratsim folder of another kind
  std::string command_line;
  const std::atomic<bool>* stop = nullptr;
};

// Records (unless given a recording), then runs or emits the trials; after a local run merges.
// `out` is the sweep folder (created; an earlier sweep folder is replaced). Returns the summary.
nlohmann::json RunSweep(const SweepOptions& options, const std::filesystem::path& out);

// Collects OUT/trials/*/metrics.json into trials.csv, sweep.json and the figures.
nlohmann::json MergeSweep(const std::filesystem::path& out, double min_precision);

}  // namespace ratsim
