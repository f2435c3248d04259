#include "cli/reproduce.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "cli/jobs.h"
#include "cli/run.h"
#include "common/errors.h"
#include "common/job_pool.h"
#include "common/progress.h"
#include "common/run_folder.h"
#include "report/csv_table.h"
#include "report/report.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One run to make or read: a scenario of the suite at one seed.
struct RunJob {
  size_t scenario = 0;  // index into the suite
  std::uint64_t seed = 0;
  fs::path folder;
};

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

scenarios::Scenario Load(const fs::path& file) {
  try {
    return scenarios::LoadScenario(file);
  } catch (const scenarios::ScenarioError& e) {
    throw InputError(e.what());
  }
}

// The suite's scenarios with the seeds each runs at (the given ones and its own).
std::vector<ScenarioRuns> SuiteScenarios(const ReproduceOptions& o) {
  std::vector<ScenarioRuns> suite;
  for (const fs::path& file : SuiteFiles(o.suite, o.scenarios_dir)) {
    const scenarios::Scenario s = Load(file);
    ScenarioRuns r;
    r.name = s.name;  // the file stem unless it names itself; summary.json says the same
    r.file = file;
    r.after = s.after.empty() ? "" : s.after.stem().string();
    r.own_seed = s.random_seed;
    r.bounds = s.bounds;
    std::set<std::uint64_t> seeds(o.seeds.begin(), o.seeds.end());
    seeds.insert(s.random_seed);
    for (const auto seed : seeds) r.runs.push_back({seed, {}, json()});
    suite.push_back(std::move(r));
  }
  return suite;
}

// The command a run is (recorded in its summary.json, and what reproduces it alone).
std::string RunCommand(const fs::path& file, std::uint64_t seed, const fs::path& folder) {
  return fmt::format("ratsim run {} --seed {} --quiet --out {}", file.string(), seed, folder.string());
}

// metrics.json with fusion.json beside it as "fusion" (where fusion bounds read it).
json ReadRunMetrics(const fs::path& folder) {
  json metrics = plots::ReadJsonIfPresent(folder / "metrics.json");
  if (!metrics.is_object()) throw InputError((folder / "metrics.json").string() + ": missing or not an object");
  const json fusion = plots::ReadJsonIfPresent(folder / "fusion.json");
  if (!fusion.is_null()) metrics["fusion"] = fusion;
  return metrics;
}

// A run folder made by exactly this command and not stopped early (summary.json says so).
bool FinishedBy(const fs::path& folder, const std::string& command) {
  std::error_code ec;
  if (!fs::exists(folder / "metrics.json", ec)) return false;
  const json summary = plots::ReadJsonIfPresent(folder / "summary.json");
  return summary.is_object() && summary.value("command", "") == command && !summary.value("interrupted", true);
}

// Folders directly in dir and dir/runs that hold a finished run, by (scenario name, seed). Of two
// runs of the same (the scenario tests' determinism copy, say), the newest metrics.json wins: a
// build folder may keep a stale one.
std::map<std::pair<std::string, std::uint64_t>, fs::path> IndexRuns(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("--from-runs: " + dir.string() + " is not a folder");
  std::vector<fs::path> folders;
  for (const fs::path& d : {dir, dir / "runs"}) {
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::directory_iterator(d)) {
      const std::string name = e.path().filename().string();
      if (e.is_directory() && !name.empty() && name[0] != '.') folders.push_back(e.path());
    }
  }
  std::sort(folders.begin(), folders.end());
  std::map<std::pair<std::string, std::uint64_t>, fs::path> index;
  for (const auto& f : folders) {
    if (!fs::exists(f / "metrics.json", ec)) continue;
    const json summary = plots::ReadJsonIfPresent(f / "summary.json");
    if (!summary.is_object() || !summary.contains("scenario") || !summary.contains("random_seed")) continue;
    if (summary.value("interrupted", false)) continue;  // stopped early: not the scenario's run
    const auto key = std::make_pair(summary["scenario"].get<std::string>(), summary["random_seed"].get<std::uint64_t>());
    const auto found = index.find(key);
    if (found == index.end() || fs::last_write_time(f / "metrics.json", ec) > fs::last_write_time(found->second / "metrics.json", ec)) {
      index[key] = f;
    }
  }
  return index;
}

// Runs the jobs on o.jobs threads, each `ratsim run` in-process; the first failure is rethrown
// once all have ended (the others still run). Returns the jobs whose bounds failed.
std::vector<std::string> RunLocally(const ReproduceOptions& o, const std::vector<ScenarioRuns>& suite,
                                    const std::vector<RunJob>& jobs) {
  std::mutex mutex;
  std::vector<std::string> failing;
  Progress progress("reproduce", static_cast<int64_t>(jobs.size()), o.quiet, "runs");
  RunJobPool(
      jobs.size(), o.jobs, o.stop, progress,
      [&](size_t i) {
        const RunJob& j = jobs[i];
        const ScenarioRuns& s = suite[j.scenario];
        RunOptions r;
        r.scenario = s.file;
        r.seed = j.seed;
        r.quiet = true;
        r.stop = o.stop;
        r.command_line = RunCommand(s.file, j.seed, j.folder);
        RunFolder folder(j.folder, FolderKind::kRun, {{s.file}, false});
        const json summary = RunLive(r, folder);
        WriteRunReport(folder.dir());
        folder.Commit();
        if (!summary["bounds_pass"].get<bool>()) {
          std::lock_guard<std::mutex> lock(mutex);
          failing.push_back(fmt::format("{} seed {}", s.name, j.seed));
        }
      },
      [&](size_t i) { return fmt::format("{} seed {}", suite[jobs[i].scenario].name, jobs[i].seed); });
  std::sort(failing.begin(), failing.end());
  return failing;
}

// The output folder: new, or an earlier reproduction's (its runs kept only with --resume).
void PrepareOutput(const ReproduceOptions& o) {
  // Re-tabulating an earlier reproduction in place reads its own runs.
  std::error_code same_ec;
  const bool in_place = !o.from_runs.empty() && fs::equivalent(o.from_runs, o.out, same_ec);
  CheckOutputFolder(o.out, FolderKind::kReproduction, {{o.scenarios_dir, in_place ? fs::path() : o.from_runs}, o.force});
  std::error_code ec;
  if (!o.resume && o.from_runs.empty()) fs::remove_all(o.out / "runs", ec);
  for (const char* ext : {"json", "csv", "md"}) fs::remove(o.out / fmt::format("reproduction_{}.{}", o.suite, ext), ec);
  fs::create_directories(o.out);
  MarkFolder(o.out, FolderKind::kReproduction);
}

}  // namespace

std::vector<std::uint64_t> ParseSeeds(const std::string& text) {
  if (text == "own") return {};
  std::vector<std::uint64_t> seeds;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    size_t used = 0;
    std::uint64_t v = 0;
    try {
      if (!item.empty() && item[0] != '-') v = std::stoull(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      throw InputError("--seeds: '" + item + "' is not a whole number (give e.g. 1,2,3 or own)");
    }
    seeds.push_back(v);
  }
  if (seeds.empty()) throw InputError("--seeds: give a list such as 1,2,3, or own");
  return seeds;
}

std::vector<fs::path> SuiteFiles(const std::string& suite, const fs::path& dir) {
  std::vector<fs::path> folders;
  if (suite == "ci") {
    folders = {dir / "ci", dir / "stress"};
  } else if (suite == "full") {
    folders = {dir};
  } else {
    throw InputError("reproduce: the suite is ci or full, not '" + suite + "'");
  }
  std::vector<fs::path> files;
  for (const auto& f : folders) {
    std::error_code ec;
    if (!fs::is_directory(f, ec)) throw InputError("--scenarios: " + f.string() + " is not a folder");
    std::vector<fs::path> here;
    for (const auto& e : fs::directory_iterator(f)) {
      if (e.is_regular_file() && e.path().extension() == ".yaml") here.push_back(e.path());
    }
    std::sort(here.begin(), here.end());
    files.insert(files.end(), here.begin(), here.end());
  }
  if (files.empty()) throw InputError("--scenarios: no scenario files (*.yaml) for --" + suite + " in " + dir.string());
  return files;
}

json RunReproduce(const ReproduceOptions& o) {
  if (o.out.empty() && o.from_runs.empty()) throw InputError("--out is required (or --from-runs DIR)");
  if (!o.from_runs.empty() && o.resume) throw InputError("--resume: only when running (not with --from-runs)");
  if (o.allow_missing && o.from_runs.empty()) throw InputError("--allow-missing: only with --from-runs");
  std::vector<ScenarioRuns> suite = SuiteScenarios(o);
  if (!o.out.empty()) PrepareOutput(o);

  std::vector<RunJob> todo;
  std::vector<std::string> missing;  // --allow-missing: runs not found (shown as "-")
  size_t reused = 0, total = 0;
  if (!o.from_runs.empty()) {
    const auto index = IndexRuns(o.from_runs);
    for (auto& s : suite) {
      std::vector<SeedRun> found_runs;
      for (auto& r : s.runs) {
        const auto found = index.find({s.name, r.seed});
        // The own seed is never optional: the change table and the doc test show it.
        if (found == index.end() && (!o.allow_missing || r.seed == s.own_seed)) {
          throw InputError(fmt::format("--from-runs: no run of {} at seed {} in {} (summary.json's scenario and "
                                       "random_seed)", s.name, r.seed, o.from_runs.string()));
        }
        if (found == index.end()) {
          missing.push_back(fmt::format("{} seed {}", s.name, r.seed));
          continue;
        }
        r.folder = found->second;
        found_runs.push_back(r);
        ++total;
      }
      s.runs = found_runs;
    }
  } else {
    for (size_t i = 0; i < suite.size(); ++i) {
      for (auto& r : suite[i].runs) {
        r.folder = o.out / "runs" / fmt::format("{}_s{}", suite[i].name, r.seed);
        ++total;
        if (o.resume && FinishedBy(r.folder, RunCommand(suite[i].file, r.seed, r.folder))) {
          ++reused;
          continue;
        }
        todo.push_back({i, r.seed, r.folder});
      }
    }
  }
  const std::vector<std::string> failing = RunLocally(o, suite, todo);
  if (o.stop && o.stop->load()) throw std::runtime_error("stopped before every run ended; nothing tabulated");
  for (auto& s : suite) {
    for (auto& r : s.runs) r.metrics = ReadRunMetrics(r.folder);
  }

  json out;
  std::string text = fmt::format("{} scenarios, {} runs ({} run now, {} {})\n", suite.size(), total, todo.size(),
                                 o.from_runs.empty() ? reused : total, o.from_runs.empty() ? "kept" : "read");
  if (!missing.empty()) {
    text += fmt::format("{} runs missing, shown as \"-\": ", missing.size());
    for (size_t i = 0; i < missing.size(); ++i) text += (i ? ", " : "") + missing[i];
    text += "\n";
  }
  if (!failing.empty()) {
    text += fmt::format("bounds failed in {} of the runs made now: ", failing.size());
    for (size_t i = 0; i < failing.size(); ++i) text += (i ? ", " : "") + failing[i];
    text += "\n";
  }
  if (!o.out.empty()) {
    const std::string stem = "reproduction_" + o.suite;
    WriteTextFile(o.out / (stem + ".json"), ReproductionJson(o.suite, suite).dump(2) + "\n");
    WriteTextFile(o.out / (stem + ".csv"), ReproductionCsv(suite));
    WriteTextFile(o.out / (stem + ".md"), ReproductionMarkdown(o.suite, suite));
    text += fmt::format("tables: {}\n", (o.out / (stem + ".md")).string());
  }
  if (!o.write_doc.empty()) {
    const std::string doc = ReadText(o.write_doc);
    const std::string updated = ReplaceDocRegions(doc, DocRegions(o.suite, suite), o.write_doc.string());
    if (updated != doc) WriteTextFile(o.write_doc, updated);
    text += fmt::format("{}: {}\n", o.write_doc.string(), updated != doc ? "tables replaced" : "tables unchanged");
  }
  json differences = json::array();
  if (!o.check_doc.empty()) {
    for (const auto& d : CompareDoc(ReadText(o.check_doc), o.suite, suite, o.check_doc.string())) differences.push_back(d);
    text += differences.empty() ? fmt::format("{}: the {} tables agree with these runs\n", o.check_doc.string(), o.suite)
                                : fmt::format("{}: {} differences from these runs\n", o.check_doc.string(), differences.size());
  }
  out["text"] = text;
  out["runs"] = total;
  out["bounds_failed"] = failing;
  out["doc_differences"] = differences;
  return out;
}

}  // namespace ratsim
