// ratsim._run: a scenario through a system under test, the runner's loop (scenarios::RunScenario),
// or with a run folder written exactly as `ratsim run` writes it (RunLive). PySystem puts any
// Python object with process(frame) in the loop.
#include "cli/run.h"

#include <pybind11/stl.h>

#include <chrono>
#include <csignal>

#include "common.h"
#include "common/errors.h"
#include "common/run_folder.h"
#include "frame.h"
#include "ratsim/scenarios/ratslam_system.h"
#include "ratsim/scenarios/runner.h"
#include "ratsim/scenarios/seqslam_system.h"
#include "ratslam/io/params_json.h"
#include "report/report.h"

namespace ratsim::python {

namespace {

std::string TypeName(py::handle obj) {
  return py::str(py::type::of(obj).attr("__name__")).cast<std::string>();
}

// A Python object as the system under test. Each frame it is given is the robot's view of the
// frame (Frame::FromObservation: no truth), and it answers with
//   an int >= 0     the place recalled,
//   None or -1      a new place (numbered by the runner: the n-th new place is n - 1),
//   (place, pose)   either of those with a pose estimate (x_m, y_m, yaw_rad) or None.
// An exception in process() propagates out of the run with its traceback.
class PySystem : public scenarios::SystemUnderTest {
 public:
  explicit PySystem(py::object obj) : obj_(std::move(obj)) {
    process_ = py::getattr(obj_, "process", py::none());
    if (!PyCallable_Check(process_.ptr())) {
      throw py::type_error("system: " + TypeName(obj_) + " has no callable process(frame)");
    }
    py::object takes = py::getattr(obj_, "takes", py::none());
    if (!takes.is_none()) {
      if (!PyCallable_Check(takes.ptr()))
        throw py::type_error("system: " + TypeName(obj_) + ".takes is not callable");
      takes_ = takes;
    }
    py::object name = py::getattr(obj_, "name", py::none());
    name_ = py::isinstance<py::str>(name) ? name.cast<std::string>() : TypeName(obj_);
  }

  std::string name() const override { return name_; }

  // Default: frames whose SLAM camera image arrived; with takes(frame), the object decides.
  bool Takes(const scenarios::Observation& o) const override {
    if (!takes_) return SystemUnderTest::Takes(o);
    const py::object answer = takes_(FrameFor(o));
    if (!py::isinstance<py::bool_>(answer)) {
      throw py::type_error(Where(o, "takes") + "returned " + TypeName(answer) +
                           ", expected a bool");
    }
    return answer.cast<bool>();
  }

  scenarios::PlaceDecision Process(const scenarios::Observation& o) override {
    const auto start = Clock::now();
    const py::object frame = FrameFor(o);
    cached_ = py::object();
    const auto called = Clock::now();
    const py::object answer = process_(frame);
    const auto answered = Clock::now();
    frame_s_ += std::chrono::duration<double>(called - start).count();
    process_s_ += std::chrono::duration<double>(answered - called).count();
    return Decision(answer, o);
  }

  // Wall time building Python frames, and inside process() (the call included).
  double frame_s() const { return frame_s_; }
  double process_s() const { return process_s_; }

 private:
  std::string Where(const scenarios::Observation& o, const char* method) const {
    return name_ + "." + method + "(frame) at frame " + std::to_string(o.frame) + ": ";
  }

  // The frame of this observation, made once for takes() and process().
  py::object FrameFor(const scenarios::Observation& o) const {
    const Key key{o.frame, o.stream_index, o.time_s};
    if (cached_ && key == cached_key_) return cached_;
    cached_ = py::cast(Frame::FromObservation(o, Info(o)));
    cached_key_ = key;
    return cached_;
  }

  // One StreamInfo per stream, shared by its frames (a new phase has a source, hence info, of its
  // own).
  std::shared_ptr<const sim::StreamInfo> Info(const scenarios::Observation& o) const {
    const sim::StreamInfo* i = o.info;
    if (!i) return nullptr;
    if (!info_ || info_source_ != i || info_->provenance != i->provenance ||
        info_->world != i->world || info_->seed != i->seed) {
      info_ = std::make_shared<const sim::StreamInfo>(*i);
      info_source_ = i;
    }
    return info_;
  }

  // An int >= 0, -1 or None, as a place; throws TypeError / ValueError naming the frame.
  void Place(py::handle value, const scenarios::Observation& o, scenarios::PlaceDecision* d) const {
    if (value.is_none()) {
      d->new_place = true;
      return;
    }
    if (py::isinstance<py::bool_>(value) || !PyIndex_Check(value.ptr())) {
      throw py::type_error(Where(o, "process") + "returned " + TypeName(value) + Expected());
    }
    const long long id =
        py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())).cast<long long>();
    if (id < -1 || id > std::numeric_limits<int>::max()) {
      throw py::value_error(Where(o, "process") + "returned place " + std::to_string(id) +
                            Expected());
    }
    if (id == -1) {
      d->new_place = true;
    } else {
      d->place_id = static_cast<int>(id);
    }
  }

  static std::string Expected() {
    return ", expected a place id (int >= 0), None or -1 for a new place, or (place, (x_m, y_m, "
           "yaw_rad))";
  }

  scenarios::PlaceDecision Decision(const py::object& r, const scenarios::Observation& o) const {
    scenarios::PlaceDecision d;
    if (!py::isinstance<py::tuple>(r)) {
      Place(r, o, &d);
      return d;
    }
    const auto t = r.cast<py::tuple>();
    if (t.size() != 2)
      throw py::type_error(Where(o, "process") + "returned a tuple of " + std::to_string(t.size()) +
                           Expected());
    Place(t[0], o, &d);
    if (t[1].is_none()) return d;
    if (!py::isinstance<py::sequence>(t[1]) || py::isinstance<py::str>(t[1]) ||
        py::len(t[1]) != 3) {
      throw py::type_error(Where(o, "process") + "returned pose " + TypeName(t[1]) +
                           ", expected (x_m, y_m, yaw_rad)");
    }
    const auto p = t[1].cast<py::sequence>();
    try {
      d.pose =
          scenarios::PoseEstimate{p[0].cast<double>(), p[1].cast<double>(), p[2].cast<double>()};
    } catch (const py::cast_error&) {
      throw py::type_error(Where(o, "process") +
                           "returned a pose that is not three numbers (x_m, y_m, yaw_rad)");
    }
    return d;
  }

  using Clock = std::chrono::steady_clock;
  py::object obj_, process_, takes_;
  std::string name_;
  double frame_s_ = 0, process_s_ = 0;
  using Key = std::tuple<std::int64_t, std::int64_t, double>;
  mutable py::object cached_;
  mutable Key cached_key_{-1, -1, 0};
  mutable std::shared_ptr<const sim::StreamInfo> info_;
  mutable const sim::StreamInfo* info_source_ = nullptr;
};

// Ctrl-C during a run: the runner stops after the current frame (its `stop` flag) and the run
// raises KeyboardInterrupt, writing nothing. Python's own handler only runs between bytecodes,
// which a long C++ loop never reaches; the previous handler is put back afterwards.
class InterruptGuard {
 public:
  InterruptGuard() {
    flag_.store(false);
    py::module_ threading = py::module_::import("threading");
    if (!threading.attr("current_thread")().is(threading.attr("main_thread")()))
      return;  // signals go to main
    struct sigaction sa {};
    sa.sa_handler = [](int) { flag_.store(true); };
    sigemptyset(&sa.sa_mask);
    installed_ = ::sigaction(SIGINT, &sa, &old_) == 0;
  }
  ~InterruptGuard() {
    if (installed_) ::sigaction(SIGINT, &old_, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  const std::atomic<bool>* flag() const { return &flag_; }
  void RaiseIfInterrupted() const {
    if (!flag_.load()) return;
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }

 private:
  static inline std::atomic<bool> flag_{false};
  struct sigaction old_ {};
  bool installed_ = false;
};

py::object NanToNone(double v) { return std::isnan(v) ? py::object(py::none()) : py::float_(v); }

py::dict ResultDict(const scenarios::RunResult& r) {
  py::dict d;
  d["system"] = r.system;
  d["frames_simulated"] = r.frames_simulated;
  d["frames_dropped"] = r.frames_dropped;
  d["simulated_s"] = r.simulated_s;
  py::list phases;
  for (const auto& p : r.phases) {
    py::dict pd;
    pd["scenario"] = p.scenario;
    pd["scored"] = p.scored;
    pd["frames"] = p.frames;
    pd["frames_s"] = p.frames_s;
    pd["laps_started"] = p.laps_started;
    phases.append(pd);
  }
  d["phases"] = phases;
  const nlohmann::json metrics = r.metrics.ToJson(/*with_extra=*/true);
  d["metrics"] = metrics.is_null() ? py::object(py::dict()) : ToPython(metrics);
  const scenarios::Coverage& c = r.metrics.coverage;
  py::dict coverage;
  coverage["frames"] = c.frames;
  coverage["dropped"] = c.dropped;
  coverage["undecided"] = c.undecided;
  coverage["decided"] = c.decided;
  coverage["with_truth"] = c.with_truth;
  coverage["decided_share"] = NanToNone(c.decided_share());
  d["coverage"] = coverage;
  py::list bounds;
  for (const auto& b : r.bounds) {
    py::dict bd;
    bd["metric"] = b.bound.metric;
    bd["value"] = NanToNone(b.value);
    bd["min"] = b.bound.min > -1e300 ? py::object(py::float_(b.bound.min)) : py::none();
    bd["max"] = b.bound.max < 1e300 ? py::object(py::float_(b.bound.max)) : py::none();
    bd["pass"] = b.pass;
    bounds.append(bd);
  }
  d["bounds"] = bounds;
  d["bounds_pass"] = r.bounds_pass;

  // Per frame taken, as arrays: what ratsim.score() takes back.
  const auto n = static_cast<py::ssize_t>(r.records.size());
  py::array_t<std::int64_t> frame(n);
  py::array_t<double> t(n), truth({n, py::ssize_t{3}}), pose({n, py::ssize_t{3}});
  py::array_t<std::int64_t> place(n), pass(n);
  py::array_t<bool> fresh(n), undecided(n), scored(n);
  auto fv = frame.mutable_unchecked<1>();
  auto tv = t.mutable_unchecked<1>();
  auto truth_v = truth.mutable_unchecked<2>();
  auto pose_v = pose.mutable_unchecked<2>();
  auto pv = place.mutable_unchecked<1>();
  auto passv = pass.mutable_unchecked<1>();
  auto nv = fresh.mutable_unchecked<1>();
  auto uv = undecided.mutable_unchecked<1>();
  auto sv = scored.mutable_unchecked<1>();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (py::ssize_t i = 0; i < n; ++i) {
    const scenarios::FrameRecord& rec = r.records[static_cast<size_t>(i)];
    const scenarios::PlaceDecision& dec = r.decisions[static_cast<size_t>(i)];
    fv(i) = rec.frame;
    tv(i) = rec.timestamp_s;
    truth_v(i, 0) = rec.truth ? rec.truth->x_m : nan;
    truth_v(i, 1) = rec.truth ? rec.truth->y_m : nan;
    truth_v(i, 2) = rec.truth ? rec.truth->yaw_rad : nan;
    pose_v(i, 0) = dec.pose ? dec.pose->x_m : nan;
    pose_v(i, 1) = dec.pose ? dec.pose->y_m : nan;
    pose_v(i, 2) = dec.pose ? dec.pose->yaw_rad : nan;
    pv(i) = dec.place_id;
    passv(i) = rec.pass;
    nv(i) = dec.new_place;
    uv(i) = dec.undecided;
    sv(i) = rec.scored;
  }
  py::dict records;
  records["frame"] = frame;
  records["timestamp_s"] = t;
  records["truth"] = truth;
  records["place_id"] = place;
  records["new_place"] = fresh;
  records["undecided"] = undecided;
  records["pose"] = pose;
  records["pass"] = pass;
  records["scored"] = scored;
  d["records"] = records;
  return d;
}

// "_trivial" (not advertised): recalls the first place forever, no work, the C++ twin of a
// trivial Python system, so bench/python_overhead.py can time the Python call alone.
class TrivialSystem : public scenarios::SystemUnderTest {
 public:
  std::string name() const override { return "_trivial"; }
  scenarios::PlaceDecision Process(const scenarios::Observation& o) override {
    scenarios::PlaceDecision d;
    d.new_place = o.frame == 0;
    d.place_id = o.frame == 0 ? -1 : 0;
    return d;
  }
};

// As `ratsim run --system NAME` (tools/cli/run.cpp): "seqslam.*" parameter overrides of the
// scenario (load_scenario(params=...)) go to SeqSLAM, and only with it.
std::unique_ptr<scenarios::SystemUnderTest> BuiltIn(const std::string& name,
                                                    const ScenarioHandle& h) {
  const auto seqslam_override = [](const std::string& a) { return a.rfind("seqslam.", 0) == 0; };
  if (name == "_trivial") return std::make_unique<TrivialSystem>();
  if (name == "ratslam") {
    for (const auto& a : h.options.overrides) {
      if (seqslam_override(a)) throw InputError("params: " + a + ": only with system 'seqslam'");
    }
    return std::make_unique<scenarios::RatSlamSystem>(h.scenario.slam);
  }
  if (name == "seqslam") {
    ratslam::SeqSlamParams p;
    try {
      for (const auto& a : h.options.overrides) {
        if (seqslam_override(a)) ratslam::ApplyOverride(a, &p);
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    return std::make_unique<scenarios::SeqSlamSystem>(p);
  }
  throw InputError("system: '" + name + "' is not a built-in system (ratslam, seqslam)");
}

// The load_scenario() call that resolves to this scenario, for summary.json's "command".
std::string Describe(const RunOptions& o) {
  std::vector<std::string> args;
  if (!o.scenario.empty()) args.push_back("'" + o.scenario.string() + "'");
  if (!o.replay.empty()) args.push_back("recording='" + o.replay.string() + "'");
  if (!o.world.empty()) args.push_back("world='" + o.world + "'");
  if (o.seed) args.push_back("seed=" + std::to_string(*o.seed));
  if (o.duration_s)
    args.push_back("duration_s=" + py::repr(py::float_(*o.duration_s)).cast<std::string>());
  if (!o.camera.empty()) args.push_back("camera='" + o.camera + "'");
  if (o.wheel_odometry) args.push_back("wheel_odometry=True");
  if (!o.overrides.empty()) {
    std::string p;
    for (const auto& a : o.overrides) {
      const auto eq = a.find('=');
      p += (p.empty() ? "" : ", ") + ("'" + a.substr(0, eq) + "': " + a.substr(eq + 1));
    }
    args.push_back("params={" + p + "}");
  }
  std::string text = "load_scenario(";
  for (size_t i = 0; i < args.size(); ++i) text += (i ? ", " : "") + args[i];
  return text + ")";
}

py::dict Run(py::handle scenario_obj, py::handle system_obj, py::object out, py::object max_frames,
             bool progress, py::object asset_dir) {
  const std::shared_ptr<ScenarioHandle> h = ToScenario(scenario_obj);
  std::string built_in = "ratslam";
  std::unique_ptr<PySystem> py_system;
  if (py::isinstance<py::str>(system_obj)) {
    built_in = system_obj.cast<std::string>();
    BuiltIn(built_in, *h);  // checks the name before anything is written
  } else if (!system_obj.is_none()) {
    py_system = std::make_unique<PySystem>(py::reinterpret_borrow<py::object>(system_obj));
  }
  const long long frames = max_frames.is_none() ? -1 : max_frames.cast<long long>();
  if (!max_frames.is_none() && frames < 1) throw InputError("max_frames: must be >= 1");

  InterruptGuard interrupt;
  scenarios::RunResult result;
  py::dict d;
  if (out.is_none()) {
    std::unique_ptr<scenarios::SystemUnderTest> own;
    scenarios::SystemUnderTest* system = py_system.get();
    if (!system) system = (own = BuiltIn(built_in, *h)).get();
    scenarios::RunnerOptions ro;
    ro.recording = h->options.replay;
    if (!asset_dir.is_none()) ro.asset_dir = ToPath(asset_dir);
    ro.max_frames = frames;
    ro.stop = interrupt.flag();
    // The runner scores RatSLAM's fusion itself (Metrics::fusion), as `ratsim run` reports it.
    result = scenarios::RunScenario(h->scenario, *system, ro);
    interrupt.RaiseIfInterrupted();
    d = ResultDict(result);
    d["out"] = py::none();
    d["summary"] = py::none();
  } else {
    // As `ratsim run SCENARIO --out DIR` (tools/main.cpp): checked target, a temporary folder
    // moved into place only when everything, report included, was written.
    RunOptions o = h->options;
    o.system = built_in;
    o.max_frames = frames;
    o.quiet = !progress;
    o.stop = interrupt.flag();
    const std::filesystem::path target = ToPath(out);
    o.command_line = "python: ratsim.run(" + Describe(o) + ", " +
                     (py_system ? py_system->name() : "'" + built_in + "'") + ", out='" +
                     target.string() + "')";
    OutputRules rules;
    for (const auto& p : {o.scenario, o.replay}) {
      if (!p.empty()) rules.inputs.push_back(p);
    }
    RunFolder folder(target, FolderKind::kRun, rules);
    std::unique_ptr<scenarios::SystemUnderTest> trivial;
    if (built_in == "_trivial") trivial = BuiltIn(built_in, *h);
    scenarios::SystemUnderTest* external = py_system ? py_system.get() : trivial.get();
    const nlohmann::json summary = RunLive(o, folder, external, &result);
    interrupt.RaiseIfInterrupted();
    WriteRunReport(folder.dir());
    folder.Commit();
    d = ResultDict(result);
    d["out"] = target.string();
    d["summary"] = ToPython(summary);
  }
  if (py_system) {
    py::dict timing;
    timing["frame_s"] = py_system->frame_s();
    timing["process_s"] = py_system->process_s();
    d["python_timing"] = timing;
  } else {
    d["python_timing"] = py::none();
  }
  return d;
}

}  // namespace

void BindRun(py::module_& m) {
  m.def("_run", &Run, py::arg("scenario"), py::arg("system"), py::arg("out"), py::arg("max_frames"),
        py::arg("progress"), py::arg("asset_dir"));
}

}  // namespace ratsim::python
