#include "cli/record.h"

#include <chrono>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/progress.h"
#include "cli/run.h"
#include "ratsim/scenarios/scenario_source.h"
#include "ratsim/sim/frame_log.h"

namespace ratsim {
namespace {

using nlohmann::json;

// Streams one scenario's frames into a log; returns the frame count.
int64_t RecordPhase(const scenarios::Scenario& s, const std::filesystem::path& assets,
                    const std::filesystem::path& log, const std::string& label, const RecordOptions& o,
                    bool* interrupted) {
  scenarios::SimulatedSource source = [&] {
    try {
      return scenarios::SimulatedSource(s, assets);
    } catch (const scenarios::ScenarioError& e) {
      throw InputError(e.what());
    }
  }();
  const std::string yaml = scenarios::EffectiveYaml(s);
  sim::FrameLogWriter writer(log, source.info(), json({{"scenario_yaml", yaml}, {"phase", label}}).dump());
  Progress progress("record " + s.name, source.expected_frames(), o.quiet);
  int64_t n = 0;
  while (auto f = source.Next()) {
    if (o.stop && o.stop->load()) {
      *interrupted = true;
      break;
    }
    writer.Write(*f);
    progress.Update(++n);
  }
  progress.Finish();
  writer.Close();
  return n;
}

}  // namespace

json RecordScenario(const RecordOptions& o, const RunFolder& folder) {
  RunOptions ro;
  ro.scenario = o.scenario;
  ro.world = o.world;
  ro.seed = o.seed;
  ro.duration_s = o.duration_s;
  const scenarios::Scenario s = ResolveScenario(ro);
  const auto start = std::chrono::steady_clock::now();
  bool interrupted = false;
  json out;
  out["scenario"] = s.name;
  out["command"] = o.command_line;
  int64_t total = 0;
  if (!s.after.empty()) {
    scenarios::Scenario prior;
    try {
      prior = scenarios::LoadScenario(s.after);
    } catch (const scenarios::ScenarioError& e) {
      throw InputError(e.what());
    }
    WriteTextFile(folder / "after.yaml", scenarios::EffectiveYaml(prior));
    const int64_t n = RecordPhase(prior, folder / "world" / prior.name, folder / "after.rlog", "after", o, &interrupted);
    out["after_frames"] = n;
    total += n;
  }
  WriteTextFile(folder / "scenario.yaml", scenarios::EffectiveYaml(s));
  if (!interrupted) {
    const int64_t n = RecordPhase(s, folder / "world" / s.name, folder / "frames.rlog", "main", o, &interrupted);
    out["frames"] = n;
    total += n;
  }
  out["interrupted"] = interrupted;
  std::uintmax_t bytes = 0;
  for (const char* f : {"frames.rlog", "after.rlog"}) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(folder / f, ec);
    if (!ec) bytes += size;
  }
  out["bytes"] = bytes;
  WriteTextFile(folder / "recording.json", out.dump(2) + "\n");
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out["text"] = fmt::format("{}{} frames recorded, {:.1f} MB ({:.0f} kB per frame), {:.1f} frames/s\n",
                            interrupted ? "interrupted: " : "", total, double(bytes) / 1e6,
                            total ? double(bytes) / 1e3 / double(total) : 0.0,
                            elapsed > 0 ? double(total) / elapsed : 0.0);
  return out;
}

}  // namespace ratsim
