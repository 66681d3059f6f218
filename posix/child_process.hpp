// A child process: fork + exec with chosen standard streams, waited for and reaped exactly once.
//
// Ownership: a ChildProcess owns the child. It is move-only; the destructor of the object that
// owns it last kills a child that is still running (SIGKILL) and reaps it, so that a caller that
// fails half way leaves neither a process nor a zombie behind.
// Errors: spawn() returns an Error when the fork fails or when the program could not be executed
// (the child reports exec's errno through a close-on-exec pipe before it exits): `where` names the
// program ("cannot execute 'gnuplot'"), `what` is the errno text alone. An exit code of the program
// itself is never mistaken for one.
// Thread-safety: none; one thread uses an object. spawn() may be called from any thread of a
// multi-threaded process: between fork and exec the child calls only async-signal-safe functions.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::posix {

// The identity a child takes for good before exec: no supplementary groups, then `gid`, then
// `uid` (the parent must be privileged to switch).
struct Credentials {
  uid_t uid = 0;
  gid_t gid = 0;
};

struct ChildOptions {
  // Descriptors dup2'd onto the child's standard input, output and error; still owned by the
  // caller (close them after spawn() so that the child holds the only copy). -1: standard input
  // is /dev/null, standard output and error are inherited.
  int stdin_fd = -1;
  int stdout_fd = -1;
  int stderr_fd = -1;
  // true: argv[0] is looked up in PATH (execvp); false: it is a path (execv).
  bool search_path = false;
  // Set: the child becomes this user before exec. It exits with code 126 when the switch is
  // refused and 125 when it could become root again afterwards (the switch must be for good).
  std::optional<Credentials> run_as;
};

class ChildProcess {
 public:
  // Starts argv[0] with the arguments argv[1...]; argv must not be empty.
  [[nodiscard]] static Expected<ChildProcess> spawn(const std::vector<std::string>& argv,
                                                    const ChildOptions& options = {});

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;  // kills and reaps the child held before
  ~ChildProcess();

  // The child's process id (-1 after a move).
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  // False once the child has exited (then it is reaped; wait_status() tells how it ended).
  [[nodiscard]] bool running();
  // Sends `signal_number` while the child runs (nothing once it has been reaped).
  void signal(int signal_number) const;
  // Waits up to `limit` for the child to end; its exit code, or nullopt when it was ended by a
  // signal or still runs after `limit`.
  std::optional<int> wait_exit(std::chrono::milliseconds limit);
  // Waits however long it takes; the wait status (see waitpid(2)), -1 when there is no child.
  int wait();
  // SIGTERM, then wait_exit(limit).
  std::optional<int> stop(std::chrono::milliseconds limit);
  // The wait status once the child has been reaped.
  [[nodiscard]] std::optional<int> wait_status() const;

 private:
  explicit ChildProcess(pid_t pid) noexcept : pid_(pid) {}
  void kill_and_reap() noexcept;

  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

}  // namespace gyrogate::posix
