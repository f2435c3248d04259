#include "cli/jobs.h"

#include <algorithm>
#include <thread>

#include <fmt/format.h>

#include "common/errors.h"
#include "common/run_folder.h"

namespace ratsim {

namespace fs = std::filesystem;

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

fs::path SelfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("ratsim") : p;
}

std::string EmitJobs(const fs::path& folder, const std::string& name, const std::vector<std::string>& commands,
                     const std::string& emit, const std::string& then) {
  if (emit != "gnu-parallel" && emit != "slurm") {
    throw InputError("--emit: '" + emit + "' is not gnu-parallel or slurm");
  }
  if (commands.empty()) throw InputError("--emit: no jobs to write");
  // Absolute: a runner starts the jobs from its own working directory (Slurm: where sbatch ran).
  const fs::path dir = fs::absolute(folder);
  // The script's #SBATCH lines double-quote the folder (below); checked before anything is written.
  if (emit == "slurm" && dir.string().find_first_of("\"\n") != std::string::npos) {
    throw InputError("--emit slurm: the folder " + dir.string() + " has a double quote or newline in its path");
  }
  std::string jobs;
  for (const auto& c : commands) jobs += c + "\n";
  const fs::path list = dir / "jobs.txt";
  WriteTextFile(list, jobs);
  const std::string after = then.empty() ? "" : " && " + then;
  if (emit == "gnu-parallel") {
    return fmt::format("{} jobs written to {}\nrun them with:\n  parallel -j {} < {}{}\n", commands.size(),
                       list.string(), std::max(1u, std::thread::hardware_concurrency()),
                       ShellQuote(list.string()), after);
  }
  const fs::path script = dir / (name + ".slurm");
  // sbatch splits #SBATCH lines at blanks outside double quotes (it reads no shell quoting).
  WriteTextFile(script, fmt::format("#!/bin/bash\n"
                                    "# One array task per line of {0}; submit with: sbatch {1}\n"
                                    "#SBATCH --job-name=ratsim-{2}\n"
                                    "#SBATCH --array=0-{3}\n"
                                    "#SBATCH --cpus-per-task=1\n"
                                    "#SBATCH --chdir=\"{4}\"\n"
                                    "#SBATCH --output=\"{4}/slurm-%a.log\"\n"
                                    "set -euo pipefail\n"
                                    "job=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" {5})\n"
                                    "if [ -z \"$job\" ]; then\n"
                                    "  echo \"no line $((SLURM_ARRAY_TASK_ID + 1)) in jobs.txt\" >&2\n"
                                    "  exit 1\n"
                                    "fi\n"
                                    "exec bash -c \"$job\"\n"
                                    "{6}",
                                    list.string(), ShellQuote(script.string()), name, commands.size() - 1, dir.string(),
                                    ShellQuote(list.string()), then.empty() ? "" : "# When every task is done: " + then + "\n"));
  return fmt::format("{} jobs: submit with `sbatch {}`{}\n", commands.size(), ShellQuote(script.string()),
                     then.empty() ? "" : ", then run `" + then + "`");
}

}  // namespace ratsim
