// Scenario files: one YAML document says what to simulate (world, vehicle, route, sensors and
// rates, an events timeline), how to run slam on it, how to score it and which bounds a
// regression test holds it to. docs/scenarios.md lists every field.
//
//   Scenario s = LoadScenario("scenarios/aerial_park_5loops.yaml");   // throws ScenarioError
//   sim::SimulationConfig c = s.simulation;  AttachWorld(s.world, ..., &c);  Simulation sim(c);
//
// Fields a file leaves out keep the world's defaults (world_setup.h: the papers' vehicles and
// sensors); EffectiveYaml() writes the scenario back with every value written out, and loading
// that text gives the same scenario.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ratslam/params.h"
#include "ratsim/scenarios/evaluation.h"
#include "ratsim/scenarios/world_setup.h"
#include "ratsim/sim/simulation.h"

namespace YAML {
class Node;
}

namespace ratsim::scenarios {

// A pass bound on one metric of metrics.json, by its dotted path ("precision_recall.precision").
struct Bound {
  std::string metric;
  double min = -1e300, max = 1e300;
};

struct SlamSetup {
  std::string camera;               // camera the templates and VO use; "": the first
  std::string odometry = "visual";  // "visual" (from the images) or "wheel" (the simulator's)
  ratslam::PipelineParams params;   // preset plus overrides
};

struct Scenario {
  std::string name;         // file stem unless given
  std::string description;
  std::filesystem::path source;  // the file it came from ("" for built-in)
  std::uint64_t random_seed = 1;  // route variation, frame timing, link losses, noise

  std::string world = "park";
  std::string world_variant;
  std::uint64_t world_seed = 0;  // geometry and textures of the generated world
  std::string route_name;        // one of the world's routes; "": its default

  // The run stops at whichever comes first once the vehicle is under way (settle_s): duration_s
  // of simulated time (0: no limit) or `laps` completed laps of the route (0: no limit).
  double settle_s = 1;
  double duration_s = 0;
  double laps = 0;

  sim::SimulationConfig simulation;  // world_mjcf and on_load are attached at run time
  SlamSetup slam;
  EvaluationConfig evaluation;
  std::vector<Bound> bounds;

  // A scenario run first into the same slam state and not scored (Milford et al. 2011, dataset 2
  // after dataset 1; Milford & Wyeth 2010's weeks-later drive after day 1). Resolved relative to
  // this file.
  std::filesystem::path after;
};

// The built-in default: Milford et al. 2011's quadrotor over the park, a few minutes of flight.
Scenario DefaultScenario();
// A world's defaults (its paper's vehicle and sensors) for three minutes once under way.
Scenario WorldScenario(const std::string& world);

// Parses a scenario file / text. Unknown keys, wrong types and out-of-range values throw
// ScenarioError "FILE:LINE:COL: FIELD: problem".
Scenario LoadScenario(const std::filesystem::path& file);
Scenario ParseScenario(const std::string& yaml_text, const std::string& source_name,
                       const std::filesystem::path& base_dir = {});

// Throws ScenarioError "FILE:LINE:COL: KEY: key repeated" for a mapping anywhere in node that
// holds a key twice (YAML forbids it; yaml-cpp would keep both and readers see only one).
void RejectDuplicateKeys(const YAML::Node& node, const std::string& file);

// Every field with its value, as YAML that ParseScenario reads back to the same scenario.
std::string EffectiveYaml(const Scenario& scenario);

// `base` with the fields of `overlay_yaml` (a partial scenario) laid over it: mappings merge key
// by key, `events` are appended to the base's, other values and lists replace the base's. The
// result is validated like a file; errors name `source`.
Scenario OverlayScenario(const Scenario& base, const std::string& overlay_yaml, const std::string& source);

// The world's MJCF and hook attached (textures into asset_dir): ready for sim::Simulation.
sim::SimulationConfig SimulationOf(const Scenario& scenario, const std::filesystem::path& asset_dir);

struct BoundCheck {
  Bound bound;
  double value = 0;  // NaN when the metric is missing or null
  bool pass = false;
};
// The number at a dotted path of metrics.json ("map.rms_error_m"); true/false as 1/0; NaN when
// the path is missing or its value is null or not a number.
double MetricValue(const nlohmann::json& metrics, const std::string& dotted_path);

// Every metric path a bound of this scenario may name: metrics.json's numbers (precision_recall.*,
// error_recall.*, loop_closure.*, map.*) and, with fusion enabled, fusion.json's as fusion.*.
std::vector<std::string> MetricPaths(const Scenario& scenario);

// Checks each bound against `metrics` (metrics.json of a run). A missing metric fails.
std::vector<BoundCheck> CheckBounds(const std::vector<Bound>& bounds, const nlohmann::json& metrics);

}  // namespace ratsim::scenarios
