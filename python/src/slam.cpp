// ratsim.RatSlam: the RatSLAM pipeline (slam/include/ratslam/pipeline.h) one frame at a time, on
// ratsim Frames or plain images, and ratsim.FrameResult, what it answers per frame.
#include <pybind11/stl.h>

#include <fstream>
#include <sstream>

#include "common.h"
#include "common/errors.h"
#include "frame.h"
#include "ratsim/scenarios/ratslam_system.h"
#include "ratslam/io/params_json.h"
#include "ratslam/pipeline.h"

namespace ratsim::python {

namespace {

// {"templates.default_threshold": 0.04} and {"templates": {"default_threshold": 0.04}} alike, as
// one JSON object for ApplyJson (so a complete parameter dict, e.g. Scenario.params, is
// validated once, as a whole).
nlohmann::json NestedParams(py::handle params) {
  nlohmann::json flat = ToJson(params, "params");
  nlohmann::json out = nlohmann::json::object();
  std::function<void(const nlohmann::json&, nlohmann::json*)> merge = [&](const nlohmann::json& in,
                                                                          nlohmann::json* into) {
    for (const auto& [key, value] : in.items()) {
      nlohmann::json* node = into;
      std::stringstream parts(key);
      std::string part;
      std::vector<std::string> names;
      while (std::getline(parts, part, '.')) names.push_back(part);
      if (names.empty()) throw InputError("params: empty key");
      for (size_t i = 0; i + 1 < names.size(); ++i) node = &(*node)[names[i]];
      nlohmann::json& leaf = (*node)[names.back()];
      if (value.is_object()) {
        if (!leaf.is_object()) leaf = nlohmann::json::object();
        merge(value, &leaf);
      } else {
        leaf = value;
      }
    }
  };
  merge(flat, &out);
  return out;
}

ratslam::Odometry ToOdometry(py::handle o) {
  py::sequence seq = py::reinterpret_borrow<py::sequence>(o);
  if (!py::isinstance<py::sequence>(o) || py::len(seq) != 2) {
    throw py::type_error("odometry: expected (translation_m, rotation_rad)");
  }
  return {seq[0].cast<double>(), seq[1].cast<double>()};
}

// A numpy image (HxW gray, HxWx3 BGR or HxWx4 BGRA, uint8) as a cv::Mat over its buffer.
cv::Mat ImageOf(py::handle obj, py::object* keep) {
  auto a = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::type_error("image: expected a uint8 numpy array (HxW, HxWx3 BGR or HxWx4)");
  if (!(a.ndim() == 2 ||
        (a.ndim() == 3 && (a.shape(2) == 1 || a.shape(2) == 3 || a.shape(2) == 4)))) {
    throw py::value_error("image: expected shape HxW, HxWx3 or HxWx4");
  }
  *keep = a;  // a converted copy must outlive the cv::Mat
  const int channels = a.ndim() == 2 ? 1 : static_cast<int>(a.shape(2));
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC(channels),
                 const_cast<std::uint8_t*>(a.data()));
}

class RatSlam {
 public:
  RatSlam(py::object params, py::object camera, py::object wheel_odometry)
      : pipeline_(Params(params)), params_(pipeline_.params()) {
    if (IsScenario(params)) {
      const scenarios::Scenario& s = ToScenario(params)->scenario;
      camera_ = s.slam.camera;
      wheel_ = s.slam.odometry == "wheel";
    }
    if (!camera.is_none()) camera_ = camera.cast<std::string>();
    if (!wheel_odometry.is_none()) wheel_ = wheel_odometry.cast<bool>();
  }
  RatSlam(ratslam::Pipeline pipeline, std::string camera, bool wheel)
      : pipeline_(std::move(pipeline)),
        params_(pipeline_.params()),
        camera_(std::move(camera)),
        wheel_(wheel) {}

  static ratslam::PipelineParams Params(py::handle params) {
    if (params.is_none()) return ratslam::PipelineParams{};
    if (IsScenario(params)) return ToScenario(params)->scenario.slam.params;
    try {
      if (py::isinstance<py::str>(params)) return ratslam::PresetByName(params.cast<std::string>());
      if (py::isinstance<py::dict>(params)) {
        ratslam::PipelineParams p;
        ratslam::ApplyJson(NestedParams(params), &p, "params");
        return p;
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string(py::isinstance<py::str>(params) ? "params: " : "") + e.what());
    }
    throw py::type_error(
        "params: expected None, a preset name, a dict of parameters or a ratsim.Scenario");
  }

  py::object Process(py::handle input, py::object odometry, py::object timestamp_s) {
    ratslam::FrameInput in;
    py::object keep;
    const bool fusion = params_.fusion.enabled;
    if (py::isinstance<Frame>(input)) {
      const Frame& f = input.cast<const Frame&>();
      const sim::SensorFrame& sf = f.frame();
      const size_t cam = CameraIndex(f);
      if (wheel_ && odometry.is_none()) {
        if (!sf.odometry)
          throw py::value_error("wheel odometry: the frame has no odometry (no odometry sensor)");
        pending_.translation_m += sf.odometry->translation_m;
        pending_.rotation_rad += sf.odometry->rotation_rad;
      }
      const sim::CameraSample& c = sf.cameras.at(cam);
      // As `ratsim run`: a frame whose image never arrived is not processed (its wheel
      // odometry carries over), except with fusion on wheel odometry, where the other sensors
      // carry it.
      if ((c.fault == sim::FrameFault::kDropped || c.bgr.empty()) && !(fusion && wheel_))
        return py::none();
      in.image = c.bgr;
      in.timestamp_s = sf.time_s;
      if (wheel_ && odometry.is_none()) {
        in.odometry = pending_;
        pending_ = {};
      }
      if (fusion) {
        if (!f.info()) throw py::value_error("fusion: the frame has no stream info");
        in.sensors = scenarios::FusionReadings(scenarios::Observe(sf, *f.info(), cam, std::nullopt),
                                               params_.fusion);
      }
    } else {
      if (fusion)
        throw py::type_error(
            "fusion reads every sensor: process() needs a ratsim.Frame, not an image");
      in.image = ImageOf(input, &keep);
      in.timestamp_s = static_cast<double>(pipeline_.frames());
    }
    if (!odometry.is_none()) in.odometry = ToOdometry(odometry);
    in.measure_visual_odometry = true;  // the result reports vo
    if (!timestamp_s.is_none()) in.timestamp_s = timestamp_s.cast<double>();
    ratslam::FrameResult r;
    try {
      r = pipeline_.Process(in);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
    if (r.experience_created) {
      if (created_.size() <= static_cast<size_t>(r.experience_id))
        created_.resize(static_cast<size_t>(r.experience_id) + 1, -1);
      created_[static_cast<size_t>(r.experience_id)] = r.frame;
    }
    return py::cast(std::move(r));
  }

  size_t CameraIndex(const Frame& f) const {
    const std::string& name = camera_.empty() ? f.camera() : camera_;
    const auto& cams = f.frame().cameras;
    for (size_t i = 0; i < cams.size(); ++i) {
      if (cams[i].name == name) return i;
    }
    throw InputError("the frame has no camera '" + name + "'");
  }

  py::dict Map() const {
    const ratslam::ExperienceMap& map = pipeline_.experience_map();
    const auto n = static_cast<py::ssize_t>(map.size());
    py::array_t<double> poses({n, py::ssize_t{3}});
    py::array_t<std::int64_t> templates(n), created(n);
    auto p = poses.mutable_unchecked<2>();
    auto t = templates.mutable_unchecked<1>();
    auto c = created.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const auto& e = map.experience(static_cast<int>(i));
      p(i, 0) = e.x_m;
      p(i, 1) = e.y_m;
      p(i, 2) = e.th_rad;
      t(i) = e.template_id;
      c(i) = static_cast<size_t>(i) < created_.size() ? created_[static_cast<size_t>(i)] : -1;
    }
    const auto& links = map.links();
    py::array_t<std::int64_t> l({static_cast<py::ssize_t>(links.size()), py::ssize_t{2}});
    auto lv = l.mutable_unchecked<2>();
    for (size_t i = 0; i < links.size(); ++i) {
      lv(static_cast<py::ssize_t>(i), 0) = links[i].from;
      lv(static_cast<py::ssize_t>(i), 1) = links[i].to;
    }
    py::dict d;
    d["experiences"] = poses;
    d["template_ids"] = templates;
    d["created_frames"] = created;
    d["links"] = l;
    return d;
  }

  void Save(py::handle path) const {
    const auto p = ToPath(path);
    std::ofstream out(p, std::ios::binary);
    if (!out) throw InputError(p.string() + ": cannot write");
    pipeline_.Save(out);
    if (!out) throw std::runtime_error(p.string() + ": write failed");
  }
  static RatSlam Load(py::handle path, py::object camera, bool wheel) {
    const auto p = ToPath(path);
    std::ifstream in(p, std::ios::binary);
    if (!in) throw InputError(p.string() + ": cannot read");
    try {
      return RatSlam(ratslam::Pipeline::Load(in),
                     camera.is_none() ? "" : camera.cast<std::string>(), wheel);
    } catch (const std::exception& e) {
      throw InputError(p.string() + ": " + e.what());
    }
  }

  const ratslam::Pipeline& pipeline() const { return pipeline_; }
  const std::string& camera() const { return camera_; }
  bool wheel() const { return wheel_; }

 private:
  ratslam::Pipeline pipeline_;
  ratslam::PipelineParams params_;
  std::string camera_;  // "": the frame's SLAM camera
  bool wheel_ = false;
  ratslam::Odometry pending_;          // wheel odometry of frames not processed
  std::vector<std::int64_t> created_;  // pipeline frame that created each experience
};

const char* const kResultFields[] = {"frame",
                                     "timestamp_s",
                                     "corrupted",
                                     "template_id",
                                     "learnt",
                                     "template_score",
                                     "template_threshold",
                                     "best_template_id",
                                     "shift_px",
                                     "frame_difference",
                                     "vo_valid",
                                     "vo",
                                     "odometry",
                                     "external_odometry",
                                     "pose_cells",
                                     "experience_id",
                                     "experience_created",
                                     "map_x_m",
                                     "map_y_m",
                                     "map_th_rad",
                                     "templates",
                                     "experiences",
                                     "links",
                                     "fusion"};

py::object FusionDict(const ratslam::FusionResult& f) {
  py::dict d;
  d["super_id"] = f.super_id;
  d["super_learnt"] = f.super_learnt;
  d["super_best_id"] = f.super_best_id;
  d["super_distance"] = f.super_distance;
  d["majority_familiar"] = f.majority_familiar;
  py::list sensors;
  for (const auto& s : f.sensors) {
    py::dict sd;
    sd["template_id"] = s.template_id;
    sd["distance"] = s.distance;
    sd["familiar"] = s.familiar;
    sd["recognition"] = s.recognition;
    sd["weight"] = s.weight;
    sd["learnt_id"] = s.learnt_id;
    sensors.append(sd);
  }
  d["sensors"] = sensors;
  d["coherence"] = f.coherence;
  return std::move(d);
}

}  // namespace

void BindSlam(py::module_& m) {
  using R = ratslam::FrameResult;
  py::class_<R>(m, "FrameResult", R"doc(
What RatSLAM answers for one frame (ratslam::FrameResult). template_id is the recalled or learnt
local view cell (the super template with fusion), learnt whether this frame created it;
experience_id the current experience and (map_x_m, map_y_m, map_th_rad) the map pose estimate.
to_dict() gives every field.)doc")
      .def_readonly("frame", &R::frame, "Pipeline frame count (0, 1, ...).")
      .def_readonly("timestamp_s", &R::timestamp_s)
      .def_readonly("corrupted", &R::corrupted, "Judged corrupted (no template matched or learnt).")
      .def_property_readonly("template_id", [](const R& r) { return r.view.id; })
      .def_property_readonly("learnt", [](const R& r) { return r.view.learnt; })
      .def_property_readonly(
          "template_score", [](const R& r) { return r.view.score; },
          "D of the best template (NaN: none).")
      .def_property_readonly(
          "template_threshold", [](const R& r) { return r.view.threshold; },
          "T of the best template.")
      .def_property_readonly("best_template_id", [](const R& r) { return r.view.best_id; })
      .def_property_readonly(
          "shift_px",
          [](const R& r) { return py::make_tuple(r.view.shift_x_px, r.view.shift_y_px); })
      .def_readonly("frame_difference", &R::frame_difference)
      .def_readonly("vo_valid", &R::vo_valid)
      .def_property_readonly(
          "vo", [](const R& r) { return MakeOdometry(r.vo.translation_m, r.vo.rotation_rad); },
          "The visual odometry estimate, a ratsim.Odometry.")
      .def_property_readonly(
          "odometry",
          [](const R& r) {
            return MakeOdometry(r.odometry.translation_m, r.odometry.rotation_rad);
          },
          "What drove pose cells and map: the external odometry if given, else vo.")
      .def_readonly("external_odometry", &R::external_odometry)
      .def_property_readonly(
          "pose_cells",
          [](const R& r) {
            return py::make_tuple(r.pose_cells.x, r.pose_cells.y, r.pose_cells.th);
          },
          "Decoded best pose-cell pose (x, y, th), in cells.")
      .def_readonly("experience_id", &R::experience_id)
      .def_readonly("experience_created", &R::experience_created)
      .def_readonly("map_x_m", &R::map_x_m)
      .def_readonly("map_y_m", &R::map_y_m)
      .def_readonly("map_th_rad", &R::map_th_rad)
      .def_property_readonly(
          "map_pose", [](const R& r) { return py::make_tuple(r.map_x_m, r.map_y_m, r.map_th_rad); },
          "(map_x_m, map_y_m, map_th_rad).")
      .def_readonly("templates", &R::templates, "Local view cells after this frame.")
      .def_readonly("experiences", &R::experiences)
      .def_readonly("links", &R::links)
      .def_property_readonly(
          "fusion",
          [](const R& r) -> py::object {
            return r.fusion.super_id < 0 && r.fusion.sensors.empty() ? py::none()
                                                                     : FusionDict(r.fusion);
          },
          "With fusion: dict(super_id, super_learnt, super_best_id, super_distance, "
          "majority_familiar, "
          "sensors=[dict(template_id, distance, familiar, recognition, weight, learnt_id)], "
          "coherence); else None.")
      .def(
          "to_dict",
          [](py::object self) {
            py::dict d;
            for (const char* k : kResultFields) d[k] = self.attr(k);
            return d;
          },
          "Every field as a dict.")
      .def("__repr__", [](const R& r) {
        return "<ratsim.FrameResult frame " + std::to_string(r.frame) + " template " +
               std::to_string(r.view.id) + (r.view.learnt ? " (learnt)" : "") + " experience " +
               std::to_string(r.experience_id) + ">";
      });

  py::class_<RatSlam>(m, "RatSlam", R"doc(
RatSlam(params=None, camera=None, wheel_odometry=None)

The RatSLAM pipeline (visual templates, visual or wheel odometry, pose cells, experience map; with
fusion.enabled the fused super templates), fed one frame at a time with process().

params: None (the aerial preset), a preset name ("aerial", "road"), a dict of parameters
({"templates.default_threshold": 0.04} or nested {"templates": {...}}, "preset" first resetting to
a preset; validated as a whole), or a ratsim.Scenario (its slam params, camera and odometry
source). camera: the camera of a Frame to use (default: the scenario's SLAM camera).
wheel_odometry: drive pose cells with the frames' wheel odometry instead of visual odometry.
Bad parameters raise ratsim.InputError.)doc")
      .def(py::init<py::object, py::object, py::object>(), py::arg("params") = py::none(),
           py::arg("camera") = py::none(), py::arg("wheel_odometry") = py::none())
      .def("process", &RatSlam::Process, py::arg("frame"), py::arg("odometry") = py::none(),
           py::arg("timestamp_s") = py::none(), R"doc(
Processes one frame; returns its ratsim.FrameResult, or None for a Frame whose image was dropped
(not processed, as in `ratsim run`; its wheel odometry is carried to the next frame).

frame: a ratsim.Frame, or an image as a uint8 numpy array (HxW gray, HxWx3 BGR, HxWx4 BGRA).
odometry: (translation_m, rotation_rad) since the last frame processed, replacing visual (or wheel)
odometry. timestamp_s: carried through (default: the frame's t, or the frame count).)doc")
      .def("map", &RatSlam::Map,
           "The experience map: dict(experiences=Nx3 (x_m, y_m, th_rad), template_ids=N, "
           "created_frames=N (FrameResult.frame that created each; -1 unknown), links=Mx2 (from, "
           "to)).")
      .def("save", &RatSlam::Save, py::arg("path"),
           "Writes the whole state (load() continues bit-identically).")
      .def_static("load", &RatSlam::Load, py::arg("path"), py::arg("camera") = py::none(),
                  py::arg("wheel_odometry") = false,
                  "A RatSlam continuing from a state save() wrote.")
      .def_property_readonly(
          "params",
          [](const RatSlam& s) { return ToPython(ratslam::ToJson(s.pipeline().params())); },
          "Every parameter, as a dict.")
      .def_property_readonly(
          "frames", [](const RatSlam& s) { return s.pipeline().frames(); }, "Frames processed.")
      .def_property_readonly(
          "templates", [](const RatSlam& s) { return s.pipeline().templates().size(); },
          "Visual templates learnt (without fusion).")
      .def_property_readonly("experiences",
                             [](const RatSlam& s) { return s.pipeline().experience_map().size(); })
      .def_property_readonly(
          "links", [](const RatSlam& s) { return s.pipeline().experience_map().links().size(); })
      .def_property_readonly("camera",
                             [](const RatSlam& s) {
                               return s.camera().empty() ? py::object(py::none())
                                                         : py::str(s.camera());
                             })
      .def_property_readonly("wheel_odometry", &RatSlam::wheel)
      .def("__repr__", [](const RatSlam& s) {
        return "<ratsim.RatSlam preset=" + s.pipeline().params().preset +
               " frames=" + std::to_string(s.pipeline().frames()) +
               " experiences=" + std::to_string(s.pipeline().experience_map().size()) + ">";
      });
}

}  // namespace ratsim::python
