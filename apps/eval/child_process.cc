#include "apps/eval/child_process.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "sensors/interrupt_cleanup.h"

extern char** environ;

namespace tofslam::pipeline {

int RunChild(const std::vector<std::string>& argv, const std::string& stdout_path,
             const std::string& stderr_path) {
  if (argv.empty()) throw std::runtime_error("RunChild: no program given");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const int flags = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC;
  posix_spawn_file_actions_addopen(
      &actions, 1, stdout_path.empty() ? "/dev/null" : stdout_path.c_str(), flags, 0644);
  posix_spawn_file_actions_addopen(
      &actions, 2, stderr_path.empty() ? "/dev/null" : stderr_path.c_str(), flags, 0644);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) throw std::runtime_error(argv[0] + ": cannot start: " + std::strerror(err));
  SetChildToSignal(pid);  // SIGINT / SIGTERM of this process reach the child too
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      SetChildToSignal(0);
      throw std::runtime_error(argv[0] + ": waitpid: " + std::strerror(errno));
    }
  }
  SetChildToSignal(0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
}

std::string JoinArgv(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    const bool plain = !a.empty() && a.find_first_of(" '\"\\$") == std::string::npos;
    line += plain ? a : "'" + a + "'";
  }
  return line;
}

}  // namespace tofslam::pipeline
