#include "cli/run_folder.h"

#include <unistd.h>

#include <fstream>
#include <stdexcept>

#include "cli/errors.h"

namespace ratsim {

namespace fs = std::filesystem;

namespace {
// Marks a folder as ratsim's, so a later run may replace it.
constexpr char kMarker[] = ".ratsim-run";
}  // namespace

RunFolder::RunFolder(const fs::path& target) : target_(fs::absolute(target).lexically_normal()) {
  std::error_code ec;
  if (target_.filename().empty()) target_ = target_.parent_path();
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_, ec)) throw InputError(target.string() + ": exists and is not a folder");
    if (!fs::is_empty(target_, ec) && !fs::exists(target_ / kMarker, ec)) {
      throw InputError(target.string() +
                       ": folder is not empty and was not written by ratsim; choose another --out");
    }
  }
  fs::create_directories(target_.parent_path(), ec);
  if (ec) throw InputError(target_.parent_path().string() + ": cannot create folder: " + ec.message());
  tmp_ = target_.parent_path() / ("." + target_.filename().string() + ".partial-" + std::to_string(getpid()));
  fs::remove_all(tmp_, ec);
  fs::create_directories(tmp_, ec);
  if (ec) throw InputError(tmp_.string() + ": cannot create folder: " + ec.message());
  WriteTextFile(tmp_ / kMarker, "written by ratsim; the folder may be replaced by a later run\n");
}

RunFolder::~RunFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

void RunFolder::Commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(target_, ec)) {
    old = target_.parent_path() / ("." + target_.filename().string() + ".old-" + std::to_string(getpid()));
    fs::remove_all(old, ec);
    fs::rename(target_, old, ec);
    if (ec) throw std::runtime_error(target_.string() + ": cannot replace: " + ec.message());
  }
  fs::rename(tmp_, target_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, target_, ec);
    throw std::runtime_error(target_.string() + ": cannot move the run into place");
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

void WriteTextFile(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace ratsim
