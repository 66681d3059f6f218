// A program started by gateway_bench (gyrogate, minimal_relay): fork + execv, its stdout and
// stderr appended to a log file, stopped with SIGTERM.
//
// Ownership: a ChildProcess owns the child. It is move-only; the destructor of the object that
// owns it last kills a child that is still running (SIGKILL) and reaps it, so that a benchmark
// that fails half way leaves no process behind.
// Thread-safety: none; one thread uses it.
// Errors: start() reports a failed fork; a failed exec shows up as exit code 127 and a line in
// the log.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "model/expected.hpp"

namespace gyrogate::bench {

class ChildProcess {
 public:
  // argv[0] is the program's path.
  [[nodiscard]] static Expected<ChildProcess> start(const std::vector<std::string>& argv,
                                                    const std::filesystem::path& log);

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ~ChildProcess();

  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  [[nodiscard]] std::string log() const;
  // False once the child has exited (reaps it).
  bool running();
  // Waits until the log contains `text` (true), the child exited, or `limit` passed (false).
  bool wait_for_log(const std::string& text, std::chrono::milliseconds limit);
  // SIGTERM, then waits up to `limit`; the exit code, or nullopt when it was killed by a signal
  // or did not exit in time (it is then killed by the destructor).
  std::optional<int> stop(std::chrono::milliseconds limit);

 private:
  ChildProcess(pid_t pid, std::filesystem::path log) : pid_(pid), log_(std::move(log)) {}
  std::optional<int> wait_exit(std::chrono::milliseconds limit);

  pid_t pid_ = -1;
  std::filesystem::path log_;
  bool exited_ = false;
  int status_ = 0;
};

}  // namespace gyrogate::bench
