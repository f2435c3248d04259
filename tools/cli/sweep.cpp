#include "cli/sweep.h"

#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "common/errors.h"
#include "cli/jobs.h"
#include "common/job_pool.h"
#include "common/progress.h"
#include "cli/record.h"
#include "ratsim/text/number_text.h"
#include "report/plots.h"
#include "report/report.h"
#include "cli/run.h"
#include "common/run_folder.h"
#include "ratsim/scenarios/evaluation.h"
#include "ratsim/scenarios/scenario.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Shortest text that reads back to the same double.

double ParseNumber(const std::string& text, const std::string& spec) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v)) {
    throw InputError("--param " + spec + ": '" + text + "' is not a number");
  }
  return v;
}

std::string Csv(double v) { return std::isnan(v) ? "" : ExactNumber(v); }

// The command that runs one trial (what the local runner does in-process).
std::string TrialCommand(const fs::path& out, const SweepTrial& t, const std::vector<std::string>& fixed) {
  std::string cmd = ShellQuote(SelfExecutable().string()) + " run --replay " + ShellQuote((out / "recording").string());
  for (const auto& o : fixed) cmd += " --set " + ShellQuote(o);
  for (const auto& o : t.overrides) cmd += " --set " + ShellQuote(o);
  cmd += " --quiet --out " + ShellQuote((out / "trials" / t.name).string());
  return cmd;
}

// Every trial's parameters must be valid before anything runs (a typo fails at once).
void CheckTrialParams(const SweepOptions& o, const std::vector<SweepTrial>& trials) {
  RunOptions check;
  check.scenario = o.scenario;
  for (const auto& t : trials) {
    check.overrides = o.fixed_overrides;
    check.overrides.insert(check.overrides.end(), t.overrides.begin(), t.overrides.end());
    ResolveScenario(check);
  }
}

// The sweep folder: new, or an earlier sweep's (its trials are replaced; never other data).
void PrepareSweepFolder(const SweepOptions& o, const fs::path& out) {
  std::error_code ec;
  // A re-sweep of the folder's own recording keeps it (only trials and merged files are replaced).
  std::error_code same_ec;
  const bool own_recording = !o.recording.empty() && fs::equivalent(o.recording, out / "recording", same_ec);
  CheckOutputFolder(out, FolderKind::kSweep, {{o.scenario, own_recording ? fs::path() : o.recording}, o.force});
  fs::remove_all(out / "trials");
  for (const char* f : {"trials.csv", "sweep.json", "plan.json", "jobs.txt", "sweep.slurm"}) fs::remove(out / f, ec);
  fs::create_directories(out / "trials");
  MarkFolder(out, FolderKind::kSweep);
}

// One recording for all trials: --recording (linked as OUT/recording), else the scenario
// recorded into OUT/recording. Returns the folder the trials replay.
fs::path ProvideRecording(const SweepOptions& o, const fs::path& out) {
  fs::path recording = out / "recording";
  if (!o.recording.empty()) {
    recording = o.recording;
    if (!fs::exists(recording / "scenario.yaml")) {
      throw InputError("--recording " + o.recording.string() + ": not a recording folder (no scenario.yaml)");
    }
    if (fs::absolute(recording) != fs::absolute(out / "recording")) {
      fs::remove_all(out / "recording");
      fs::create_directory_symlink(fs::absolute(recording), out / "recording");
    }
  } else {
    RecordOptions ro;
    ro.scenario = o.scenario;
    ro.quiet = o.quiet;
    ro.command_line = o.command_line;
    ro.stop = o.stop;
    RunFolder folder(out / "recording", FolderKind::kRecording, {{o.scenario}});
    RecordScenario(ro, folder);
    folder.Commit();
  }
  return recording;
}

// plan.json: what `sweep --merge` reads back.
void WritePlan(const SweepOptions& o, const std::vector<SweepTrial>& trials, const fs::path& out) {
  json plan;
  plan["scenario"] = o.scenario.string();
  plan["command"] = o.command_line;
  plan["fixed_overrides"] = o.fixed_overrides;
  json params = json::array();
  for (const auto& p : o.params) params.push_back({{"field", p.field}, {"values", p.values}});
  plan["params"] = params;
  json list = json::array();
  for (const auto& t : trials) {
    list.push_back({{"name", t.name}, {"overrides", t.overrides}, {"group", t.group}, {"x", t.x}});
  }
  plan["trials"] = list;
  WriteTextFile(out / "plan.json", plan.dump(2) + "\n");
}

// Local: a pool of threads, each trial a replay in-process; the first failure is rethrown once
// all end.
void RunTrialsLocally(const SweepOptions& o, const std::vector<SweepTrial>& trials,
                      const fs::path& recording, const fs::path& out) {
  Progress progress("sweep", static_cast<int64_t>(trials.size()), o.quiet, "trials");
  RunJobPool(
      trials.size(), o.jobs, o.stop, progress,
      [&](size_t i) {
        RunOptions r;
        r.replay = recording;
        r.overrides = o.fixed_overrides;
        r.overrides.insert(r.overrides.end(), trials[i].overrides.begin(), trials[i].overrides.end());
        r.quiet = true;
        r.stop = o.stop;
        r.command_line = TrialCommand(out, trials[i], o.fixed_overrides);
        RunFolder folder(out / "trials" / trials[i].name, FolderKind::kRun, {{recording}});
        RunLive(r, folder);
        folder.Commit();
      },
      [&](size_t i) { return "trial " + trials[i].name; });
}

}  // namespace

SweepParam ParseSweepParam(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
    throw InputError("--param " + spec + ": expected group.field=start:stop:step or group.field=a,b,c");
  }
  SweepParam p;
  p.field = spec.substr(0, eq);
  const std::string rhs = spec.substr(eq + 1);
  if (rhs.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    size_t pos = 0;
    for (size_t c; (c = rhs.find(':', pos)) != std::string::npos; pos = c + 1) parts.push_back(rhs.substr(pos, c - pos));
    parts.push_back(rhs.substr(pos));
    if (parts.size() != 3) throw InputError("--param " + spec + ": a range is start:stop:step");
    const double a = ParseNumber(parts[0], spec), b = ParseNumber(parts[1], spec), step = ParseNumber(parts[2], spec);
    if (!(step > 0) || b < a) throw InputError("--param " + spec + ": needs start <= stop and step > 0");
    const long n = std::lround(std::floor((b - a) / step + 1e-9)) + 1;
    if (n > 10000) throw InputError("--param " + spec + ": more than 10000 values");
    // Values computed from the index (no accumulated rounding), written shortest.
    for (long i = 0; i < n; ++i) {
      const double v = a + static_cast<double>(i) * step;
      p.values.push_back(fmt::format("{}", std::round(v * 1e12) / 1e12));
    }
  } else {
    size_t pos = 0;
    for (size_t c; (c = rhs.find(',', pos)) != std::string::npos; pos = c + 1) p.values.push_back(rhs.substr(pos, c - pos));
    p.values.push_back(rhs.substr(pos));
    for (const auto& v : p.values) {
      if (v.empty()) throw InputError("--param " + spec + ": empty value in the list");
    }
  }
  return p;
}

std::vector<SweepTrial> SweepTrials(const std::vector<SweepParam>& params) {
  std::vector<SweepTrial> trials;
  if (params.empty()) return trials;
  size_t total = 1;
  for (const auto& p : params) total *= p.values.size();
  for (size_t i = 0; i < total; ++i) {
    SweepTrial t;
    t.index = static_cast<int>(i);
    t.name = fmt::format("{:03d}", i);
    size_t rest = i;
    for (size_t k = 0; k < params.size(); ++k) {
      const std::string& v = params[k].values[rest % params[k].values.size()];
      rest /= params[k].values.size();
      t.overrides.push_back(params[k].field + "=" + v);
      if (k == 0) {
        t.x = v;
      } else {
        t.group += (t.group.empty() ? "" : " ") + params[k].field + "=" + v;
      }
    }
    trials.push_back(std::move(t));
  }
  return trials;
}

json RunSweep(const SweepOptions& o, const fs::path& out) {
  if (o.params.empty()) throw InputError("sweep: give at least one --param");
  if (!o.emit.empty() && o.emit != "gnu-parallel" && o.emit != "slurm") {
    throw InputError("--emit: '" + o.emit + "' is not gnu-parallel or slurm");
  }
  const std::vector<SweepTrial> trials = SweepTrials(o.params);
  CheckTrialParams(o, trials);
  PrepareSweepFolder(o, out);
  const fs::path recording = ProvideRecording(o, out);
  WritePlan(o, trials, out);
  if (!o.emit.empty()) {
    // Absolute paths: the jobs run from wherever the runner starts them.
    const fs::path dir = fs::absolute(out);
    const std::string merge = ShellQuote(SelfExecutable().string()) + " sweep --merge " + ShellQuote(dir.string());
    std::vector<std::string> commands;
    for (const auto& t : trials) commands.push_back(TrialCommand(dir, t, o.fixed_overrides));
    return {{"text", EmitJobs(dir, "sweep", commands, o.emit, merge)}};
  }
  RunTrialsLocally(o, trials, recording, out);
  if (o.stop && o.stop->load()) throw std::runtime_error("interrupted; finished trials are in " + (out / "trials").string());
  return MergeSweep(out, o.min_precision);
}

json MergeSweep(const fs::path& out, double min_precision) {
  std::ifstream in(out / "plan.json");
  if (!in) throw InputError(out.string() + ": not a sweep folder (no plan.json)");
  json plan;
  try {
    in >> plan;
  } catch (const json::exception& e) {
    throw InputError((out / "plan.json").string() + ": " + e.what());
  }
  // recall and loop_closure_recall over delivered frames (the papers' way), each followed by the
  // same over all frames, lost revisit frames counted as misses (metrics.json coverage).
  std::string csv = "label,group,td,precision,recall,recall_all_frames,mean_error_m,template_radius_m,"
                    "loop_closure_recall,loop_closure_recall_all_frames,map_rms_error_m,experiences,templates,"
                    "trial\n";
  std::map<std::string, std::vector<scenarios::TrialPoint>> groups;
  int missing = 0;
  for (const auto& t : plan.at("trials")) {
    const std::string name = t.at("name").get<std::string>();
    std::ifstream mf(out / "trials" / name / "metrics.json");
    if (!mf) {
      ++missing;
      continue;
    }
    json m;
    try {
      mf >> m;
    } catch (const json::exception& e) {
      throw InputError((out / "trials" / name / "metrics.json").string() + ": " + e.what());
    }
    std::string label;
    for (const auto& ov : t.at("overrides")) label += (label.empty() ? "" : " ") + ov.get<std::string>();
    scenarios::TrialPoint p;
    p.label = label;
    p.precision = scenarios::MetricValue(m, "precision_recall.precision");
    p.recall = scenarios::MetricValue(m, "precision_recall.recall");
    p.mean_error_m = scenarios::MetricValue(m, "error_recall.mean_error_m");
    p.template_radius_m = scenarios::MetricValue(m, "error_recall.mean_template_radius_m");
    const std::string group = t.at("group").get<std::string>();
    groups[group].push_back(p);
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", label, group, t.at("x").get<std::string>(),
                       Csv(p.precision), Csv(p.recall), Csv(scenarios::MetricValue(m, "coverage.recall_all_frames")),
                       Csv(p.mean_error_m), Csv(p.template_radius_m),
                       Csv(scenarios::MetricValue(m, "loop_closure.recall")),
                       Csv(scenarios::MetricValue(m, "coverage.loop_closure_recall_all_frames")),
                       Csv(scenarios::MetricValue(m, "map.rms_error_m")),
                       Csv(scenarios::MetricValue(m, "map.experiences")), Csv(scenarios::MetricValue(m, "error_recall.templates")), name);
  }
  WriteTextFile(out / "trials.csv", csv);
  json summary;
  summary["trials"] = plan.at("trials").size();
  summary["missing"] = missing;
  summary["min_precision"] = min_precision;
  json by_group = json::object();
  std::string text = fmt::format("{} trials ({} missing)\n", plan.at("trials").size(), missing);
  for (const auto& [group, points] : groups) {
    const auto s = scenarios::SummarizeSweep(points, min_precision);
    by_group[group.empty() ? "all" : group] = scenarios::ToJson(s);
    text += fmt::format("{}: PR AUC {:.3f} over recall {:.3f}-{:.3f}; best recall at precision >= {:g}: {}\n",
                        group.empty() ? "all" : group, s.pr_auc, s.recall_min, s.recall_max, min_precision,
                        s.found ? fmt::format("{:.3f} ({})", s.recall_at_precision, s.best_label) : "none");
  }
  summary["groups"] = by_group;
  summary["text"] = text;
  WriteTextFile(out / "sweep.json", summary.dump(2) + "\n");
  // The sweep figures and report.html (its table of trials and groups).
  if (!groups.empty()) WriteReportFiles(out);
  return summary;
}

}  // namespace ratsim
