#include "cli/batch.h"

#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "common/errors.h"
#include "cli/export.h"
#include "cli/jobs.h"
#include "common/job_pool.h"
#include "common/progress.h"
#include "common/run_folder.h"
#include "ratsim/scenarios/scenario.h"

namespace ratsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Job {
  std::string name;
  fs::path scenario_file;  // effective, in DIR/scenarios
};

[[noreturn]] void Fail(const fs::path& file, const YAML::Node& n, const std::string& what) {
  const auto m = n.Mark();
  throw InputError(m.line >= 0 ? fmt::format("{}:{}:{}: {}", file.string(), m.line + 1, m.column + 1, what)
                               : file.string() + ": " + what);
}

// The manifest's settings, every check on them done.
struct Manifest {
  YAML::Node doc;
  std::string format;
  std::vector<std::uint64_t> seeds;                            // empty: each scenario's own
  std::vector<std::pair<std::string, std::string>> variants;  // name, overlay YAML
};

YAML::Node LoadManifest(const fs::path& manifest) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(manifest.string());
  } catch (const YAML::BadFile&) {
    throw InputError(manifest.string() + ": cannot read the manifest");
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed YAML: {}", manifest.string(), e.mark.line + 1,
                                 e.mark.column + 1, e.msg));
  }
  try {
    scenarios::RejectDuplicateKeys(doc, manifest.string());
  } catch (const scenarios::ScenarioError& e) {
    throw InputError(e.what());
  }
  return doc;
}

std::vector<std::uint64_t> ManifestSeeds(const fs::path& manifest, YAML::Node doc) {
  std::vector<std::uint64_t> seeds;
  if (!doc["seeds"]) return seeds;
  if (!doc["seeds"].IsSequence()) Fail(manifest, doc["seeds"], "seeds: a list of whole numbers");
  for (const auto& s : doc["seeds"]) {
    try {
      seeds.push_back(s.as<std::uint64_t>());
    } catch (const YAML::Exception&) {
      Fail(manifest, s, "seeds: '" + s.as<std::string>() + "' is not a whole number");
    }
  }
  return seeds;
}

std::vector<std::pair<std::string, std::string>> ManifestVariants(const fs::path& manifest,
                                                                 YAML::Node doc) {
  std::vector<std::pair<std::string, std::string>> variants;
  if (doc["variants"]) {
    if (!doc["variants"].IsMap()) Fail(manifest, doc["variants"], "variants: a mapping name: {scenario fields}");
    for (const auto& kv : doc["variants"]) {
      YAML::Emitter e;
      e << kv.second;
      variants.emplace_back(kv.first.as<std::string>(), e.c_str());
    }
  }
  if (variants.empty()) variants.emplace_back("default", "{}");
  return variants;
}

// Checked in the order the errors are reported: file, keys, format, scenarios, seeds, variants.
Manifest ReadManifest(const fs::path& manifest) {
  Manifest m;
  m.doc = LoadManifest(manifest);
  YAML::Node& doc = m.doc;
  if (!doc.IsMap()) throw InputError(manifest.string() + ": a manifest is a mapping (format, scenarios, seeds, variants)");
  for (const auto& kv : doc) {
    const std::string k = kv.first.as<std::string>();
    if (k != "format" && k != "scenarios" && k != "seeds" && k != "variants") {
      Fail(manifest, kv.first, k + ": unknown key (known: format, scenarios, seeds, variants)");
    }
  }
  m.format = doc["format"] ? doc["format"].as<std::string>() : "tum";
  if (!doc["scenarios"] || !doc["scenarios"].IsSequence() || doc["scenarios"].size() == 0) {
    Fail(manifest, doc, "scenarios: a non-empty list of scenario files");
  }
  m.seeds = ManifestSeeds(manifest, doc);
  m.variants = ManifestVariants(manifest, doc);
  return m;
}

// Writes DIR/scenarios/<scenario>_s<seed>_<variant>.yaml for every combination, each parsed and
// validated before anything runs.
std::vector<Job> WriteJobScenarios(const fs::path& manifest_file, const Manifest& m,
                                   const fs::path& out) {
  std::vector<Job> jobs;
  for (const auto& f : m.doc["scenarios"]) {
    const fs::path file = manifest_file.parent_path() / f.as<std::string>();
    scenarios::Scenario base;
    try {
      base = scenarios::LoadScenario(file);
    } catch (const scenarios::ScenarioError& e) {
      throw InputError(e.what());
    }
    const std::vector<std::uint64_t> ss = m.seeds.empty() ? std::vector<std::uint64_t>{base.random_seed} : m.seeds;
    for (const std::uint64_t seed : ss) {
      for (const auto& [vname, overlay] : m.variants) {
        scenarios::Scenario s;
        try {
          s = scenarios::OverlayScenario(base, overlay, manifest_file.string() + ": variants." + vname);
        } catch (const scenarios::ScenarioError& e) {
          throw InputError(e.what());
        }
        s.random_seed = seed;
        s.name = fmt::format("{}_s{}_{}", base.name, seed, vname);
        Job j{s.name, out / "scenarios" / (s.name + ".yaml")};
        WriteTextFile(j.scenario_file, scenarios::EffectiveYaml(s));
        jobs.push_back(j);
      }
    }
  }
  return jobs;
}

// The command that makes one dataset (what the local runner does in-process).
std::string ExportCommand(const fs::path& out, const std::string& format, const Job& j) {
  return fmt::format("{} export {} --format {} --quiet --out {}", ShellQuote(SelfExecutable().string()),
                     ShellQuote(j.scenario_file.string()), format,
                     ShellQuote((out / "datasets" / j.name).string()));
}

// A pool of threads, each job an export in-process; the first failure is rethrown once all end.
void ExportLocally(const BatchOptions& o, const std::vector<Job>& jobs, const std::string& format,
                   const fs::path& out) {
  Progress progress("batch", static_cast<int64_t>(jobs.size()), o.quiet, "datasets");
  RunJobPool(
      jobs.size(), o.jobs, o.stop, progress,
      [&](size_t i) {
        ExportCommandOptions e;
        e.source = jobs[i].scenario_file;
        e.format = format;
        e.out = out / "datasets" / jobs[i].name;
        e.quiet = true;
        e.stop = o.stop;
        e.command_line = ExportCommand(out, format, jobs[i]);
        RunExport(e);
      },
      [&](size_t i) { return jobs[i].name; });
}

}  // namespace

json RunBatch(const BatchOptions& o, const fs::path& out) {
  const Manifest m = ReadManifest(o.manifest);

  CheckOutputFolder(out, FolderKind::kBatch, {{o.manifest}, o.force});
  fs::create_directories(out / "scenarios");
  fs::create_directories(out / "datasets");
  MarkFolder(out, FolderKind::kBatch);

  const std::vector<Job> jobs = WriteJobScenarios(o.manifest, m, out);
  if (!o.emit.empty()) {
    // Absolute paths: the jobs run from wherever the runner starts them.
    const fs::path dir = fs::absolute(out);
    std::vector<std::string> commands;
    for (Job j : jobs) {
      j.scenario_file = fs::absolute(j.scenario_file);
      commands.push_back(ExportCommand(dir, m.format, j));
    }
    return {{"datasets", jobs.size()}, {"text", EmitJobs(dir, "batch", commands, o.emit, "")}};
  }
  ExportLocally(o, jobs, m.format, out);
  return {{"datasets", jobs.size()},
          {"text", fmt::format("{} datasets ({}) in {}\n", jobs.size(), m.format, (out / "datasets").string())}};
}

}  // namespace ratsim
