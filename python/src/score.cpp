// ratsim._score: the runner's scorer on plain per-frame decisions (scenarios::ScoreRecords, then
// scenarios::Evaluate), so results made anywhere score exactly as ratsim.run scores them.
#include <pybind11/stl.h>

#include <cmath>

#include "common.h"
#include "common/errors.h"
#include "ratsim/scenarios/evaluation.h"
#include "ratsim/scenarios/runner.h"

namespace ratsim::python {

namespace {

scenarios::EvaluationConfig ConfigOf(py::handle config) {
  if (config.is_none()) return scenarios::EvaluationConfig{};
  if (IsScenario(config)) return ToScenario(config)->scenario.evaluation;
  if (py::isinstance<py::str>(config)) {
    const std::string name = config.cast<std::string>();
    if (name == "road") return scenarios::RoadConfig();
    if (name == "aerial") return scenarios::AerialConfig();
    if (name == "indoor") return scenarios::IndoorConfig();
    throw InputError("config: unknown preset '" + name + "' (known: road, aerial, indoor)");
  }
  if (py::isinstance<py::dict>(config)) {
    try {
      return scenarios::EvaluationConfigFromJson(ToJson(config, "config"), "config");
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  throw py::type_error("config: expected None, a preset name, a dict or a ratsim.Scenario");
}

// Arrays come checked and shaped from python/ratsim/__init__.py (score()).
py::object Score(const std::vector<int>& place_ids, const std::vector<bool>& new_place,
                 const std::vector<bool>& undecided,
                 const py::array_t<double, py::array::c_style | py::array::forcecast>& truth,
                 const std::vector<double>& timestamps_s, const std::vector<int>& passes,
                 py::handle config, bool per_frame) {
  const size_t n = place_ids.size();
  if (new_place.size() != n || undecided.size() != n || timestamps_s.size() != n ||
      (!passes.empty() && passes.size() != n) || truth.ndim() != 2 ||
      static_cast<size_t>(truth.shape(0)) != n || truth.shape(1) != 3) {
    throw py::value_error("score: the arrays must have one entry per frame");
  }
  const scenarios::EvaluationConfig cfg = ConfigOf(config);
  std::vector<scenarios::PlaceDecision> decisions(n);
  std::vector<std::optional<scenarios::TruthPose>> poses(n);
  auto t = truth.unchecked<2>();
  for (size_t i = 0; i < n; ++i) {
    decisions[i].place_id = place_ids[i];
    decisions[i].new_place = new_place[i];
    decisions[i].undecided = undecided[i];
    const auto r = static_cast<py::ssize_t>(i);
    if (std::isfinite(t(r, 0)) && std::isfinite(t(r, 1))) {
      poses[i] = scenarios::TruthPose{t(r, 0), t(r, 1), std::isfinite(t(r, 2)) ? t(r, 2) : 0.0};
    }
  }
  std::vector<scenarios::FrameRecord> records;
  try {
    records = scenarios::ScoreRecords(decisions, poses, timestamps_s, passes);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(std::string("score: ") + e.what());
  }
  return ToPython(scenarios::ToJson(scenarios::Evaluate(records, std::nullopt, cfg), per_frame));
}

}  // namespace

void BindScore(py::module_& m) {
  m.def("_score", &Score, py::arg("place_ids"), py::arg("new_place"), py::arg("undecided"),
        py::arg("truth"), py::arg("timestamps_s"), py::arg("passes"), py::arg("config"),
        py::arg("per_frame"));
  m.def(
      "_evaluation_config",
      [](py::handle config) { return ToPython(scenarios::ToJson(ConfigOf(config))); },
      py::arg("config"));
}

}  // namespace ratsim::python
