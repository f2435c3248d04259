// Output folders written as a whole: files go to a hidden temporary folder beside the target,
// which replaces the target only when everything succeeded. A failed or interrupted command
// leaves the previous contents of the target untouched and no half-written files.
//
// An output folder is replaced only when it is safe: it is new or empty, or it carries the
// marker of a folder of the same kind (a run replaces a run, never a recording), and it neither
// is nor contains one of the command's inputs. `force` overrides the kind check alone.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ratsim {

// What a ratsim output folder holds; each kind has its own marker file (.ratsim-run, ...).
enum class FolderKind { kRun, kRecording, kDataset, kRender, kSweep, kBatch, kSample, kReproduction };

// "run folder", "recording", ... for messages.
std::string KindName(FolderKind kind);
// The marker file's name, e.g. ".ratsim-run".
std::string MarkerName(FolderKind kind);
// The kind whose marker the folder carries, if any.
std::optional<FolderKind> MarkedKind(const std::filesystem::path& folder);

struct OutputRules {
  std::vector<std::filesystem::path> inputs;  // files and folders the command reads
  bool force = false;                         // replace a ratsim folder of another kind
};

// Throws InputError (with the reason and what to do) when writing `kind` to target could lose
// data: target is empty text, a file, a non-empty folder without a ratsim marker, a ratsim
// folder of another kind (unless rules.force), or it is or contains one of rules.inputs.
void CheckOutputFolder(const std::filesystem::path& target, FolderKind kind, const OutputRules& rules);

// Writes the marker of `kind` into folder (which must exist).
void MarkFolder(const std::filesystem::path& folder, FolderKind kind);

class RunFolder {
 public:
  // Checks target with CheckOutputFolder, removes temporary folders that earlier ratsim
  // processes on this host left beside it when they died, and makes the temporary folder.
  explicit RunFolder(const std::filesystem::path& target, FolderKind kind = FolderKind::kRun,
                     const OutputRules& rules = {});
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

// Removes `.NAME.partial-PID` folders beside target whose process, on this host, is gone, and
// puts back a `.NAME.old-PID` (the previous target, moved aside by a process that died while
// replacing it) when target itself is missing. Returns how many entries it removed or restored.
int CleanStaleTemporaries(const std::filesystem::path& target);

// Writes text to a file, throwing std::runtime_error naming it on failure.
void WriteTextFile(const std::filesystem::path& file, const std::string& text);

}  // namespace ratsim
