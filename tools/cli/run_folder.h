// A run folder written as a whole: files go to a hidden temporary folder beside the target,
// which replaces the target only when everything succeeded. A failed or interrupted run leaves
// the previous contents of the target untouched and no half-written files.
#pragma once

#include <filesystem>
#include <string>

namespace ratsim {

class RunFolder {
 public:
  // Throws InputError when target exists and is neither empty nor an earlier run folder (marked
  // by the file .ratsim-run), so a typo cannot wipe unrelated data.
  explicit RunFolder(const std::filesystem::path& target);
  ~RunFolder();  // removes the temporary folder unless Commit() succeeded
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  // Where to write files now.
  const std::filesystem::path& dir() const { return tmp_; }
  // Where the files end up after Commit().
  const std::filesystem::path& target() const { return target_; }
  std::filesystem::path operator/(const std::string& name) const { return tmp_ / name; }
  // Moves the temporary folder into place.
  void Commit();

 private:
  std::filesystem::path target_, tmp_;
  bool committed_ = false;
};

// Writes text to a file, throwing std::runtime_error naming it on failure.
void WriteTextFile(const std::filesystem::path& file, const std::string& text);

}  // namespace ratsim
