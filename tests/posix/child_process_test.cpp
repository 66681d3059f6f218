#include "posix/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "posix/logged_child.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

std::filesystem::path scratch_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("gyrogate-child-" + std::to_string(::getpid()) + "-" + name);
}

TEST(ChildProcess, ReportsTheExitCode) {
  auto child = ChildProcess::spawn({"/bin/sh", "-c", "exit 7"});
  ASSERT_TRUE(child.ok()) << child.error().message();
  EXPECT_EQ(child.value().wait_exit(20s), 7);
  EXPECT_FALSE(child.value().running());
  ASSERT_TRUE(child.value().wait_status().has_value());
  EXPECT_TRUE(WIFEXITED(*child.value().wait_status()));
}

TEST(ChildProcess, AProgramThatCannotBeExecutedIsAnErrorNotAnExitCode) {
  auto missing = ChildProcess::spawn({"/nonexistent/program", "x"});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().where, "cannot execute '/nonexistent/program'");
  EXPECT_THAT(missing.error().what, HasSubstr("(ENOENT)"));
  // A program that exits 127 by itself is no error of spawn().
  auto exits_127 = ChildProcess::spawn({"/bin/sh", "-c", "exit 127"});
  ASSERT_TRUE(exits_127.ok()) << exits_127.error().message();
  EXPECT_EQ(exits_127.value().wait_exit(20s), 127);
}

TEST(ChildProcess, SearchesThePathOnlyWhenAskedTo) {
  EXPECT_FALSE(ChildProcess::spawn({"true"}).ok());  // no file ./true
  ChildOptions options;
  options.search_path = true;
  auto found = ChildProcess::spawn({"true"}, options);
  ASSERT_TRUE(found.ok()) << found.error().message();
  EXPECT_EQ(found.value().wait_exit(20s), 0);
}

TEST(ChildProcess, StandardStreamsGoWhereTheOptionsSay) {
  int in[2], out[2];
  ASSERT_EQ(::pipe2(in, O_CLOEXEC), 0);
  ASSERT_EQ(::pipe2(out, O_CLOEXEC), 0);
  UniqueFd in_read(in[0]), in_write(in[1]), out_read(out[0]), out_write(out[1]);
  ChildOptions options;
  options.stdin_fd = in_read.get();
  options.stdout_fd = out_write.get();
  auto child = ChildProcess::spawn({"/bin/sh", "-c", "read line; echo \"got $line\""}, options);
  ASSERT_TRUE(child.ok()) << child.error().message();
  in_read.reset();
  out_write.reset();
  const std::string line = "gyro\n";
  ASSERT_EQ(::write(in_write.get(), line.data(), line.size()), static_cast<ssize_t>(line.size()));
  in_write.reset();
  std::string got;
  char buffer[64];
  ssize_t n;
  while ((n = ::read(out_read.get(), buffer, sizeof buffer)) > 0) {
    got.append(buffer, static_cast<std::size_t>(n));
  }
  EXPECT_EQ(got, "got gyro\n");
  EXPECT_EQ(child.value().wait_exit(20s), 0);
}

TEST(ChildProcess, StopEndsItWithSigtermAndTheDestructorKillsWhatStillRuns) {
  auto sleeper = ChildProcess::spawn({"/bin/sleep", "600"});
  ASSERT_TRUE(sleeper.ok()) << sleeper.error().message();
  EXPECT_TRUE(sleeper.value().running());
  EXPECT_EQ(sleeper.value().stop(20s), std::nullopt);  // ended by a signal: no exit code
  ASSERT_TRUE(sleeper.value().wait_status().has_value());
  EXPECT_TRUE(WIFSIGNALED(*sleeper.value().wait_status()));
  EXPECT_EQ(WTERMSIG(*sleeper.value().wait_status()), SIGTERM);

  pid_t pid = -1;
  {
    auto left_running = ChildProcess::spawn({"/bin/sleep", "600"});
    ASSERT_TRUE(left_running.ok());
    pid = left_running.value().pid();
  }
  // Killed and reaped: no such process any more (not even a zombie).
  EXPECT_EQ(::kill(pid, 0), -1);
  EXPECT_EQ(errno, ESRCH);
}

TEST(ChildProcess, AMovedChildIsOwnedOnceAndWaitedForOnce) {
  auto child = ChildProcess::spawn({"/bin/sh", "-c", "exit 3"});
  ASSERT_TRUE(child.ok());
  ChildProcess moved = std::move(child).value();
  EXPECT_EQ(moved.wait_exit(20s), 3);
  EXPECT_EQ(moved.wait(), *moved.wait_status());  // a second wait reports the same end
}

TEST(LoggedChild, OutputAndErrorsGoToTheLogWhichCanBeAwaited) {
  const auto log = scratch_file("log.txt");
  std::filesystem::remove(log);
  auto child = LoggedChild::start(
      {"/bin/sh", "-c", "echo first; echo second >&2; echo first again; sleep 600"}, log);
  ASSERT_TRUE(child.ok()) << child.error().message();
  EXPECT_TRUE(child.value().wait_for_log("first again", 20s)) << child.value().log();
  EXPECT_THAT(child.value().log(), HasSubstr("second\n"));
  EXPECT_EQ(child.value().count_in_log("first"), 2U);
  EXPECT_FALSE(child.value().wait_for_log("never written", 50ms));
  EXPECT_EQ(child.value().stop(20s), std::nullopt);
  std::filesystem::remove(log);
}

TEST(LoggedChild, AppendsOrTruncatesTheLogAsAsked) {
  const auto log = scratch_file("append.txt");
  std::filesystem::remove(log);
  std::string appended;
  for (const char* word : {"one", "two"}) {
    auto child = LoggedChild::start({"/bin/echo", word}, log, {}, LogMode::kAppend);
    ASSERT_TRUE(child.ok()) << child.error().message();
    EXPECT_EQ(child.value().wait_exit(20s), 0);
    appended = child.value().log();
  }
  EXPECT_EQ(appended, "one\ntwo\n");
  auto last = LoggedChild::start({"/bin/echo", "three"}, log);
  ASSERT_TRUE(last.ok());
  EXPECT_EQ(last.value().wait_exit(20s), 0);
  EXPECT_EQ(last.value().log(), "three\n");
  std::filesystem::remove(log);
}

TEST(LoggedChild, ALogThatCannotBeOpenedIsAnError) {
  auto child = LoggedChild::start({"/bin/true"}, "/nonexistent-dir/log.txt");
  ASSERT_FALSE(child.ok());
  EXPECT_EQ(child.error().where, "/nonexistent-dir/log.txt");
  EXPECT_THAT(child.error().what, HasSubstr("(ENOENT)"));
}

}  // namespace
}  // namespace gyrogate::posix
