// A program run as a child with text on its standard input, its standard output and error
// collected, and a deadline: the socketpair and pipes, the poll loop that writes and reads
// without deadlock (either side may fill its pipe first), the kill at the deadline.
//
// The child's pipes are close-on-exec, so no other child started meanwhile inherits them; every
// descriptor opened here is closed before run_piped returns, and the child is reaped (killed
// first when it is still running), whatever the outcome. Blocks the calling thread; any thread.
#pragma once

#include <sys/wait.h>

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::posix {

struct PipedRunOptions {
  bool search_path = true;  // argv[0] looked up in PATH (ChildOptions::search_path)
  // Longer than this, the child is killed with SIGKILL and the run fails (step "timeout").
  std::chrono::duration<double> timeout{60.0};
  // Standard error kept: reading stops appending once this much is held.
  std::size_t max_stderr_bytes = 1 << 16;
};

struct PipedRunOutput {
  int wait_status = 0;  // waitpid(2)'s status: WIFEXITED, WEXITSTATUS, WIFSIGNALED, ...
  std::string out;      // all of the child's standard output
  std::string err;      // its standard error, up to about max_stderr_bytes
  // Bytes of `input` the child took; less than input.size() when it closed its standard input
  // (or exited) early.
  std::size_t input_written = 0;

  // How the child ended: its exit code, or the signal that killed it (each nullopt otherwise).
  [[nodiscard]] std::optional<int> exit_code() const {
    return WIFEXITED(wait_status) ? std::optional<int>(WEXITSTATUS(wait_status)) : std::nullopt;
  }
  [[nodiscard]] std::optional<int> killed_by() const {
    return WIFSIGNALED(wait_status) ? std::optional<int>(WTERMSIG(wait_status)) : std::nullopt;
  }
};

// The child ran to its end (whatever its exit status): its output. Errors: `where` names the
// step that failed, one of "pipe" (a pipe could not be made), "start" (the program could not
// be started; `what` is ChildProcess::spawn's errno text), "nonblocking" (fcntl O_NONBLOCK),
// "timeout" (it ran past options.timeout and was killed), "poll", "wait"; `what` is the errno
// text (for "timeout": empty).
[[nodiscard]] Expected<PipedRunOutput> run_piped(const std::vector<std::string>& argv,
                                                 std::string_view input,
                                                 const PipedRunOptions& options = {});

}  // namespace gyrogate::posix
