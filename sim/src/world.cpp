#include "ratsim/sim/world.h"

#include <cmath>
#include <cstring>
#include <mutex>

namespace ratsim::sim {
namespace {

thread_local std::vector<std::string> t_warnings;

// MuJoCo calls these from C frames; it is built so that C++ exceptions unwind through them.
void OnError(const char* msg) { throw SimError(std::string("MuJoCo error: ") + msg); }
void OnWarning(const char* msg) { t_warnings.emplace_back(msg); }

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = OnError;
    mju_user_warning = OnWarning;
  });
}

std::vector<std::string> TakeMujocoWarnings() {
  std::vector<std::string> out;
  out.swap(t_warnings);
  return out;
}

World::World(mjModel* m, std::string source) : model_(m), data_(nullptr), source_(std::move(source)) {
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw SimError(source_ + ": could not allocate simulation data");
  mj_forward(model_.get(), data_.get());
}

World World::FromFile(const std::filesystem::path& mjcf) {
  InstallMujocoHandlers();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(mjcf, ec)) throw SimError(mjcf.string() + ": no such file");
  char err[1024] = "";
  mjModel* m = mj_loadXML(mjcf.c_str(), nullptr, err, sizeof(err));
  if (!m) throw SimError(mjcf.string() + ": " + Trim(err));
  return World(m, mjcf.string());
}

World World::FromString(const std::string& mjcf, const std::string& name) {
  InstallMujocoHandlers();
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  struct VfsGuard {
    mjVFS* v;
    ~VfsGuard() { mj_deleteVFS(v); }
  } guard{&vfs};
  if (mj_makeEmptyFileVFS(&vfs, name.c_str(), static_cast<int>(mjcf.size())) != 0) {
    throw SimError(name + ": could not stage the model text");
  }
  std::memcpy(vfs.filedata[vfs.nfile - 1], mjcf.data(), mjcf.size());
  char err[1024] = "";
  mjModel* m = mj_loadXML(name.c_str(), &vfs, err, sizeof(err));
  if (!m) throw SimError(name + ": " + Trim(err));
  return World(m, name);
}

void World::Step() {
  mj_step(model_.get(), data_.get());
  for (int i = 0; i < model_->nq; ++i) {
    if (!std::isfinite(data_->qpos[i])) {
      throw SimError(source_ + ": simulation state became non-finite at t = " +
                     std::to_string(data_->time) + " s");
    }
  }
}

void World::Reset() {
  mj_resetData(model_.get(), data_.get());
  mj_forward(model_.get(), data_.get());
}

int World::Id(int type, const std::string& name, const char* kind) const {
  const int id = mj_name2id(model_.get(), type, name.c_str());
  if (id < 0) throw SimError(source_ + ": no " + kind + " named '" + name + "'");
  return id;
}

int World::BodyId(const std::string& n) const { return Id(mjOBJ_BODY, n, "body"); }
int World::GeomId(const std::string& n) const { return Id(mjOBJ_GEOM, n, "geom"); }
int World::SiteId(const std::string& n) const { return Id(mjOBJ_SITE, n, "site"); }
int World::CameraId(const std::string& n) const { return Id(mjOBJ_CAMERA, n, "camera"); }
int World::LightId(const std::string& n) const { return Id(mjOBJ_LIGHT, n, "light"); }
int World::ActuatorId(const std::string& n) const { return Id(mjOBJ_ACTUATOR, n, "actuator"); }

}  // namespace ratsim::sim
