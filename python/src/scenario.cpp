// ratsim.Scenario and ratsim.load_scenario: the CLI's scenario resolution (tools/cli/run.h).
#include <pybind11/stl.h>

#include "cli/run.h"
#include "common.h"
#include "ratslam/io/params_json.h"

namespace ratsim::python {

namespace {

using scenarios::Scenario;

std::string SlamCamera(const Scenario& s) {
  if (!s.slam.camera.empty()) return s.slam.camera;
  return s.simulation.cameras.empty() ? "" : s.simulation.cameras.front().name;
}

py::object Bound(double v, bool present) {
  return present ? py::object(py::float_(v)) : py::none();
}

std::shared_ptr<ScenarioHandle> LoadScenario(py::object path, py::object recording,
                                             py::object world, py::object seed,
                                             py::object duration_s, py::object camera,
                                             bool wheel_odometry, py::object params) {
  RunOptions o;
  if (!path.is_none()) o.scenario = ToPath(path);
  if (!recording.is_none()) o.replay = ToPath(recording);
  if (!world.is_none()) o.world = world.cast<std::string>();
  if (!seed.is_none()) {
    const auto v = seed.cast<long long>();  // TypeError for non-integers
    if (v < 0) ThrowInputError("seed: must be >= 0");
    o.seed = static_cast<std::uint64_t>(v);
  }
  if (!duration_s.is_none()) o.duration_s = duration_s.cast<double>();
  if (!camera.is_none()) o.camera = camera.cast<std::string>();
  o.wheel_odometry = wheel_odometry;
  o.overrides = OverrideList(params);
  o.command_line = "python: ratsim";
  auto h = std::make_shared<ScenarioHandle>();
  h->scenario = ResolveScenario(o);
  h->options = std::move(o);
  return h;
}

}  // namespace

bool IsScenario(py::handle obj) { return py::isinstance<ScenarioHandle>(obj); }

std::shared_ptr<ScenarioHandle> ToScenario(py::handle obj) {
  if (IsScenario(obj)) return obj.cast<std::shared_ptr<ScenarioHandle>>();
  if (obj.is_none())
    throw py::type_error("scenario: expected a ratsim.Scenario or a path, got None");
  return LoadScenario(py::reinterpret_borrow<py::object>(obj), py::none(), py::none(), py::none(),
                      py::none(), py::none(), false, py::none());
}

void BindScenario(py::module_& m) {
  // Held by shared_ptr: frames, simulations and runs keep theirs; never changed once made.
  py::class_<ScenarioHandle, std::shared_ptr<ScenarioHandle>>(m, "Scenario", R"doc(
A scenario with every value resolved (the file's fields, the world's defaults and the overrides
given to load_scenario). Read-only; make a changed one with load_scenario(path, **overrides).
effective_yaml() writes it out in full, and loading that text gives the same scenario.)doc")
      .def_property_readonly("name",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.name;
                             })
      .def_property_readonly("description",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.description;
                             })
      .def_property_readonly(
          "source",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.source.empty() ? py::object(py::none()) : py::str(s.source.string());
          },
          "The file it came from; None for a built-in scenario.")
      .def_property_readonly("world",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.world;
                             })
      .def_property_readonly("world_variant",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.world_variant;
                             })
      .def_property_readonly(
          "world_seed",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.world_seed;
          },
          "Seed of the generated world's geometry and textures.")
      .def_property_readonly(
          "random_seed",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.random_seed;
          },
          "Seed of route variation, frame timing, link losses and noise.")
      .def_property_readonly(
          "route",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.route_name;
          },
          "The world's route the vehicle follows (\"\": the world's default).")
      .def_property_readonly("settle_s",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.settle_s;
                             })
      .def_property_readonly(
          "duration_s",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.duration_s;
          },
          "Simulated seconds once under way (0: no limit).")
      .def_property_readonly(
          "laps",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.laps;
          },
          "Laps of the route (0: no limit).")
      .def_property_readonly("vehicle",
                             [](const ScenarioHandle& h) -> std::string {
                               const Scenario& s = h.scenario;
                               switch (s.simulation.vehicle) {
                                 case sim::VehicleKind::kQuadrotor:
                                   return "quadrotor";
                                 case sim::VehicleKind::kDiffDrive:
                                   return "diff_drive";
                                 case sim::VehicleKind::kCar:
                                   return "car";
                               }
                               return "";
                             })
      .def_property_readonly("frame_rate_hz",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.simulation.frame_rate_hz;
                             })
      .def_property_readonly(
          "cameras",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            std::vector<std::string> names;
            for (const auto& c : s.simulation.cameras) names.push_back(c.name);
            return names;
          },
          "Camera names, in the order of Frame.images.")
      .def_property_readonly(
          "camera", [](const ScenarioHandle& h) { return SlamCamera(h.scenario); },
          "The camera SLAM uses (slam.camera, else the first).")
      .def_property_readonly(
          "odometry",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.slam.odometry;
          },
          "\"visual\" (from the images) or \"wheel\" (the simulator's).")
      .def_property_readonly("has_wheel_odometry",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.simulation.odometry;
                             })
      .def_property_readonly("has_laser",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.simulation.laser.has_value();
                             })
      .def_property_readonly("has_sonar",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.simulation.sonar.has_value();
                             })
      .def_property_readonly("imu_rate_hz",
                             [](const ScenarioHandle& h) {
                               const Scenario& s = h.scenario;
                               return s.simulation.imu_rate_hz;
                             })
      .def_property_readonly(
          "bounds",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            py::list out;
            for (const auto& b : s.bounds) {
              py::dict d;
              d["metric"] = b.metric;
              d["min"] = Bound(b.min, b.min > -1e300);
              d["max"] = Bound(b.max, b.max < 1e300);
              out.append(d);
            }
            return out;
          },
          "Pass bounds: [{'metric': 'precision_recall.precision', 'min': 0.93, 'max': None}, ...].")
      .def_property_readonly(
          "params",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return ToPython(ratslam::ToJson(s.slam.params));
          },
          "The SLAM parameters, every field (a new dict each time): ratslam::ToJson.")
      .def_property_readonly(
          "evaluation",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return ToPython(scenarios::ToJson(s.evaluation));
          },
          "The scorer's tolerances, as metrics.json's 'config' (headings in degrees).")
      .def_property_readonly(
          "after",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return s.after.empty() ? py::object(py::none()) : py::str(s.after.string());
          },
          "The scenario run first into the same map (not scored), or None.")
      .def_property_readonly(
          "recording",
          [](const ScenarioHandle& h) {
            return h.options.replay.empty() ? py::object(py::none())
                                            : py::str(h.options.replay.string());
          },
          "The recording folder whose frames ratsim.run() replays (load_scenario(recording=...)), "
          "or None.")
      .def(
          "effective_yaml",
          [](const ScenarioHandle& h) {
            const Scenario& s = h.scenario;
            return scenarios::EffectiveYaml(s);
          },
          "The scenario with every value written out, as YAML (what `ratsim run` writes to "
          "scenario.yaml).")
      .def("__repr__", [](const ScenarioHandle& h) {
        const Scenario& s = h.scenario;
        return "<ratsim.Scenario '" + s.name + "' world=" + s.world +
               " seed=" + std::to_string(s.random_seed) +
               (s.laps > 0 ? " laps=" + py::repr(py::float_(s.laps)).cast<std::string>() : "") +
               (s.duration_s > 0
                    ? " duration_s=" + py::repr(py::float_(s.duration_s)).cast<std::string>()
                    : "") +
               ">";
      });

  m.def("_load_scenario", &LoadScenario, py::arg("path"), py::arg("recording"), py::arg("world"),
        py::arg("seed"), py::arg("duration_s"), py::arg("camera"), py::arg("wheel_odometry"),
        py::arg("params"));
}

}  // namespace ratsim::python
