// A child process whose standard output and error go to a log file: the daemon as the tests and
// the benchmarks run it (start, wait for a line of its log, stop with SIGTERM).
//
// Ownership: owns the ChildProcess (killed and reaped by the destructor if it still runs); the
// log file stays on disk. Move-only. Thread-safety: none; one thread uses an object.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "posix/child_process.hpp"

namespace gyrogate::posix {

enum class LogMode : bool { kTruncate, kAppend };

class LoggedChild {
 public:
  // Opens (creates) `log` with `mode` in the calling process, before any switch of user in
  // options.run_as, and starts argv with standard output and error into it (standard input
  // /dev/null). options.stdout_fd and stderr_fd are ignored.
  [[nodiscard]] static Expected<LoggedChild> start(const std::vector<std::string>& argv,
                                                   const std::filesystem::path& log,
                                                   ChildOptions options = {},
                                                   LogMode mode = LogMode::kTruncate);

  [[nodiscard]] pid_t pid() const noexcept { return child_.pid(); }
  [[nodiscard]] ChildProcess& process() noexcept { return child_; }
  [[nodiscard]] const std::filesystem::path& log_path() const noexcept { return log_; }
  // The whole log as written so far ("" when it cannot be read).
  [[nodiscard]] std::string log() const;
  // How often `text` occurs in the log.
  [[nodiscard]] std::size_t count_in_log(const std::string& text) const;
  // Waits until the log contains `text` (true), or the child exited or `limit` passed without it
  // (false). Looks every 5 ms.
  bool wait_for_log(const std::string& text, std::chrono::milliseconds limit);

  [[nodiscard]] bool running() { return child_.running(); }
  void signal(int signal_number) const { child_.signal(signal_number); }
  std::optional<int> wait_exit(std::chrono::milliseconds limit) { return child_.wait_exit(limit); }
  std::optional<int> stop(std::chrono::milliseconds limit) { return child_.stop(limit); }

 private:
  LoggedChild(ChildProcess child, std::filesystem::path log)
      : child_(std::move(child)), log_(std::move(log)) {}

  ChildProcess child_;
  std::filesystem::path log_;
};

}  // namespace gyrogate::posix
