// Helpers of the folder harnesses: the fuzzed bytes become the text files of a dataset folder.
//
// An input is a list of files, each introduced by a line "==> relative/path":
//   ==> rgb.txt
//   1305031102.175304 rgb/1305031102.175304.png
//   ==> rgb/1305031102.175304.png
//   x
// Paths that would leave the folder are skipped, so the fuzzer only ever writes below it.
#pragma once

#include <unistd.h>

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace ratsim::fuzz {

namespace fs = std::filesystem;

// One empty folder per process, emptied before every input and removed at exit.
class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& name)
      : root_(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {}
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  const fs::path& Reset() {
    fs::remove_all(root_);
    fs::create_directories(root_);
    return root_;
  }

 private:
  fs::path root_;
};

// A path made of plain names (letters, digits, '.', '_', '-'), neither "." nor "..", at most
// four deep.
inline bool SafeRelativePath(const std::string& p) {
  if (p.empty() || p.size() > 200 || p.front() == '/' || p.back() == '/') return false;
  int depth = 0;
  size_t start = 0;
  while (start <= p.size()) {
    size_t end = p.find('/', start);
    if (end == std::string::npos) end = p.size();
    const std::string part = p.substr(start, end - start);
    if (part.empty() || part == "." || part == ".." || ++depth > 4) return false;
    for (unsigned char c : part) {
      if (!std::isalnum(c) && c != '.' && c != '_' && c != '-') return false;
    }
    start = end + 1;
  }
  return true;
}

// The files an input describes, in order (a later file of the same path replaces the earlier).
inline std::vector<std::pair<std::string, std::string>> SplitFiles(const std::uint8_t* data,
                                                                   size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string marker = "==> ";
  std::vector<std::pair<std::string, std::string>> files;
  size_t pos = text.compare(0, marker.size(), marker) == 0 ? 0 : text.find("\n" + marker);
  if (pos != 0 && pos != std::string::npos) ++pos;
  while (pos != std::string::npos && files.size() < 32) {
    const size_t name_end = text.find('\n', pos);
    const std::string name =
        text.substr(pos + marker.size(), name_end == std::string::npos ? std::string::npos
                                                                       : name_end - pos - marker.size());
    if (name_end == std::string::npos) {
      files.emplace_back(name, "");
      break;
    }
    size_t next = text.find("\n" + marker, name_end);
    // The newline before the next marker ends the file's last line and stays with it.
    const size_t body_end = next == std::string::npos ? text.size() : next + 1;
    files.emplace_back(name, text.substr(name_end + 1, body_end - name_end - 1));
    pos = next == std::string::npos ? next : next + 1;
  }
  return files;
}

// Writes the files of an input below `root`, skipping unsafe paths and clashes (a file where a
// folder is wanted).
inline void LayOut(const fs::path& root, const std::uint8_t* data, size_t size) {
  for (const auto& [name, body] : SplitFiles(data, size)) {
    if (!SafeRelativePath(name)) continue;
    const fs::path file = root / name;
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    if (ec || fs::is_directory(file, ec)) continue;
    std::ofstream(file, std::ios::binary) << body;
  }
}

// Writes the input to one file.
inline void WriteBytes(const fs::path& file, const std::uint8_t* data, size_t size) {
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(data),
                                              static_cast<std::streamsize>(size));
}

}  // namespace ratsim::fuzz
