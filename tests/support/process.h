// Starting a real binary for integration tests: its stderr is read line by line
// from a pipe, signals can be sent, and the exit status waited for with a deadline.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace physiod::test {

class Process {
 public:
  // argv[0] is the program path. env entries are added to the current environment.
  Process(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env = {});
  ~Process();  // kills the process if still running
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // Waits for a stderr line containing `needle`; returns the line, or nullopt at
  // timeout or end of output.
  std::optional<std::string> wait_for_line(const std::string& needle, std::chrono::milliseconds timeout);
  void signal(int signo);
  // Exit code (or 128 + signal) once exited within timeout; nullopt otherwise.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  // Everything read from stderr so far.
  const std::string& output() const { return output_; }
  pid_t pid() const { return pid_; }

 private:
  bool read_some(std::chrono::milliseconds timeout);
  pid_t pid_ = -1;
  int err_fd_ = -1;
  std::string output_;
  std::size_t scanned_ = 0;
  std::optional<int> status_;
};

// Runs a command to completion and returns {exit code, stdout + stderr}.
struct RunResult {
  int exit_code;
  std::string out;
  std::string err;
};
RunResult run(const std::vector<std::string>& argv, const std::string& stdin_text = {});

}  // namespace physiod::test
