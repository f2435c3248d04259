// ratsim: one executable, one subcommand per job. Exit codes: 0 success, 2 bad input, 1 failure.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cli/batch.h"
#include "common/errors.h"
#include "cli/export.h"
#include "cli/record.h"
#include "cli/sweep.h"
#include "cli/render.h"
#include "report/report.h"
#include "cli/run.h"
#include "cli/replay.h"
#include "cli/reproduce.h"
#include "common/run_folder.h"
#include "ratslam/io/params_json.h"
#include "sample/sample_sequence.h"

namespace {

namespace fs = std::filesystem;

// SIGINT (Ctrl-C) and SIGTERM (timeout, Slurm, systemd) end a long command after its current
// frame: what was done is written, and the exit code is 128 + the signal. A second one stops at once.
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
void OnStopSignal(int sig) {
  if (g_signal != 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal = sig;
  g_stop = true;
}
void StopOnSignals() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
}

std::string JoinArgs(int argc, char** argv) {
  std::string s = "ratsim";
  for (int i = 1; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}

// The figures and report.html of a finished run. A failure fails the command, so no run folder
// without its figures is ever moved into place.
void Report(const ratsim::RunFolder& folder) { ratsim::WriteRunReport(folder.dir()); }

std::vector<fs::path> Paths(std::initializer_list<std::string> texts) {
  std::vector<fs::path> out;
  for (const std::string& t : texts) {
    if (!t.empty()) out.emplace_back(t);
  }
  return out;
}

// Ranges of the numeric options (docs/reliability.md): no option can ask for unbounded work.
const CLI::Range kFrameCount(-1.0, 1e12);  // -1: all
const CLI::Range kDuration(0.0, 1e6);      // simulated seconds (11.6 days)
const CLI::Range kJobs(0, 256);            // 0: one per core

constexpr const char* kForceHelp =
    "replace a ratsim folder of another kind (never one that holds this command's input)";

// What a subcommand does once its options are parsed; returns the exit code.
using Action = std::function<int()>;
// The command line, recorded in summaries (JoinArgs).
struct Context { int argc; char** argv; };
using Commands = std::vector<std::pair<CLI::App*, Action>>;

// The exit code of a command that ran to its end: 128 + the signal if one stopped it early.
int Finished() { return g_signal != 0 ? 128 + g_signal : 0; }

struct ReplayArgs {
  ratsim::ReplayOptions ro;
  std::string input, out, odometry, groundtruth, load_state;
  std::vector<std::string> params_files;
  bool demo = false, force = false;
  uint64_t seed = 1;
  double tolerance_m = 5;
  CLI::Option* tolerance = nullptr;
};

int Replay(ReplayArgs& a, const Context& c) {
  ratsim::ReplayOptions& ro = a.ro;
  if (a.demo == !a.input.empty()) {
    throw ratsim::InputError("replay: give either INPUT or --demo");
  }
  ro.command_line = JoinArgs(c.argc, c.argv);
  for (const auto& p : a.params_files) ro.params_files.emplace_back(p);
  if (!a.odometry.empty()) ro.odometry = a.odometry;
  if (!a.groundtruth.empty()) ro.groundtruth = a.groundtruth;
  if (!a.load_state.empty()) ro.load_state = a.load_state;
  if (a.tolerance->count() > 0) ro.tolerance_m = a.tolerance_m;
  ro.stop = &g_stop;
  StopOnSignals();
  ratsim::OutputRules rules{Paths({a.input, a.odometry, a.groundtruth, a.load_state}), a.force};
  for (const auto& p : a.params_files) rules.inputs.emplace_back(p);
  ratsim::RunFolder folder(a.out, ratsim::FolderKind::kRun, rules);
  if (a.demo) {
    ratsim::SampleOptions demo_options;
    demo_options.seed = a.seed;
    const fs::path dir = folder / "input";
    ratsim::WriteSample(demo_options, dir);
    ro.input = dir / "images";
    ro.input_label = fmt::format("built-in sample (seed {}), written to input/", a.seed);
    ro.groundtruth = dir / "groundtruth.txt";
    ro.params_files.insert(ro.params_files.begin(), dir / "params.json");
  } else {
    ro.input = a.input;
  }
  const auto summary = ratsim::RunReplay(ro, folder);
  Report(folder);
  folder.Commit();
  std::cout << summary["text"].get<std::string>() << "run folder: " << a.out << "\n";
  return Finished();
}

void AddReplay(CLI::App& app, const Context& c, Commands* commands) {
  auto a = std::make_shared<ReplayArgs>();
  ratsim::ReplayOptions& ro = a->ro;
  auto* replay = app.add_subcommand(
      "replay",
      "Run RatSLAM on an image folder (sorted by name), a video file, a TUM RGB-D, EuRoC, KITTI "
      "odometry or ratsim folder export (images, timestamps and ground truth from its files), or a ROS 1 "
      "bag (an image topic, with odometry and ground truth topics)");
  replay->add_option("input", a->input,
                     "image folder, video file, TUM RGB-D folder (rgb.txt), EuRoC folder (mav0/), KITTI "
                     "odometry sequence (times.txt, image_0/), ratsim `export --format folder` (timeline.csv), "
                     "ROS bag (FILE.bag, or a folder holding data.bag)");
  replay->footer(
      "A ratsim export (any of these formats) is scored by its own evaluation.json and timeline.csv "
      "(laps, exact times, vehicle poses): replayed with its slam_params.json it gives the live run's "
      "metrics.json byte for byte (its README gives the command; docs/datasets.md). A ROS bag from "
      "elsewhere (St Lucia, iRat): ratsim replay stlucia.bag --image-topic /camera/image/compressed "
      "--preset road --out runs/stlucia.");
  replay->add_flag("--demo", a->demo,
                   "generate the built-in sample sequence (two laps of a synthetic arena) into "
                   "OUT/input and replay it against its ground truth");
  replay->add_option("--seed", a->seed, "seed of the --demo sequence")->default_val(1);
  replay->add_option("--out", a->out, "run folder to write (replaced if it holds an earlier run)")
      ->required();
  replay->add_option("--odometry", a->odometry,
                     "odometry CSV (timestamp_s,translation_m,rotation_rad per frame); replaces "
                     "visual odometry");
  replay->add_option("--groundtruth", a->groundtruth,
                     "ground truth trajectory, TUM format (default for a dataset folder: its own)");
  replay->add_option("--image-topic", ro.image_topic,
                     "ROS bag: sensor_msgs/Image or CompressedImage topic (default: the bag's only image topic)");
  replay->add_option("--odometry-topic", ro.odometry_topic,
                     "ROS bag: nav_msgs/Odometry topic, turned into the motion between images; replaces visual "
                     "odometry");
  replay->add_option("--groundtruth-topic", ro.groundtruth_topic,
                     "ROS bag: ground truth topic (nav_msgs/Odometry, geometry_msgs/PoseStamped or "
                     "TransformStamped; nearest within 0.02 s)");
  replay->add_option("--preset", ro.preset,
                     "parameter preset: aerial (Milford et al. 2011) or road (Milford & Wyeth 2010)")
      ->default_val("aerial");
  replay->add_option("--params", a->params_files, "JSON parameter file(s), applied after the preset");
  replay->add_option("--set", ro.overrides, "override one parameter: group.field=value (repeatable)");
  replay->add_option("--rate", ro.rate_hz, "frame rate for timestamps of folders without them, Hz")
      ->default_val(10)->check(CLI::Range(0.001, 10000.0));
  replay->add_option("--max-frames", ro.max_frames, "stop after N frames")->default_val(-1)->check(kFrameCount);
  replay->add_option("--load-state", a->load_state, "continue from a saved map_state.bin");
  a->tolerance = replay->add_option(
      "--tolerance", a->tolerance_m,
      "recall error above which a recall is false, metres (default 5; a ratsim export: its evaluation.json)")
      ->check(CLI::Range(1e-6, 1e6));
  replay->add_flag("--quiet", ro.quiet, "no progress bar");
  replay->add_flag("--profile", ro.profile, "write profile.csv: wall time, CPU time (simulation, SLAM and its stages) and resident memory per frame");
  replay->add_flag("--force", a->force, kForceHelp);
  commands->emplace_back(replay, [a, c] { return Replay(*a, c); });
}

void AddSample(CLI::App& app, const Context&, Commands* commands) {
  struct Args { ratsim::SampleOptions so; std::string out; bool force = false; };
  auto a = std::make_shared<Args>();
  auto* sample = app.add_subcommand(
      "sample", "Write the built-in synthetic image sequence (images, ground truth, odometry)");
  sample->add_option("--out", a->out, "folder to write")->required();
  sample->add_option("--seed", a->so.seed, "random seed")->default_val(1);
  sample->add_option("--laps", a->so.laps, "laps of the route")->default_val(2)->check(CLI::Range(1, 100));
  sample->add_flag("--force", a->force, kForceHelp);
  commands->emplace_back(sample, [a] {
    ratsim::RunFolder folder(a->out, ratsim::FolderKind::kSample, {{}, a->force});
    const auto s = ratsim::WriteSample(a->so, folder.dir());
    folder.Commit();
    std::cout << fmt::format("{} frames, {:.0f} m ({} laps of {:.0f} m) written to {}\n", s.frames,
                             s.route_length_m, a->so.laps, s.lap_length_m, a->out);
    return Finished();
  });
}

struct RunArgs {
  ratsim::RunOptions rno;
  std::string out, scenario, replay;
  uint64_t seed = 0;
  double duration = 0;
  CLI::Option *seed_opt = nullptr, *duration_opt = nullptr;
  bool check = false, force = false;
};

int Run(RunArgs& a, const Context& c) {
  ratsim::RunOptions& rno = a.rno;
  rno.command_line = JoinArgs(c.argc, c.argv);
  rno.scenario = a.scenario;
  rno.replay = a.replay;
  if (*a.seed_opt) rno.seed = a.seed;
  if (*a.duration_opt) rno.duration_s = a.duration;
  rno.stop = &g_stop;
  StopOnSignals();
  ratsim::RunFolder folder(a.out, ratsim::FolderKind::kRun, {Paths({a.scenario, a.replay}), a.force});
  const auto summary = ratsim::RunLive(rno, folder);
  Report(folder);
  folder.Commit();
  std::cout << summary["text"].get<std::string>() << "run folder: " << a.out << "\n";
  if (g_signal != 0) return 128 + g_signal;
  if (a.check && !summary["bounds_pass"].get<bool>()) return 1;
  return Finished();
}

void AddRun(CLI::App& app, const Context& c, Commands* commands) {
  auto a = std::make_shared<RunArgs>();
  ratsim::RunOptions& rno = a->rno;
  auto* run = app.add_subcommand(
      "run", "Simulate a scenario and run RatSLAM on it live (default: the built-in park flight)");
  run->add_option("scenario", a->scenario, "scenario file (YAML, see docs/scenarios.md)");
  run->add_option("--replay", a->replay, "run slam on a recording folder (ratsim record) instead of simulating");
  run->add_option("--world", rno.world, "without a scenario file: the defaults of park, suburb, lab or campus");
  run->add_option("--out", a->out, "run folder to write (replaced if it holds an earlier run)")
      ->required();
  a->seed_opt = run->add_option("--seed", a->seed, "random_seed: route variation, faults, noise");
  a->duration_opt =
      run->add_option("--duration", a->duration, "simulated seconds once under way (replaces run.laps)")
          ->check(kDuration);
  run->add_option("--camera", rno.camera, "camera for templates and VO (default: the scenario's)");
  run->add_flag("--wheel-odometry", rno.wheel_odometry,
                "use the simulator's (noisy) odometry instead of visual odometry");
  run->add_option("--system", rno.system,
                  "system under test: ratslam (RatSLAM) or seqslam (the sequence-matching baseline, docs/seqslam.md)")
      ->default_val("ratslam")
      ->check(CLI::IsMember({"ratslam", "seqslam"}));
  run->add_option("--set", rno.overrides, "override one slam parameter: group.field=value (repeatable)");
  run->add_option("--max-frames", rno.max_frames, "stop after N simulated frames")->default_val(-1)->check(kFrameCount);
  run->add_flag("--check", a->check, "exit 1 when a bound of the scenario fails");
  run->add_flag("--quiet", rno.quiet, "no progress bar");
  run->add_flag("--profile", rno.profile, "write profile.csv: wall time, CPU time (simulation, SLAM and its stages) and resident memory per frame");
  run->add_option("--prefetch-frames", rno.prefetch_frames,
                  "frames simulated ahead on a thread of their own while the system works (0: none; "
                  "the outputs are the same; that thread draws every camera itself, as render.threads 1)")
      ->default_val(0)
      ->check(CLI::Range(0, 8));
  run->add_flag("--mcap", rno.mcap,
                "write run.mcap for Foxglove: the sensor topics, and per frame the template decision, "
                "the experience map and the pose estimate (docs/datasets.md)");
  run->add_flag("--force", a->force, kForceHelp);
  commands->emplace_back(run, [a, c] { return Run(*a, c); });
}

void AddRecord(CLI::App& app, const Context& c, Commands* commands) {
  struct Args {
    ratsim::RecordOptions rco;
    std::string out, scenario;
    uint64_t seed = 0;
    double duration = 0;
    CLI::Option *seed_opt = nullptr, *duration_opt = nullptr;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  auto* record = app.add_subcommand(
      "record", "Simulate a scenario and store its whole sensor stream for `run --replay` and `export`");
  record->add_option("scenario", a->scenario, "scenario file (default: the built-in park flight)");
  record->add_option("--world", a->rco.world, "without a scenario file: the defaults of park, suburb, lab or campus");
  record->add_option("--out", a->out, "recording folder to write (replaced if it holds an earlier one)")
      ->required();
  a->seed_opt = record->add_option("--seed", a->seed, "random_seed of the scenario");
  a->duration_opt =
      record->add_option("--duration", a->duration, "simulated seconds once under way")->check(kDuration);
  record->add_flag("--quiet", a->rco.quiet, "no progress bar");
  record->add_flag("--force", a->force, kForceHelp);
  commands->emplace_back(record, [a, c] {
    a->rco.command_line = JoinArgs(c.argc, c.argv);
    a->rco.scenario = a->scenario;
    if (*a->seed_opt) a->rco.seed = a->seed;
    if (*a->duration_opt) a->rco.duration_s = a->duration;
    a->rco.stop = &g_stop;
    StopOnSignals();
    ratsim::RunFolder folder(a->out, ratsim::FolderKind::kRecording, {Paths({a->scenario}), a->force});
    const auto r = ratsim::RecordScenario(a->rco, folder);
    folder.Commit();
    std::cout << r["text"].get<std::string>() << "recording: " << a->out << "\n";
    return Finished();
  });
}

void AddSweep(CLI::App& app, const Context& c, Commands* commands) {
  struct Args {
    ratsim::SweepOptions swo;
    std::string out, scenario, recording, merge;
    std::vector<std::string> params;
  };
  auto a = std::make_shared<Args>();
  ratsim::SweepOptions& swo = a->swo;
  auto* sweep = app.add_subcommand(
      "sweep", "Run a grid of slam parameters over one recording of a scenario, with the papers' figures");
  sweep->add_option("scenario", a->scenario, "scenario file (default: the built-in park flight)");
  sweep->add_option("--out", a->out, "sweep folder to write");
  sweep->add_option("--param", a->params,
                    "swept parameter: group.field=start:stop:step or group.field=a,b,c (repeatable; the "
                    "first is the curve's x, the others make groups)");
  sweep->add_option("--set", swo.fixed_overrides, "fixed parameter for every trial: group.field=value");
  sweep->add_option("--recording", a->recording, "reuse a recording folder instead of recording");
  sweep->add_option("--jobs", swo.jobs, "local trials at once (default: one per core)")->default_val(0)->check(kJobs);
  sweep->add_option("--emit", swo.emit, "write job lists instead of running: gnu-parallel or slurm");
  sweep->add_option("--merge", a->merge, "merge the trial folders of a sweep folder (after --emit)");
  sweep->add_option("--min-precision", swo.min_precision, "precision floor for 'best recall'")
      ->default_val(0.99)->check(CLI::Range(0.0, 1.0));
  sweep->add_flag("--quiet", swo.quiet, "no progress bar");
  sweep->add_flag("--force", swo.force, kForceHelp);
  commands->emplace_back(sweep, [a, c] {
    if (!a->merge.empty()) {
      const auto r = ratsim::MergeSweep(a->merge, a->swo.min_precision);
      std::cout << r["text"].get<std::string>() << "sweep folder: " << a->merge << "\n";
      return 0;
    }
    if (a->out.empty()) throw ratsim::InputError("--out is required (or --merge DIR)");
    a->swo.command_line = JoinArgs(c.argc, c.argv);
    a->swo.scenario = a->scenario;
    a->swo.recording = a->recording;
    for (const auto& p : a->params) a->swo.params.push_back(ratsim::ParseSweepParam(p));
    a->swo.stop = &g_stop;
    StopOnSignals();
    const auto r = ratsim::RunSweep(a->swo, a->out);
    std::cout << r["text"].get<std::string>() << "sweep folder: " << a->out << "\n";
    return Finished();
  });
}

void AddExport(CLI::App& app, const Context& c, Commands* commands) {
  struct Args { ratsim::ExportCommandOptions exo; std::string source, out; };
  auto a = std::make_shared<Args>();
  ratsim::ExportCommandOptions& exo = a->exo;
  auto* exp = app.add_subcommand(
      "export", "Write a dataset (TUM RGB-D, EuRoC, KITTI odometry, folders, ROS 1 bag, MCAP) from a recording or a scenario");
  exp->add_option("source", a->source,
                  "recording folder (ratsim record) or scenario file (simulated live); default: the built-in park flight");
  exp->add_option("--format", exo.format,
                  "tum, euroc, kitti, folder, rosbag (DIR/data.bag), mcap (data.mcap for Foxglove) or rpg (from a run folder)")
      ->default_val("tum");
  exp->footer("--format rpg takes a run folder (ratsim run or replay) as the source and writes "
              "rpg_trajectory_evaluation's stamped_groundtruth.txt, stamped_traj_estimate.txt (the final "
              "map's trajectory_final.txt) and eval_cfg.yaml.");
  exp->add_option("--out", a->out, "dataset folder to write (replaced if it holds an earlier export)")->required();
  exp->add_option("--camera", exo.cameras, "camera(s) to export, the first the primary (default: the format's choice)");
  exp->add_flag("--quiet", exo.quiet, "no progress bar");
  exp->add_flag("--force", exo.force, kForceHelp);
  commands->emplace_back(exp, [a, c] {
    a->exo.command_line = JoinArgs(c.argc, c.argv);
    a->exo.source = a->source;
    a->exo.out = a->out;
    a->exo.stop = &g_stop;
    StopOnSignals();
    const auto r = ratsim::RunExport(a->exo);
    std::cout << r["text"].get<std::string>() << "dataset: " << a->out << "\n";
    return Finished();
  });
}

void AddBatch(CLI::App& app, const Context&, Commands* commands) {
  struct Args { ratsim::BatchOptions bao; std::string manifest, out; };
  auto a = std::make_shared<Args>();
  ratsim::BatchOptions& bao = a->bao;
  auto* batch = app.add_subcommand(
      "batch", "Generate many datasets from a manifest of scenarios x seeds x variants (see docs/datasets.md)");
  batch->add_option("manifest", a->manifest, "manifest file (YAML)")->required();
  batch->add_option("--out", a->out, "batch folder to write")->required();
  batch->add_option("--jobs", bao.jobs, "local exports at once (default: one per core)")->default_val(0)->check(kJobs);
  batch->add_option("--emit", bao.emit, "write job lists instead of running: gnu-parallel or slurm");
  batch->add_flag("--quiet", bao.quiet, "no progress bar");
  batch->add_flag("--force", bao.force, kForceHelp);
  commands->emplace_back(batch, [a] {
    a->bao.manifest = a->manifest;
    a->bao.stop = &g_stop;
    StopOnSignals();
    const auto r = ratsim::RunBatch(a->bao, a->out);
    std::cout << r["text"].get<std::string>();
    return Finished();
  });
}

void AddReproduce(CLI::App& app, const Context&, Commands* commands) {
  struct Args {
    ratsim::ReproduceOptions rpo;
    bool ci = false, full = false;
    std::string out, scenarios = "scenarios", seeds = "1,2,3", from_runs, write_doc, check_doc;
  };
  auto a = std::make_shared<Args>();
  ratsim::ReproduceOptions& rpo = a->rpo;
  auto* rep = app.add_subcommand(
      "reproduce", "Run every scenario of a suite for several seeds and write the tables of docs/reproduction.md");
  auto* ci = rep->add_flag("--ci", a->ci, "the CI suite: scenarios/ci/*.yaml and scenarios/stress/*.yaml");
  auto* full = rep->add_flag("--full", a->full, "the full-size scenarios, scenarios/*.yaml (hours)");
  ci->excludes(full);
  rep->add_option("--out", a->out, "reproduction folder to write: runs/NAME_sSEED and reproduction_SUITE.{json,csv,md}");
  rep->add_option("--seeds", a->seeds,
                  "seeds to run each scenario at, comma-separated; each scenario's own random_seed is added; "
                  "'own': that alone")
      ->default_val("1,2,3");
  rep->add_option("--scenarios", a->scenarios, "the folder holding the suites (ci/, stress/, *.yaml)")
      ->default_val("scenarios");
  rep->add_option("--jobs", rpo.jobs, "runs at once (default: one per core)")->default_val(0)->check(kJobs);
  rep->add_option("--from-runs", a->from_runs,
                  "read finished run folders in DIR (or DIR/runs) instead of running, matched by summary.json's "
                  "scenario and random_seed");
  rep->add_option("--write-doc", a->write_doc,
                  "replace the tables between the suite's marker lines (<!-- reproduce:SUITE begin --> ... end, "
                  "reproduce:SUITE-seeds) of this Markdown file");
  rep->add_option("--check-doc", a->check_doc,
                  "exit 1 when this Markdown file's tables differ from what these runs regenerate");
  rep->add_flag("--allow-missing", rpo.allow_missing,
                "with --from-runs: show a seed's missing run as '-' (each scenario's own seed must be there)");
  rep->add_flag("--resume", rpo.resume, "keep the finished runs of an earlier reproduce into --out (same command)");
  rep->add_flag("--quiet", rpo.quiet, "no progress bar");
  rep->add_flag("--force", rpo.force, kForceHelp);
  rep->footer(
      "Each run is what `ratsim run FILE --seed N --quiet --out OUT/runs/NAME_sN` writes (the seed replaces the "
      "scored scenario's random_seed; a scenario named by after: runs first with its own). The same seeds give the "
      "same bytes, timing.json and report.html aside. The CI test scenario.reproduction_doc checks docs/"
      "reproduction.md against the scenario tests' own-seed runs (--from-runs --seeds own --check-doc).");
  commands->emplace_back(rep, [a] {
    if (a->ci == a->full) throw ratsim::InputError("give --ci or --full");
    a->rpo.suite = a->ci ? "ci" : "full";
    a->rpo.seeds = ratsim::ParseSeeds(a->seeds);
    a->rpo.scenarios_dir = a->scenarios;
    a->rpo.out = a->out;
    a->rpo.from_runs = a->from_runs;
    a->rpo.write_doc = a->write_doc;
    a->rpo.check_doc = a->check_doc;
    a->rpo.stop = &g_stop;
    StopOnSignals();
    const auto r = ratsim::RunReproduce(a->rpo);
    std::cout << r["text"].get<std::string>();
    for (const auto& d : r["doc_differences"]) std::cerr << d.get<std::string>() << "\n";
    if (g_signal != 0) return 128 + g_signal;
    return r["doc_differences"].empty() ? 0 : 1;
  });
}

void AddRender(CLI::App& app, const Context&, Commands* commands) {
  struct Args { ratsim::RenderOptions rdo; std::string out; bool force = false; };
  auto a = std::make_shared<Args>();
  ratsim::RenderOptions& rdo = a->rdo;
  auto* render = app.add_subcommand(
      "render", "Render one sample of every camera and range sensor of a world, and a top view");
  render->add_option("world", rdo.world, "park, suburb, lab or campus")->required();
  render->add_option("--out", a->out, "folder to write (replaced if it holds an earlier render)")
      ->required();
  render->add_option("--seed", rdo.seed,
                     "world seed: geometry, textures and route (0, as in every shipped scenario's world.seed)")
      ->default_val(0);
  render->add_option("--variant", rdo.variant, "world variant (park: aliased; suburb: day1, weeks_later)");
  render->add_option("--at", rdo.at_s, "simulated time of the sample, s (default: under way)")->check(kDuration);
  render->add_option("--top-view-px", rdo.top_view_px, "size of the top view")
      ->default_val(1000)->check(CLI::Range(64, 8000));
  render->add_flag("--shadows", rdo.shadows, "render shadows");
  render->add_flag("--force", a->force, kForceHelp);
  render->add_option("--render-backend", rdo.render_backend,
                     "osmesa or egl (default: $RATSIM_RENDER_BACKEND, else osmesa)")
      ->check(CLI::IsMember({"osmesa", "egl"}));
  commands->emplace_back(render, [a] {
    ratsim::RunFolder folder(a->out, ratsim::FolderKind::kRender, {{}, a->force});
    const auto r = ratsim::RunRender(a->rdo, folder);
    folder.Commit();
    std::cout << fmt::format("{}: {} geoms, sample at t = {:.1f} s took {:.1f} s; written to {}\n",
                             a->rdo.world, r["geoms"].get<int>(), r["time_s"].get<double>(),
                             r["sample_wall_s"].get<double>(), a->out);
    return Finished();
  });
}

void AddReport(CLI::App& app, const Context&, Commands* commands) {
  auto folder = std::make_shared<std::string>();
  auto* report = app.add_subcommand(
      "report", "Rewrite a run folder's figures (plots/) and its self-contained report.html");
  report->add_option("run_folder", *folder, "run folder (run, replay) or sweep folder (sweep, sweep --merge)")
      ->required();
  report->footer(
      "Writes plots/trajectory.png, templates.png, recall_error.png, template_graph.png and "
      "report.html (figures, metrics and sample frames embedded; see docs/report.md). A sweep "
      "folder's trials.csv gives the sweep figures and the table of trials instead.");
  commands->emplace_back(report, [folder] {
    const fs::path page = ratsim::WriteRunReport(*folder);
    std::cout << "report: " << page.string() << "\n";
    return Finished();
  });
}

void AddParams(CLI::App& app, const Context&, Commands* commands) {
  struct Args { std::string preset_name = "aerial"; bool as_json = false; };
  auto a = std::make_shared<Args>();
  auto* params = app.add_subcommand("params", "Print a preset's parameters with their meaning");
  params->add_option("--preset", a->preset_name, "aerial or road")->default_val("aerial");
  params->add_flag("--json", a->as_json, "print JSON instead of text");
  commands->emplace_back(params, [a] {
    const auto p = ratslam::PresetByName(a->preset_name);
    std::cout << (a->as_json ? ratslam::ToJson(p).dump(2) + "\n" : ratslam::ToText(p));
    return Finished();
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ratsim: simulation-in-the-loop testbed for appearance-based RatSLAM"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ratsim 0.1.0");
  const Context c{argc, argv};
  Commands commands;
  for (auto add : {AddReplay, AddSample, AddRun, AddRecord, AddSweep, AddExport, AddBatch,
                   AddReproduce, AddRender, AddReport, AddParams}) {
    add(app, c, &commands);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // One line, naming the subcommand and where to look, instead of CLI11's two.
    std::string where = "ratsim";
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      if (argc > 1 && sub->get_name() == argv[1]) where += std::string(" ") + argv[1];
    }
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", where.c_str(), e.what(), where.c_str());
    return 2;
  }

  const std::string name = app.get_subcommands().front()->get_name();
  try {
    for (const auto& [sub, action] : commands) {
      if (*sub) return action();
    }
  } catch (const ratsim::InputError& e) {
    std::fprintf(stderr, "ratsim %s: error: %s\n", name.c_str(), e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "ratsim %s: error: %s\n", name.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ratsim %s: %s: %s\n", name.c_str(),
                 g_signal != 0 ? "interrupted" : "failed", e.what());
    return g_signal != 0 ? 128 + g_signal : 1;
  }
  return Finished();
}
