#include "cli/run.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "cli/errors.h"
#include "cli/progress.h"
#include "cli/run_recorder.h"
#include "cli/world_setups.h"
#include "ratslam/io/params_json.h"

namespace ratsim {

using nlohmann::json;

json RunLive(const RunOptions& o, const RunFolder& folder) {
  if (!(o.duration_s > 0) || !std::isfinite(o.duration_s)) {
    throw InputError("--duration: must be a positive number of seconds");
  }
  WorldSetup setup = DefaultWorldSetup(o.world, o.seed, folder / "world", o.variant);
  const std::vector<sim::CameraSpec> cams = setup.simulation.cameras;
  size_t cam = 0;
  if (!o.camera.empty()) {
    while (cam < cams.size() && cams[cam].name != o.camera) ++cam;
    if (cam == cams.size()) {
      std::string known;
      for (const auto& c : cams) known += (known.empty() ? "" : ", ") + c.name;
      throw InputError("--camera " + o.camera + ": the " + o.world + " vehicle has " + known);
    }
  }

  // Only the camera slam uses is rendered (a live run records nothing else).
  const sim::CameraSpec used = cams[cam];
  setup.simulation.cameras = {used};
  cam = 0;

  const std::string preset = !o.preset.empty() ? o.preset : (o.world == "suburb" ? "road" : "aerial");
  ratslam::PipelineParams params;
  try {
    params = ratslam::PresetByName(preset);
    for (const auto& s : o.overrides) ratslam::ApplyOverride(s, &params);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  ratslam::Pipeline pipeline(params);
  WriteTextFile(folder / "params.json", ratslam::ToJson(params).dump(2) + "\n");

  // The seeds' evaluation rules for the kind of world, at the world's place tolerance.
  scenarios::EvaluationConfig evaluation = o.world == "suburb" ? scenarios::RoadConfig()
                                           : o.world == "park"   ? scenarios::AerialConfig()
                                                                 : scenarios::IndoorConfig();
  const double tolerance = o.tolerance_m > 0 ? o.tolerance_m : setup.route.place_tolerance_m;
  evaluation.er_distance_m = evaluation.pr_distance_m = tolerance;
  RunRecorder recorder(folder, evaluation, {"lap", "camera_fault", "lights_on", "events"});
  sim::Simulation simulation(setup.simulation);
  simulation.AdvanceTo(setup.settle_s);
  const double end_s = setup.settle_s + o.duration_s;
  const int64_t expected = static_cast<int64_t>(o.duration_s * setup.simulation.frame_rate_hz);
  Progress progress("run " + o.world, o.max_frames >= 0 ? std::min<int64_t>(o.max_frames, expected) : expected,
                    o.quiet);
  const auto start = std::chrono::steady_clock::now();
  int64_t simulated = 0, dropped = 0;
  ratslam::Odometry pending;  // odometry of frames that never arrived, carried to the next one
  bool interrupted = false;
  // Frames in [settle, settle + duration): half a time step of slack absorbs rounding in the
  // physics clock.
  const double slack_s = 0.5 * simulation.world().timestep_s();
  while (simulation.next_frame_time_s() < end_s - slack_s &&
         (o.max_frames < 0 || simulated < o.max_frames)) {
    if (o.stop && o.stop->load()) {
      interrupted = true;
      break;
    }
    const sim::SensorFrame f = simulation.Next();
    ++simulated;
    progress.Update(simulated);
    if (f.odometry) {
      pending.translation_m += f.odometry->translation_m;
      pending.rotation_rad += f.odometry->rotation_rad;
    }
    const sim::CameraSample& c = f.cameras[cam];
    if (c.fault == sim::FrameFault::kDropped || c.bgr.empty()) {
      ++dropped;
      continue;
    }
    ratslam::FrameInput in;
    in.timestamp_s = f.time_s;
    in.image = c.bgr;
    if (o.wheel_odometry) in.odometry = pending;
    pending = {};
    const ratslam::FrameResult r = pipeline.Process(in);
    std::string events;
    for (const auto& e : f.active_events) events += (events.empty() ? "" : ";") + e;
    recorder.Add(r, fmt::format("{}#{}", c.name, f.index),
                 PlanarTruth{f.vehicle.x_m, f.vehicle.y_m, f.vehicle.yaw_rad},
                 {std::to_string(f.lap), sim::FrameFaultName(c.fault), f.lights_on ? "1" : "0", events},
                 static_cast<int>(f.lap));
  }
  progress.Finish();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (recorder.frames() == 0) throw std::runtime_error("no camera frame arrived");

  json s;
  s["world"] = o.world;
  s["seed"] = o.seed;
  s["variant"] = o.variant;
  s["camera"] = cams[cam].name;
  s["odometry"] = o.wheel_odometry ? "simulator" : "visual";
  s["command"] = o.command_line;
  s["preset"] = params.preset;
  s["frames_simulated"] = simulated;
  s["frames_dropped"] = dropped;
  s["simulated_s"] = simulation.time_s() - setup.settle_s;
  s["interrupted"] = interrupted;
  json out = recorder.Finish(pipeline, s, /*save_state=*/true, elapsed);
  if (interrupted) out["text"] = "interrupted: " + out["text"].get<std::string>();
  return out;
}

}  // namespace ratsim
