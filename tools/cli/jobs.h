// Job lists for runners outside this process: one shell command per line (jobs.txt) for GNU
// parallel, and a Slurm array script that runs line $SLURM_ARRAY_TASK_ID + 1. Used by sweeps
// and batch dataset generation.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ratsim {

// Single-quoted for sh.
std::string ShellQuote(const std::string& s);
// This executable's absolute path (for commands that must find it again).
std::filesystem::path SelfExecutable();

// Writes dir/jobs.txt and, for emit == "slurm", dir/<name>.slurm. Returns the text telling the
// user how to run them and what to run afterwards (`then`, may be empty).
std::string EmitJobs(const std::filesystem::path& dir, const std::string& name,
                     const std::vector<std::string>& commands, const std::string& emit,
                     const std::string& then);

}  // namespace ratsim
