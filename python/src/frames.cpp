// ratsim.Frame, ratsim.StreamInfo, ratsim.Simulation (a scenario simulated live) and
// ratsim.Recording (a `ratsim record` folder played back).
#include <pybind11/stl.h>

#include <system_error>

#include "common/errors.h"
#include "frame.h"
#include "ratsim/scenarios/scenario_source.h"
#include "ratsim/sim/frame_log.h"

namespace ratsim::python {

namespace {

std::string SlamCamera(const scenarios::Scenario& s) {
  if (!s.slam.camera.empty()) return s.slam.camera;
  return s.simulation.cameras.empty() ? "" : s.simulation.cameras.front().name;
}

const sim::CameraInfo* FindCamera(const sim::StreamInfo& info, const std::string& name) {
  for (const auto& c : info.cameras) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

}  // namespace

Frame::Frame(std::shared_ptr<const sim::SensorFrame> frame,
             std::shared_ptr<const sim::StreamInfo> info, std::string camera, bool observation,
             std::int64_t index)
    : frame_(std::move(frame)),
      info_(std::move(info)),
      camera_(std::move(camera)),
      observation_(observation),
      index_(index) {
  if (camera_.empty() && !frame_->cameras.empty()) camera_ = frame_->cameras.front().name;
}

Frame Frame::FromObservation(const scenarios::Observation& o,
                             std::shared_ptr<const sim::StreamInfo> info) {
  auto f = std::make_shared<sim::SensorFrame>();
  f->index = o.stream_index;
  f->time_s = o.time_s;
  for (const auto& c : o.cameras) {
    sim::CameraSample s;
    s.name = c.name;
    s.fault = c.dropped ? sim::FrameFault::kDropped : sim::FrameFault::kNone;
    s.bgr = c.bgr;  // header copies: the pixels are shared
    s.depth_m = c.depth_m;
    f->cameras.push_back(std::move(s));
  }
  for (const auto& r : o.ranges) {
    sim::RangeSample s;
    s.name = r.name;
    s.angles_rad = r.angles_rad;
    s.ranges_m = r.ranges_m;
    s.no_return = r.no_return;
    s.max_range_m = r.max_range_m;
    s.silent = r.silent;
    f->ranges.push_back(std::move(s));
  }
  f->odometry = o.odometry;
  for (const auto& i : o.imu) {
    sim::ImuSample s;
    s.time_s = i.time_s;
    s.gyro_rad_per_s = i.gyro_rad_per_s;
    s.accel_m_per_s2 = i.accel_m_per_s2;
    f->imu.push_back(s);
  }
  const std::string camera = o.camera < o.cameras.size() ? o.cameras[o.camera].name : "";
  return Frame(std::move(f), std::move(info), camera, /*observation=*/true, o.frame);
}

size_t Frame::camera_index() const {
  for (size_t i = 0; i < frame_->cameras.size(); ++i) {
    if (frame_->cameras[i].name == camera_) return i;
  }
  return 0;
}

py::object Frame::images() const {
  if (!images_) {
    py::dict d;
    for (const auto& c : frame_->cameras)
      d[py::str(c.name)] = c.bgr.empty() ? py::none() : py::object(MatView(c.bgr));
    images_ = std::move(d);
  }
  return images_;
}

py::object Frame::depth() const {
  if (!depth_) {
    py::dict d;
    for (const auto& c : frame_->cameras) {
      const sim::CameraInfo* ci = info_ ? FindCamera(*info_, c.name) : nullptr;
      if (!(ci ? ci->depth : !c.depth_m.empty())) continue;  // not a depth camera
      d[py::str(c.name)] = c.depth_m.empty() ? py::none() : py::object(MatView(c.depth_m));
    }
    depth_ = std::move(d);
  }
  return depth_;
}

py::object Frame::ranges() const {
  if (!ranges_) {
    py::dict d;
    for (const auto& r : frame_->ranges) {
      d[py::str(r.name)] = r.silent ? py::object(py::none())
                                    : VectorView(r.ranges_m.data(), r.ranges_m.size(), frame_);
    }
    ranges_ = std::move(d);
  }
  return ranges_;
}

py::object Frame::scans() const {
  if (scans_) return scans_;
  py::dict d;
  const py::object ranges_m = ranges();
  for (const auto& r : frame_->ranges) {
    py::dict s;
    s["ranges_m"] = ranges_m[py::str(r.name)];  // the very array of ranges[name]
    s["angles_rad"] = VectorView(r.angles_rad.data(), r.angles_rad.size(), frame_);
    // uint8 0/1 bytes read as numpy bools without a copy.
    s["no_return"] = r.silent
                         ? py::none()
                         : py::object(VectorView(r.no_return.data(), r.no_return.size(), frame_)
                                          .attr("view")(py::dtype("bool")));
    s["max_range_m"] = r.max_range_m;
    s["silent"] = r.silent;
    d[py::str(r.name)] = s;
  }
  scans_ = std::move(d);
  return scans_;
}

py::object Frame::imu(bool truth) const {
  const auto& samples = frame_->imu;
  py::array_t<double> a({static_cast<py::ssize_t>(samples.size()), py::ssize_t{7}});
  auto v = a.mutable_unchecked<2>();
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    const auto& g = truth ? s.true_gyro_rad_per_s : s.gyro_rad_per_s;
    const auto& acc = truth ? s.true_accel_m_per_s2 : s.accel_m_per_s2;
    const auto r = static_cast<py::ssize_t>(i);
    v(r, 0) = s.time_s;
    for (py::ssize_t k = 0; k < 3; ++k) {
      v(r, 1 + k) = g[static_cast<size_t>(k)];
      v(r, 4 + k) = acc[static_cast<size_t>(k)];
    }
  }
  return std::move(a);
}

namespace {

// A FrameSource as a Python iterator of Frames. The source's errors keep their meaning: a
// recording that does not read is bad input (ratsim.InputError), as in the CLI.
class Stream {
 public:
  virtual ~Stream() = default;
  virtual sim::FrameSource* source() = 0;
  std::shared_ptr<const sim::StreamInfo> info() {
    if (!info_) info_ = std::make_shared<const sim::StreamInfo>(source()->info());
    return info_;
  }
  Frame Next() {
    if (!source()) throw py::stop_iteration();
    std::optional<sim::SensorFrame> f;
    try {
      f = source()->Next();
    } catch (const sim::FrameLogError& e) {
      ThrowInputError(e.what());
    }
    if (!f) {
      Finished();
      throw py::stop_iteration();
    }
    ++frames_;
    auto shared = std::make_shared<const sim::SensorFrame>(std::move(*f));
    const std::int64_t index = shared->index;
    return Frame(std::move(shared), info(), camera_, /*observation=*/false, index);
  }
  std::int64_t frames() const { return frames_; }
  const std::shared_ptr<ScenarioHandle>& scenario() const { return scenario_; }

 protected:
  virtual void Finished() {}
  std::shared_ptr<ScenarioHandle> scenario_;
  std::string camera_;

 private:
  std::shared_ptr<const sim::StreamInfo> info_;
  std::int64_t frames_ = 0;
};

class Simulation : public Stream {
 public:
  Simulation(py::handle scenario, py::object asset_dir) {
    scenario_ = ToScenario(scenario);
    camera_ = SlamCamera(scenario_->scenario);
    if (asset_dir.is_none()) {
      asset_dir_ = MakeTempDir();
      owns_dir_ = true;
    } else {
      asset_dir_ = ToPath(asset_dir);
    }
    try {
      source_ = std::make_unique<scenarios::SimulatedSource>(scenario_->scenario, asset_dir_);
    } catch (...) {
      Close();
      throw;  // ScenarioError -> ratsim.InputError, SimError -> RuntimeError
    }
  }
  ~Simulation() override { Close(); }
  sim::FrameSource* source() override { return source_.get(); }

  // Frees the simulator and removes the temporary asset folder.
  void Close() {
    source_.reset();
    if (owns_dir_) {
      std::error_code ec;
      std::filesystem::remove_all(asset_dir_, ec);
      owns_dir_ = false;
    }
  }
  void Require() const {
    if (!source_) throw py::value_error("Simulation is closed");
  }
  std::int64_t expected_frames() const {
    Require();
    return source_->expected_frames();
  }
  double under_way_s() const {
    Require();
    return source_->under_way_s();
  }
  const std::filesystem::path& asset_dir() const { return asset_dir_; }

 private:
  std::filesystem::path asset_dir_;
  bool owns_dir_ = false;
  std::unique_ptr<scenarios::SimulatedSource> source_;
};

class Recording : public Stream {
 public:
  explicit Recording(py::handle path_obj) {
    const std::filesystem::path path = ToPath(path_obj);
    std::filesystem::path log = path;
    if (std::filesystem::is_directory(path)) {
      log = path / "frames.rlog";
      const std::filesystem::path yaml = path / "scenario.yaml";
      if (!std::filesystem::exists(yaml)) {
        ThrowInputError(path.string() + ": not a recording folder (no scenario.yaml)");
      }
      try {
        // As a Scenario: the recorded scenario (simulating it gives these frames again).
        scenario_ = std::make_shared<ScenarioHandle>();
        scenario_->scenario = scenarios::LoadScenario(yaml);
        scenario_->options.scenario = yaml;
      } catch (const scenarios::ScenarioError& e) {
        ThrowInputError(e.what());
      }
      camera_ = SlamCamera(scenario_->scenario);
    } else if (!std::filesystem::exists(path)) {
      ThrowInputError(path.string() + ": no such recording folder or frame log");
    }
    try {
      reader_ = std::make_unique<sim::FrameLogReader>(log);
    } catch (const sim::SimError& e) {
      ThrowInputError(e.what());
    }
    path_ = log;
  }
  sim::FrameSource* source() override { return reader_.get(); }
  const sim::FrameLogReader& reader() const { return *reader_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::unique_ptr<sim::FrameLogReader> reader_;
};

py::object MaybeTruth(const Frame& f, py::object value) {
  return f.observation() ? py::none() : std::move(value);
}

}  // namespace

void BindFrames(py::module_& m) {
  py::class_<sim::CameraInfo>(m, "CameraInfo",
                              "Intrinsics of one camera stream (OpenCV's camera frame).")
      .def_readonly("name", &sim::CameraInfo::name)
      .def_readonly("model", &sim::CameraInfo::model,
                    "\"pinhole\" or \"equidistant\" (fisheye, r = f theta).")
      .def_readonly("width_px", &sim::CameraInfo::width_px)
      .def_readonly("height_px", &sim::CameraInfo::height_px)
      .def_readonly("fx_px", &sim::CameraInfo::fx_px)
      .def_readonly("fy_px", &sim::CameraInfo::fy_px)
      .def_readonly("cx_px", &sim::CameraInfo::cx_px)
      .def_readonly("cy_px", &sim::CameraInfo::cy_px)
      .def_readonly("fov_deg", &sim::CameraInfo::fov_deg,
                    "Pinhole: vertical; fisheye: across the width.")
      .def_readonly("depth", &sim::CameraInfo::depth,
                    "Whether the camera delivers depth images too.")
      .def_readonly("depth_min_m", &sim::CameraInfo::depth_min_m)
      .def_readonly("depth_max_m", &sim::CameraInfo::depth_max_m)
      .def_readonly("radio_link", &sim::CameraInfo::radio_link)
      .def_property_readonly(
          "K",
          [](const sim::CameraInfo& c) {
            py::array_t<double> k({3, 3});
            auto v = k.mutable_unchecked<2>();
            for (py::ssize_t r = 0; r < 3; ++r)
              for (py::ssize_t col = 0; col < 3; ++col) v(r, col) = 0;
            v(0, 0) = c.fx_px;
            v(1, 1) = c.fy_px;
            v(0, 2) = c.cx_px;
            v(1, 2) = c.cy_px;
            v(2, 2) = 1;
            return k;
          },
          "The 3x3 camera matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].")
      .def("__repr__", [](const sim::CameraInfo& c) {
        return "<ratsim.CameraInfo '" + c.name + "' " + c.model + " " + std::to_string(c.width_px) +
               "x" + std::to_string(c.height_px) + (c.depth ? " depth" : "") + ">";
      });
  py::class_<sim::RangeInfo>(m, "RangeInfo", "A range sensor's fixed model.")
      .def_readonly("name", &sim::RangeInfo::name, "\"laser\" or \"sonar\".")
      .def_property_readonly(
          "angles_rad",
          [](const sim::RangeInfo& r) {
            return py::array_t<double>(static_cast<py::ssize_t>(r.angles_rad.size()),
                                       r.angles_rad.data());
          },
          "Beam directions in the sensor frame, CCW from +x.")
      .def_readonly("max_range_m", &sim::RangeInfo::max_range_m)
      .def("__repr__", [](const sim::RangeInfo& r) {
        return "<ratsim.RangeInfo '" + r.name + "' " + std::to_string(r.angles_rad.size()) +
               " beams>";
      });
  py::class_<sim::StreamInfo, std::shared_ptr<sim::StreamInfo>>(
      m, "StreamInfo", "What is fixed over a stream: sensor models, rates, provenance.")
      .def_readonly("world", &sim::StreamInfo::world)
      .def_readonly("vehicle", &sim::StreamInfo::vehicle)
      .def_readonly("seed", &sim::StreamInfo::seed)
      .def_readonly("frame_rate_hz", &sim::StreamInfo::frame_rate_hz, "Nominal.")
      .def_readonly("imu_rate_hz", &sim::StreamInfo::imu_rate_hz, "0: no IMU samples.")
      .def_readonly("cameras", &sim::StreamInfo::cameras,
                    "CameraInfo per camera, in Frame.images order.")
      .def_readonly("ranges", &sim::StreamInfo::ranges,
                    "RangeInfo per range sensor, in Frame.ranges order.")
      .def_readonly("provenance", &sim::StreamInfo::provenance)
      .def(
          "camera",
          [](const sim::StreamInfo& i, const std::string& name) {
            const sim::CameraInfo* c = FindCamera(i, name);
            if (!c) throw py::key_error("no camera '" + name + "'");
            return *c;
          },
          py::arg("name"), "The CameraInfo of the camera called `name` (KeyError if none).")
      .def("__repr__", [](const sim::StreamInfo& i) {
        return "<ratsim.StreamInfo world=" + i.world + " vehicle=" + i.vehicle + " " +
               std::to_string(i.cameras.size()) + " cameras, " + std::to_string(i.ranges.size()) +
               " range sensors>";
      });

  py::class_<Frame>(m, "Frame", R"doc(
One frame of every sensor. Arrays are read-only views of the frame's data (no copies; np.array(x)
makes a writable copy). Images are BGR (OpenCV's order; img[..., ::-1] for RGB).

A frame a system under test receives in ratsim.run() is the robot's view (is_observation True):
truth, true_odometry, imu_true, camera_truth, faults, lights_on, light_gain, events and lap are
None there.)doc")
      .def_property_readonly(
          "index", &Frame::index,
          "The stream's frame index; in a system's process(), the index among the frames it was "
          "given (0, 1, ... over the run), as scores and errors name it.")
      .def_property_readonly(
          "stream_index", [](const Frame& f) { return f.frame().index; },
          "The stream's frame index (frames a system did not take included).")
      .def_property_readonly(
          "t", [](const Frame& f) { return f.frame().time_s; }, "Simulated time, seconds.")
      .def_property_readonly(
          "time_s", [](const Frame& f) { return f.frame().time_s; }, "Same as t.")
      .def_property_readonly("camera", &Frame::camera, "Name of the scenario's SLAM camera.")
      .def_property_readonly(
          "image",
          [](const Frame& f) -> py::object {
            if (f.frame().cameras.empty()) return py::none();
            return f.images()[py::str(f.camera())];
          },
          "The SLAM camera's image (images[camera]): HxWx3 uint8 BGR, or None when dropped.")
      .def_property_readonly(
          "images", &Frame::images,
          "Camera name -> HxWx3 uint8 BGR array (a read-only view), or None when the frame "
          "was dropped. Every camera of the stream has a key, in StreamInfo order.")
      .def_property_readonly(
          "depth", &Frame::depth,
          "Depth camera name -> HxW float32 metres (0 = no return), None when dropped. "
          "Only depth cameras have a key.")
      .def_property_readonly(
          "ranges", &Frame::ranges,
          "Range sensor name -> float64 array of ranges in metres (max_range_m where nothing "
          "returned), None while the sensor is silent.")
      .def_property_readonly(
          "scans", &Frame::scans,
          "Range sensor name -> dict(ranges_m, angles_rad, no_return (bool array), "
          "max_range_m, silent); ranges_m and no_return are None while silent.")
      .def_property_readonly(
          "odometry",
          [](const Frame& f) -> py::object {
            const auto& o = f.frame().odometry;
            return o ? MakeOdometry(o->translation_m, o->rotation_rad) : py::none();
          },
          "Wheel odometry since the previous frame, ratsim.Odometry(translation_m, rotation_rad), "
          "with noise; "
          "None without an odometry sensor. In a system's frame: since the previous frame it was "
          "given.")
      .def_property_readonly(
          "true_odometry",
          [](const Frame& f) -> py::object {
            const auto& o = f.frame().true_odometry;
            return o && !f.observation() ? MakeOdometry(o->translation_m, o->rotation_rad)
                                         : py::none();
          },
          "The exact odometry (None in a system's frame).")
      .def_property_readonly(
          "imu", [](const Frame& f) { return f.imu(false); },
          "IMU samples since the previous frame as an Nx7 float64 array (a copy): columns "
          "time_s, gyro x y z (rad/s), accel x y z (m/s^2, specific force), with noise and "
          "bias; N = 0 without an IMU.")
      .def_property_readonly(
          "imu_true", [](const Frame& f) { return MaybeTruth(f, f.imu(true)); },
          "The same columns without noise or bias (None in a system's frame).")
      .def_property_readonly(
          "truth", [](const Frame& f) { return MaybeTruth(f, MakePose(f.frame().vehicle)); },
          "The vehicle's exact pose, a ratsim.Pose (x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad, "
          "quaternion, velocities); None in a system's frame.")
      .def_property_readonly(
          "camera_truth",
          [](const Frame& f) -> py::object {
            if (f.observation()) return py::none();
            py::dict d;
            for (const auto& c : f.frame().cameras) d[py::str(c.name)] = MakePose(c.pose);
            return std::move(d);
          },
          "Camera name -> the camera's exact pose (x along the view), or None in a system's frame.")
      .def_property_readonly(
          "faults",
          [](const Frame& f) -> py::object {
            if (f.observation()) return py::none();
            py::dict d;
            for (const auto& c : f.frame().cameras)
              d[py::str(c.name)] = sim::FrameFaultName(c.fault);
            return std::move(d);
          },
          "Camera name -> fault: none, dropped, noise_bands, tearing, frozen, colour_shift or snow "
          "(None in a system's frame, where a dropped image is None in images).")
      .def_property_readonly(
          "lights_on", [](const Frame& f) { return MaybeTruth(f, py::bool_(f.frame().lights_on)); })
      .def_property_readonly(
          "light_gain",
          [](const Frame& f) { return MaybeTruth(f, py::float_(f.frame().light_gain)); })
      .def_property_readonly(
          "events", [](const Frame& f) { return MaybeTruth(f, py::cast(f.frame().active_events)); },
          "Names of the scheduled events in force (None in a system's frame).")
      .def_property_readonly(
          "lap", [](const Frame& f) { return MaybeTruth(f, py::int_(f.frame().lap)); },
          "Lap of the route plan (None in a system's frame).")
      .def_property_readonly(
          "route_distance_m",
          [](const Frame& f) { return MaybeTruth(f, py::float_(f.frame().route_distance_m)); })
      .def_property_readonly(
          "info", [](const Frame& f) { return std::const_pointer_cast<sim::StreamInfo>(f.info()); },
          "The stream's StreamInfo.")
      .def_property_readonly("is_observation", &Frame::observation,
                             "True for the robot's view a system under test receives (no truth).")
      .def("__repr__", [](const Frame& f) {
        return "<ratsim.Frame " + std::to_string(f.index()) +
               " t=" + py::repr(py::float_(f.frame().time_s)).cast<std::string>() +
               (f.observation() ? " observation" : "") + ">";
      });

  py::class_<Simulation>(m, "Simulation", R"doc(
Simulation(scenario, asset_dir=None)

A scenario simulated live: iterate it for its Frames, until its duration or lap count is reached
(the scenario itself; a scenario's `after` is not simulated here, see ratsim.run).

scenario: a ratsim.Scenario or a scenario file's path. asset_dir: where the world's generated
assets go; None: a temporary folder, removed by close() or when the Simulation is garbage-collected.
Usable as a context manager (closes on exit). A Simulation is one stream: it iterates once.)doc")
      .def(py::init<py::handle, py::object>(), py::arg("scenario"),
           py::arg("asset_dir") = py::none())
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__",
           [](Simulation& s) {
             s.Require();
             return s.Next();
           })
      .def("close", &Simulation::Close, "Frees the simulator and removes a temporary asset folder.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](Simulation& s, py::args) { s.Close(); })
      .def_property_readonly("scenario", [](const Simulation& s) { return s.scenario(); })
      .def_property_readonly(
          "info",
          [](Simulation& s) {
            s.Require();
            return std::const_pointer_cast<sim::StreamInfo>(s.info());
          },
          "The StreamInfo: cameras with intrinsics, range sensors, rates.")
      .def_property_readonly(
          "expected_frames", &Simulation::expected_frames,
          "Frames the scenario should give (from its duration or laps and speed): an estimate "
          "for progress, hence no len().")
      .def_property_readonly(
          "frames", [](const Simulation& s) { return s.frames(); }, "Frames given so far.")
      .def_property_readonly("under_way_s", &Simulation::under_way_s,
                             "Simulated seconds since the vehicle got under way.")
      .def_property_readonly("asset_dir",
                             [](const Simulation& s) { return s.asset_dir().string(); });

  py::class_<Recording>(m, "Recording", R"doc(
Recording(path)

Frames played back from a recording: a `ratsim record` folder (its frames.rlog, and its
scenario.yaml as .scenario) or a .rlog file (scenario None). Every field comes back bit for bit.
Errors (no such folder, a corrupt or truncated log) raise ratsim.InputError.)doc")
      .def(py::init<py::handle>(), py::arg("path"))
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", [](Recording& r) { return r.Next(); })
      .def_property_readonly(
          "scenario", [](const Recording& r) { return r.scenario(); },
          "The recording's scenario.yaml (None for a bare log).")
      .def_property_readonly(
          "info", [](Recording& r) { return std::const_pointer_cast<sim::StreamInfo>(r.info()); })
      .def_property_readonly(
          "metadata", [](const Recording& r) { return r.reader().metadata(); },
          "The log's metadata text (JSON by convention).")
      .def_property_readonly(
          "frames", [](const Recording& r) { return r.frames(); }, "Frames read so far.")
      .def_property_readonly(
          "path", [](const Recording& r) { return r.path().string(); }, "The .rlog file.");
}

}  // namespace ratsim::python
