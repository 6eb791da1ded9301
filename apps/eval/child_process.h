// Runs another tofslam tool as a child process (posix_spawn with an argv: no shell, no quoting),
// its stdout and stderr going to files. The benchmark uses it where a cell needs a process of its
// own, so that its time and peak memory are its own.
#pragma once

#include <string>
#include <vector>

namespace tofslam::pipeline {

// Runs argv[0] with argv, waits, and returns its exit code (128 + N when killed by signal N).
// stdout / stderr go to the named files (created or truncated; empty: /dev/null). While it runs,
// SIGINT / SIGTERM of this process are passed on to it (sensors/interrupt_cleanup.h). Throws
// std::runtime_error naming the program when it cannot be started.
int RunChild(const std::vector<std::string>& argv, const std::string& stdout_path,
             const std::string& stderr_path);

// The argv as one line for messages and recipes ("a 'b c' d"; not for a shell).
std::string JoinArgv(const std::vector<std::string>& argv);

}  // namespace tofslam::pipeline
