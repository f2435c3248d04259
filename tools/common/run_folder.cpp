#include "common/run_folder.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/errors.h"

namespace ratsim {

namespace fs = std::filesystem;

namespace {

// In a temporary folder only: which host and process writes it, so a later command can tell a
// dead writer's leftovers from a live one's. Removed before the folder is moved into place (the
// folder's bytes do not depend on the process).
constexpr char kWriterFile[] = ".ratsim-writer";

constexpr FolderKind kKinds[] = {FolderKind::kRun,   FolderKind::kRecording, FolderKind::kDataset,
                                 FolderKind::kRender, FolderKind::kSweep,    FolderKind::kBatch,
                                 FolderKind::kSample, FolderKind::kReproduction};

// Absolute, with symlinks and "..": resolved as far as the path exists, no trailing separator.
fs::path Resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p), ec);
  if (ec) r = fs::absolute(p).lexically_normal();
  if (r.filename().empty() && r.has_parent_path() && r != r.root_path()) r = r.parent_path();
  return r;
}

// True when inner is outer or lies inside it (both Resolved).
bool Contains(const fs::path& outer, const fs::path& inner) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *o != *i) return false;
  }
  return true;
}

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

// The value of `key=` in a writer file, or "".
std::string WriterField(const fs::path& file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  }
  return "";
}

// A process of this host with that id no longer exists.
bool ProcessGone(const std::string& pid_text) {
  if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) return false;
  const long pid = std::stol(pid_text);
  return pid > 0 && kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

std::string KindName(FolderKind kind) {
  switch (kind) {
    case FolderKind::kRun: return "run folder";
    case FolderKind::kRecording: return "recording";
    case FolderKind::kDataset: return "dataset";
    case FolderKind::kRender: return "render folder";
    case FolderKind::kSweep: return "sweep folder";
    case FolderKind::kBatch: return "batch folder";
    case FolderKind::kSample: return "sample sequence";
    case FolderKind::kReproduction: return "reproduction folder";
  }
  return "folder";
}

std::string MarkerName(FolderKind kind) {
  switch (kind) {
    case FolderKind::kRun: return ".ratsim-run";
    case FolderKind::kRecording: return ".ratsim-recording";
    case FolderKind::kDataset: return ".ratsim-dataset";
    case FolderKind::kRender: return ".ratsim-render";
    case FolderKind::kSweep: return ".ratsim-sweep";
    case FolderKind::kBatch: return ".ratsim-batch";
    case FolderKind::kSample: return ".ratsim-sample";
    case FolderKind::kReproduction: return ".ratsim-reproduction";
  }
  return ".ratsim";
}

std::optional<FolderKind> MarkedKind(const fs::path& folder) {
  std::error_code ec;
  for (FolderKind k : kKinds) {
    if (fs::exists(folder / MarkerName(k), ec)) return k;
  }
  return std::nullopt;
}

void CheckOutputFolder(const fs::path& target, FolderKind kind, const OutputRules& rules) {
  if (target.empty()) throw InputError("--out: empty path; name the " + KindName(kind) + " to write");
  const fs::path resolved = Resolved(target);
  for (const fs::path& input : rules.inputs) {
    if (input.empty()) continue;
    if (Contains(resolved, Resolved(input))) {
      throw InputError(target.string() + ": " +
                       (Resolved(input) == resolved ? "is" : "contains") + " this command's input " +
                       input.string() + "; choose another --out");
    }
  }
  std::error_code ec;
  if (!fs::exists(resolved, ec)) return;
  if (!fs::is_directory(resolved, ec)) throw InputError(target.string() + ": exists and is not a folder");
  if (fs::is_empty(resolved, ec)) return;
  const std::optional<FolderKind> marked = MarkedKind(resolved);
  if (!marked) {
    throw InputError(target.string() + ": folder is not empty and was not written by ratsim; choose another --out");
  }
  if (*marked != kind && !rules.force) {
    throw InputError(target.string() + ": holds a ratsim " + KindName(*marked) + ", not a " + KindName(kind) +
                     "; choose another --out (or --force to replace it)");
  }
}

void MarkFolder(const fs::path& folder, FolderKind kind) {
  WriteTextFile(folder / MarkerName(kind),
                "written by ratsim (" + KindName(kind) + "); a later ratsim command of the same kind may replace this folder\n");
}

int CleanStaleTemporaries(const fs::path& target) {
  std::error_code ec;
  const std::string partial = "." + target.filename().string() + ".partial-";
  const std::string old = "." + target.filename().string() + ".old-";
  int cleaned = 0;
  for (const auto& e : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(partial, 0) == 0) {
      // The writer file says which host and process made it: only a dead local one's goes.
      const fs::path writer = e.path() / kWriterFile;
      if (WriterField(writer, "host") != HostName() || !ProcessGone(WriterField(writer, "pid"))) continue;
      if (fs::remove_all(e.path(), ec) > 0) ++cleaned;
    } else if (name.rfind(old, 0) == 0 && ProcessGone(name.substr(old.size()))) {
      // The previous target, moved aside by a commit that died half-way: put it back if nothing
      // replaced it, else it is superseded.
      if (!fs::exists(target, ec)) {
        fs::rename(e.path(), target, ec);
      } else {
        fs::remove_all(e.path(), ec);
      }
      if (!ec) ++cleaned;
    }
  }
  return cleaned;
}

RunFolder::RunFolder(const fs::path& target, FolderKind kind, const OutputRules& rules) {
  CheckOutputFolder(target, kind, rules);
  target_ = fs::absolute(target).lexically_normal();
  if (target_.filename().empty()) target_ = target_.parent_path();
  std::error_code ec;
  fs::create_directories(target_.parent_path(), ec);
  if (ec) throw InputError(target_.parent_path().string() + ": cannot create folder: " + ec.message());
  CleanStaleTemporaries(target_);
  tmp_ = target_.parent_path() / ("." + target_.filename().string() + ".partial-" + std::to_string(getpid()));
  fs::remove_all(tmp_, ec);
  fs::create_directories(tmp_, ec);
  if (ec) throw InputError(tmp_.string() + ": cannot create folder: " + ec.message());
  MarkFolder(tmp_, kind);
  WriteTextFile(tmp_ / kWriterFile, "host=" + HostName() + "\npid=" + std::to_string(getpid()) + "\n");
}

RunFolder::~RunFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
}

void RunFolder::Commit() {
  std::error_code ec;
  fs::remove(tmp_ / kWriterFile, ec);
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
