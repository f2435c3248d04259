// A MuJoCo world: model and data owned together, loaded from an MJCF file or string, stepped at
// the model's fixed time step. MuJoCo's own error and warning handlers are replaced on first
// use: errors become SimError exceptions (never the default handler, which waits on stdin and
// writes MUJOCO_LOG.TXT), warnings are kept for the caller to read.
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ratsim::sim {

struct SimError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Routes mju_user_error / mju_user_warning to this module. Idempotent, thread-safe.
void InstallMujocoHandlers();

// Warnings MuJoCo raised on this thread since the last call, and clears them.
std::vector<std::string> TakeMujocoWarnings();

class World {
 public:
  // Throws SimError "FILE: MESSAGE" (MuJoCo's parser message names the element and line).
  static World FromFile(const std::filesystem::path& mjcf);
  // `name` stands in for the file name in error messages; relative asset paths are unsupported.
  static World FromString(const std::string& mjcf, const std::string& name = "inline.xml");

  World(World&&) noexcept = default;
  World& operator=(World&&) noexcept = default;

  mjModel* model() { return model_.get(); }
  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }

  // One physics step of model()->opt.timestep seconds. Throws SimError if the state went
  // non-finite (MuJoCo would otherwise reset it silently with a warning).
  void Step();
  double time_s() const { return data_->time; }
  double timestep_s() const { return model_->opt.timestep; }
  // Back to the initial state (qpos0, zero velocity, time 0).
  void Reset();

  // Ids by name; throw SimError naming the missing element.
  int BodyId(const std::string& name) const;
  int GeomId(const std::string& name) const;
  int SiteId(const std::string& name) const;
  int CameraId(const std::string& name) const;
  int LightId(const std::string& name) const;
  int ActuatorId(const std::string& name) const;
  const std::string& source() const { return source_; }

 private:
  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  World(mjModel* m, std::string source);
  int Id(int type, const std::string& name, const char* kind) const;

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  std::string source_;
};

}  // namespace ratsim::sim
