#include "common.h"

#include <pybind11/stl.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "common/errors.h"

namespace ratsim::python {

void ThrowInputError(const std::string& message) { throw InputError(message); }

py::object ToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& v : j) l.append(ToPython(v));
      return std::move(l);
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = ToPython(v);
      return std::move(d);
    }
    default:
      return py::none();  // binary, discarded: never produced here
  }
}

nlohmann::json ToJson(py::handle obj, const std::string& where) {
  if (obj.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(obj)) return obj.cast<bool>();
  if (py::isinstance<py::int_>(obj)) return obj.cast<std::int64_t>();
  if (py::isinstance<py::float_>(obj)) return obj.cast<double>();
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::isinstance<py::dict>(obj)) {
    nlohmann::json j = nlohmann::json::object();
    for (auto [k, v] : obj.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw py::type_error(where + ": keys must be str");
      const std::string key = k.cast<std::string>();
      j[key] = ToJson(v, where + "." + key);
    }
    return j;
  }
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    nlohmann::json j = nlohmann::json::array();
    for (auto v : obj) j.push_back(ToJson(v, where));
    return j;
  }
  // numpy scalars and arrays: their plain Python value (.tolist() of an array).
  py::module_ np = py::module_::import("numpy");
  if (py::isinstance(obj, np.attr("generic"))) return ToJson(obj.attr("item")(), where);
  if (py::isinstance<py::array>(obj)) return ToJson(obj.attr("tolist")(), where);
  throw py::type_error(where + ": " +
                       py::str(py::type::of(obj).attr("__name__")).cast<std::string>() +
                       " is not a JSON value (number, bool, str, list or dict)");
}

py::array MatView(const cv::Mat& mat) {
  auto* keep = new cv::Mat(mat);  // shares the pixels (reference counted)
  py::capsule base(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  py::dtype dtype;
  switch (mat.depth()) {
    case CV_8U:
      dtype = py::dtype::of<std::uint8_t>();
      break;
    case CV_16U:
      dtype = py::dtype::of<std::uint16_t>();
      break;
    case CV_32F:
      dtype = py::dtype::of<float>();
      break;
    case CV_64F:
      dtype = py::dtype::of<double>();
      break;
    default:
      throw std::runtime_error("image of an unsupported element type");
  }
  const auto rows = static_cast<py::ssize_t>(mat.rows), cols = static_cast<py::ssize_t>(mat.cols);
  const auto row = static_cast<py::ssize_t>(mat.step[0]);
  const auto elem = static_cast<py::ssize_t>(mat.elemSize()),
             elem1 = static_cast<py::ssize_t>(mat.elemSize1());
  py::array a = mat.channels() == 1
                    ? py::array(dtype, {rows, cols}, {row, elem}, keep->data, base)
                    : py::array(dtype, {rows, cols, static_cast<py::ssize_t>(mat.channels())},
                                {row, elem, elem1}, keep->data, base);
  // The frame's pixels are shared with everything downstream (other views, the system): read-only.
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

namespace {
py::object TypesAttr(const char* name) { return py::module_::import("ratsim._types").attr(name); }
}  // namespace

py::object MakeOdometry(double translation_m, double rotation_rad) {
  static py::handle type = TypesAttr("Odometry").release();  // kept for the process
  return type(translation_m, rotation_rad);
}

py::object MakePose(const sim::TruthState& s) {
  static py::handle type = TypesAttr("Pose").release();
  return type(s.x_m, s.y_m, s.z_m, s.roll_rad(), s.pitch_rad(), s.yaw_rad(), s.qw, s.qx, s.qy, s.qz,
              s.vx_m_per_s, s.vy_m_per_s, s.vz_m_per_s, s.wx_rad_per_s, s.wy_rad_per_s,
              s.wz_rad_per_s);
}

std::filesystem::path ToPath(py::handle obj) {
  py::object fs = py::module_::import("os").attr("fspath")(obj);  // TypeError for non-paths
  if (!py::isinstance<py::str>(fs)) throw py::type_error("path must be str or os.PathLike of str");
  return std::filesystem::path(fs.cast<std::string>());
}

namespace {
void Flatten(py::handle obj, const std::string& prefix, std::vector<std::string>* out) {
  if (py::isinstance<py::dict>(obj)) {
    for (auto [k, v] : obj.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw py::type_error("params: keys must be str");
      const std::string key = k.cast<std::string>();
      Flatten(v, prefix.empty() ? key : prefix + "." + key, out);
    }
    return;
  }
  out->push_back(prefix + "=" + ToJson(obj, "params." + prefix).dump());
}
}  // namespace

std::vector<std::string> OverrideList(py::handle params) {
  std::vector<std::string> out;
  if (params.is_none()) return out;
  if (!py::isinstance<py::dict>(params))
    throw py::type_error("params: expected a dict {\"group.field\": value}");
  Flatten(params, "", &out);
  return out;
}

std::filesystem::path MakeTempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "ratsim-XXXXXX").string();
  if (!::mkdtemp(pattern.data()))
    throw std::runtime_error("cannot make a temporary folder in " + pattern);
  return pattern;
}

}  // namespace ratsim::python
