// Shared pieces of the Python bindings: JSON <-> Python, zero-copy numpy views of cv::Mat and
// vectors, the package's named tuples, and the error types.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/run.h"
#include "ratsim/scenarios/scenario.h"
#include "ratsim/sim/sensor_frame.h"

namespace ratsim::python {

namespace py = pybind11;

void BindScenario(py::module_& m);
void BindFrames(py::module_& m);
void BindSlam(py::module_& m);
void BindScore(py::module_& m);
void BindRun(py::module_& m);

// ratsim.InputError (a ValueError): bad input, with the CLI's one-line message.
[[noreturn]] void ThrowInputError(const std::string& message);

// nlohmann::json to plain Python (dict, list, float, int, bool, str, None) and back. The reverse
// takes numpy scalars and arrays too; anything else is a TypeError naming `where`.
py::object ToPython(const nlohmann::json& j);
nlohmann::json ToJson(py::handle obj, const std::string& where);

// A read-only numpy view of the pixels (HxW or HxWxC): the array's base holds a copy of the
// header, so the pixels live as long as the array, and nothing is copied.
py::array MatView(const cv::Mat& mat);
// A read-only view of `n` elements at `data`, kept alive by `owner`.
template <class T>
py::array VectorView(const T* data, size_t n, std::shared_ptr<const void> owner) {
  auto* keep = new std::shared_ptr<const void>(std::move(owner));
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<const void>*>(p); });
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(n)},
              {static_cast<py::ssize_t>(sizeof(T))}, data, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// ratsim.Odometry / ratsim.Pose (named tuples of python/ratsim/_types.py).
py::object MakeOdometry(double translation_m, double rotation_rad);
py::object MakePose(const sim::TruthState& s);

// A path argument: str or os.PathLike.
std::filesystem::path ToPath(py::handle obj);

// A ratsim.Scenario: the resolved scenario and the options that resolved it, so a run folder
// written from Python (RunLive) resolves it again exactly as `ratsim run` would.
struct ScenarioHandle {
  scenarios::Scenario scenario;
  RunOptions options;
};
// A Scenario argument: a ratsim.Scenario, or a path to load like load_scenario(path).
std::shared_ptr<ScenarioHandle> ToScenario(py::handle obj);
bool IsScenario(py::handle obj);

// "group.field=value" overrides from a dict of slam parameters: dotted keys as given, nested
// dicts flattened ({"templates": {"default_threshold": 0.04}}), values as JSON.
std::vector<std::string> OverrideList(py::handle params);

// A fresh folder under the system's temporary directory, "ratsim-XXXXXX".
std::filesystem::path MakeTempDir();

}  // namespace ratsim::python
