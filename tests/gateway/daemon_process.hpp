// Test support: the real gyrogate binary as a child process, a scratch directory, and a gyro
// feeding a pseudo-terminal at a fixed rate. Header-only; used by the host tests of the daemon
// and by the vcan integration tests inside User-Mode Linux.
#pragma once

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/model_file.hpp"
#include "posix/logged_child.hpp"
#include "posix/pty_pair.hpp"
#include "protocol/frame_encoder.hpp"
#include "tests/gateway/scratch_dir.hpp"
#include "tests/gateway/test_model.hpp"

namespace gyrogate::testing {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << p;
}

inline std::filesystem::path gyrogate_binary() {
  return std::filesystem::path(GYROGATE_BINARY_DIR) / "gateway" / "gyrogate";
}

// The command line that runs a program of this build: in a cross build (the arm64 preset) the
// emulator that ctest runs the tests with (CMAKE_CROSSCOMPILING_EMULATOR, given by ctest in the
// environment variable GYROGATE_TEST_EMULATOR, its words separated by spaces), since qemu-user
// does not emulate the programs its guest executes; nothing when the variable is unset (a native
// build). By hand under qemu: GYROGATE_TEST_EMULATOR="qemu-aarch64 -L /" qemu-aarch64 -L / TEST.
inline std::vector<std::string> emulator_prefix() {
  std::vector<std::string> prefix;
  const char* value = std::getenv("GYROGATE_TEST_EMULATOR");
  const std::string list = value != nullptr ? value : "";
  std::size_t begin = 0;
  while (begin < list.size()) {
    const std::size_t end = std::min(list.find(' ', begin), list.size());
    if (end > begin) prefix.push_back(list.substr(begin, end - begin));
    begin = end + 1;
  }
  return prefix;
}

// Credentials the daemon runs with instead of the test's (the test must be root to switch).
using RunAs = posix::Credentials;

// The daemon as a child process (posix::LoggedChild); its stdout and stderr (the log) go to a file
// opened before any switch of user, by the test's user. With `run_as`, the child becomes that
// user for good before the exec (exit code 126 if it cannot, 125 if it could become root again).
// The destructor kills a daemon that is still running (SIGKILL) so that a failing test leaves
// nothing behind. A daemon that cannot be started fails the test at once.
class Daemon {
 public:
  Daemon(std::vector<std::string> args, std::filesystem::path log,
         std::optional<RunAs> run_as = std::nullopt)
      : child_(start(std::move(args), log, run_as)) {}

  [[nodiscard]] pid_t pid() const { return child_ ? child_->pid() : -1; }
  [[nodiscard]] std::string log() const { return child_ ? child_->log() : std::string(); }

  // Waits until the log contains `text` (true), or the limit passed or the daemon exited.
  bool wait_for_log(const std::string& text,
                    std::chrono::milliseconds limit = std::chrono::seconds(20)) {
    return child_ && child_->wait_for_log(text, limit);
  }
  // Counts occurrences of `text` in the log.
  [[nodiscard]] std::size_t count_in_log(const std::string& text) const {
    return child_ ? child_->count_in_log(text) : 0;
  }
  bool running() { return child_ && child_->running(); }
  void signal(int sig) {
    if (child_) child_->signal(sig);
  }
  // Sends SIGTERM and waits for the exit; the exit code, or -1 when killed by a signal or when
  // it did not exit within the limit.
  int stop(std::chrono::milliseconds limit = std::chrono::seconds(20)) {
    return child_ ? child_->stop(limit).value_or(-1) : -1;
  }
  int wait_exit(std::chrono::milliseconds limit = std::chrono::seconds(20)) {
    return child_ ? child_->wait_exit(limit).value_or(-1) : -1;
  }

 private:
  static std::optional<posix::LoggedChild> start(std::vector<std::string> args,
                                                 const std::filesystem::path& log,
                                                 std::optional<RunAs> run_as) {
    args.insert(args.begin(), gyrogate_binary().string());
    const std::vector<std::string> emulator = emulator_prefix();
    args.insert(args.begin(), emulator.begin(), emulator.end());
    posix::ChildOptions options;
    options.run_as = run_as;
    options.search_path = !emulator.empty();  // "qemu-aarch64": found in PATH
    auto child = posix::LoggedChild::start(args, log, options);
    if (!child) {
      ADD_FAILURE() << "cannot start the daemon: " << child.error().message();
      return std::nullopt;
    }
    return std::move(child).value();
  }

  std::optional<posix::LoggedChild> child_;
};

// Runs the binary to completion with `args`; stdout+stderr and the exit code.
struct RunResult {
  int exit_code = -1;
  std::string output;
};
inline RunResult run_gyrogate(const std::vector<std::string>& args,
                              const std::filesystem::path& scratch) {
  const auto log = scratch / "run.log";
  Daemon d(args, log);
  RunResult r;
  r.exit_code = d.wait_exit(std::chrono::seconds(30));
  r.output = read_text(log);
  return r;
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  return nlohmann::json::parse(read_text(p));
}

// Writes the test model file into `dir` and returns its path.
inline std::filesystem::path write_test_model(const std::filesystem::path& dir,
                                              const std::string& name = "model.json") {
  const auto path = dir / name;
  write_text(path, model::to_json(test_model_file()));
  return path;
}

// The same with a model for z (test_model_file_xyz()).
inline std::filesystem::path write_test_model_xyz(const std::filesystem::path& dir,
                                                  const std::string& name = "model_xyz.json") {
  const auto path = dir / name;
  write_text(path, model::to_json(test_model_file_xyz()));
  return path;
}

// Waits until the reader of the pty's slave (the daemon) has read every byte written so far:
// the slave's input queue (FIONREAD on a descriptor of our own) stays empty for 200 ms. Bytes
// written into the master reach that queue through a kernel worker (the pty's flip buffer),
// which a loaded machine can delay: the quiet time is long for that reason. A pty that is
// closed (unplugged) flushes what its reader did not read yet.
inline ::testing::AssertionResult wait_until_read(
    const posix::PtyPair& pty, std::chrono::milliseconds limit = std::chrono::seconds(20)) {
  const int fd = ::open(pty.slave_path().c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return ::testing::AssertionFailure() << "cannot open " << pty.slave_path();
  const auto end = std::chrono::steady_clock::now() + limit;
  int empty_polls = 0;
  constexpr int kQuietPolls = 20;  // of 10 ms
  while (std::chrono::steady_clock::now() < end && empty_polls < kQuietPolls) {
    // poll() first: the tty's poll waits for the flip buffer's pending work, so that FIONREAD
    // then counts every byte written so far.
    pollfd p{fd, POLLIN, 0};
    (void)::poll(&p, 1, 0);
    int pending = 0;
    ::ioctl(fd, FIONREAD, &pending);
    empty_polls = pending == 0 ? empty_polls + 1 : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::close(fd);
  if (empty_polls < kQuietPolls)
    return ::testing::AssertionFailure() << "the reader did not read the pty";
  return ::testing::AssertionSuccess();
}

// Writes gyro frames into a pty master at `rate_hz` on an absolute schedule (no drift).
class PacedWriter {
 public:
  explicit PacedWriter(double rate_hz)
      : period_(std::chrono::nanoseconds(static_cast<long long>(1e9 / rate_hz))) {
    ::clock_gettime(CLOCK_MONOTONIC, &next_);
  }
  // Waits for the next slot and writes `bytes`.
  ::testing::AssertionResult write(posix::PtyPair& pty, std::span<const std::uint8_t> bytes) {
    next_.tv_nsec += period_.count();
    while (next_.tv_nsec >= 1'000'000'000) {
      next_.tv_nsec -= 1'000'000'000;
      ++next_.tv_sec;
    }
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr);
    if (Status s = pty.write_all(bytes, std::chrono::seconds(5)); !s) {
      return ::testing::AssertionFailure() << s.error().message();
    }
    return ::testing::AssertionSuccess();
  }

 private:
  std::chrono::nanoseconds period_;
  timespec next_{};
};

}  // namespace gyrogate::testing
