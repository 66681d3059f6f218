// posix::run_piped: a real child (sh, cat) fed on its standard input, its output collected.
#include "posix/piped_run.hpp"

#include <cstddef>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace {

using gyrogate::posix::PipedRunOptions;
using gyrogate::posix::run_piped;

std::size_t open_descriptors() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

TEST(PipedRun, LargeInputAndOutputPassWithoutDeadlock) {
  // 1 MiB through cat: both pipes fill up many times over.
  std::string input;
  for (int i = 0; input.size() < (1u << 20); ++i) input += std::to_string(i) + "\n";
  const std::size_t before = open_descriptors();
  auto r = run_piped({"cat"}, input);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value().exit_code(), 0);
  EXPECT_EQ(r.value().out, input);
  EXPECT_EQ(r.value().input_written, input.size());
  EXPECT_EQ(open_descriptors(), before);
}

TEST(PipedRun, ExitCodeAndStandardErrorOfAFailingChild) {
  auto r = run_piped({"sh", "-c", "echo out; echo bad >&2; exit 3"}, "");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value().exit_code(), 3);
  EXPECT_FALSE(r.value().killed_by().has_value());
  EXPECT_EQ(r.value().out, "out\n");
  EXPECT_EQ(r.value().err, "bad\n");
}

TEST(PipedRun, AChildThatStopsReadingLeavesTheRestUnwritten) {
  const std::string input(1 << 20, 'x');
  auto r = run_piped({"sh", "-c", "exec <&-; echo closed"}, input);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value().exit_code(), 0);
  EXPECT_EQ(r.value().out, "closed\n");
  EXPECT_LT(r.value().input_written, input.size());
}

TEST(PipedRun, AProgramThatDoesNotExistIsNotStarted) {
  const std::size_t before = open_descriptors();
  auto r = run_piped({"/nonexistent/program"}, "input");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "start");
  EXPECT_NE(r.error().what.find("No such file"), std::string::npos) << r.error().what;
  EXPECT_EQ(open_descriptors(), before);
}

TEST(PipedRun, AChildPastTheDeadlineIsKilled) {
  const std::size_t before = open_descriptors();
  PipedRunOptions options;
  options.timeout = std::chrono::duration<double>(0.2);
  auto r = run_piped({"sleep", "600"}, "", options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "timeout");
  EXPECT_EQ(open_descriptors(), before);
}

}  // namespace
