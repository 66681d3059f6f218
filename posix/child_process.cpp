#include "posix/child_process.hpp"

#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <thread>
#include <utility>

#include "posix/errno_text.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {
namespace {

// In the child, after fork: only async-signal-safe calls. Reports `error` through `report_fd`
// and exits with `code`.
[[noreturn]] void child_fail(int report_fd, int error, int code) {
  (void)!::write(report_fd, &error, sizeof error);
  ::_exit(code);
}

}  // namespace

Expected<ChildProcess> ChildProcess::spawn(const std::vector<std::string>& argv,
                                           const ChildOptions& options) {
  if (argv.empty()) return Error{"child process", "no program given"};
  // Everything the child needs is prepared before fork: it must not allocate.
  std::vector<std::string> args = argv;
  std::vector<char*> c_args;
  c_args.reserve(args.size() + 1);
  for (auto& a : args) c_args.push_back(a.data());
  c_args.push_back(nullptr);

  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) {
    return Error{argv[0], "cannot create the exec report pipe: " + describe_errno(errno)};
  }
  UniqueFd report_read(report[0]);
  UniqueFd report_write(report[1]);

  const pid_t pid = ::fork();
  if (pid < 0) return Error{argv[0], "fork failed: " + describe_errno(errno)};
  if (pid == 0) {
    const int w = report_write.get();
    int in = options.stdin_fd;
    if (in < 0) in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (in < 0 || ::dup2(in, STDIN_FILENO) < 0) child_fail(w, errno, 127);
    if (options.stdout_fd >= 0 && ::dup2(options.stdout_fd, STDOUT_FILENO) < 0) {
      child_fail(w, errno, 127);
    }
    if (options.stderr_fd >= 0 && ::dup2(options.stderr_fd, STDERR_FILENO) < 0) {
      child_fail(w, errno, 127);
    }
    if (options.run_as) {
      if (::setgroups(0, nullptr) != 0 || ::setgid(options.run_as->gid) != 0 ||
          ::setuid(options.run_as->uid) != 0) {
        ::_exit(126);  // the program's own failure, not exec's: no report
      }
      if (::setuid(0) == 0) ::_exit(125);
    }
    if (options.search_path) {
      ::execvp(c_args[0], c_args.data());
    } else {
      ::execv(c_args[0], c_args.data());
    }
    child_fail(w, errno, 127);
  }
  ChildProcess child(pid);
  report_write.reset();
  int exec_error = 0;
  ssize_t n;
  do {
    n = ::read(report_read.get(), &exec_error, sizeof exec_error);
  } while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(sizeof exec_error)) {
    (void)child.wait();
    return Error{"cannot execute '" + argv[0] + "'", describe_errno(exec_error)};
  }
  return child;
}

ChildProcess::ChildProcess(ChildProcess&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)), reaped_(other.reaped_), status_(other.status_) {}

ChildProcess& ChildProcess::operator=(ChildProcess&& other) noexcept {
  if (this != &other) {
    kill_and_reap();
    pid_ = std::exchange(other.pid_, -1);
    reaped_ = other.reaped_;
    status_ = other.status_;
  }
  return *this;
}

ChildProcess::~ChildProcess() { kill_and_reap(); }

void ChildProcess::kill_and_reap() noexcept {
  if (pid_ > 0 && !reaped_) {
    ::kill(pid_, SIGKILL);
    (void)wait();
  }
}

bool ChildProcess::running() {
  if (pid_ <= 0 || reaped_) return false;
  int status = 0;
  pid_t r;
  do {
    r = ::waitpid(pid_, &status, WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == pid_ || r < 0) {  // r < 0: no such child any more (reaped elsewhere)
    reaped_ = true;
    status_ = r < 0 ? -1 : status;
    return false;
  }
  return true;
}

void ChildProcess::signal(int signal_number) const {
  if (pid_ > 0 && !reaped_) ::kill(pid_, signal_number);
}

std::optional<int> ChildProcess::wait_exit(std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (running() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!reaped_ || status_ < 0 || !WIFEXITED(status_)) return std::nullopt;
  return WEXITSTATUS(status_);
}

int ChildProcess::wait() {
  if (pid_ <= 0) return -1;
  if (reaped_) return status_;
  int status = 0;
  pid_t r;
  do {
    r = ::waitpid(pid_, &status, 0);
  } while (r < 0 && errno == EINTR);
  reaped_ = true;
  status_ = r < 0 ? -1 : status;
  return status_;
}

std::optional<int> ChildProcess::stop(std::chrono::milliseconds limit) {
  signal(SIGTERM);
  return wait_exit(limit);
}

std::optional<int> ChildProcess::wait_status() const {
  if (!reaped_) return std::nullopt;
  return status_;
}

}  // namespace gyrogate::posix
