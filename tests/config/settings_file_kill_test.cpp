// The settings file saved while the saving process is SIGKILLed at random points: a child saves
// settings A and B alternately (save_settings_file: temporary, fsync, rename, fsync of the
// directory) until the parent kills it after a random delay (std::mt19937, seed printed;
// GYROGATE_KILL_SEED replays a run). After every kill the file must load and equal exactly A or
// exactly B, byte for byte what to_toml(..., CanIdKeys::kNonDefault) writes for one of them, and
// the temporaries the killed savers left behind must not pile up: a save removes those of
// processes that are gone, so at most the last killed child's and the current one's can be there.
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "config/settings_file.hpp"

namespace gyrogate::config {
namespace {

namespace fs = std::filesystem;

// The run makes kKills kills, or stops at kTimeLimit, but not before kMinKills kills and kills
// that found each of A and B: so what is checked does not depend on the machine's speed, and
// kGiveUp (a guard against a hang, never a measure of speed) is the only bound on the time.
constexpr int kKills = 300;
constexpr int kMinKills = 100;
constexpr auto kTimeLimit = std::chrono::seconds(15);
constexpr auto kGiveUp = std::chrono::seconds(240);

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t temporaries(const fs::path& dir, const std::string& name) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    n += e.path().filename().string().starts_with("." + name + ".tmp-");
  }
  return n;
}

void sleep_us(std::uint32_t us) {
  timespec t{static_cast<time_t>(us / 1'000'000), static_cast<long>(us % 1'000'000) * 1000};
  ::nanosleep(&t, nullptr);
}

class SettingsFileKill : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "gyrogate-settings-kill-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    path_ = dir_ / "gyrogate.toml";
    // Two settings that differ in many keys, so that a mix of both could not pass for either.
    a_.serial.device = "/dev/ttyA0";
    a_.serial.baud = 460800;
    a_.can.decimation = 3;
    a_.can.aux_period_ms = 50;
    a_.modbus.tcp_port = 1600;
    a_.model.path = "/var/lib/gyrogate/model-a.json";
    b_.serial.device = "/dev/serial/by-id/usb-gyro-b-if00";
    b_.serial.baud = 921600;
    b_.can.decimation = 17;
    b_.can.aux_period_ms = 250;
    b_.modbus.tcp_port = 1700;
    b_.model.path = "/var/lib/gyrogate/a-much-longer-model-file-name-b.json";
    ASSERT_TRUE(validate_settings(a_)) << validate_settings(a_).error().message();
    ASSERT_TRUE(validate_settings(b_)) << validate_settings(b_).error().message();
    ASSERT_FALSE(a_ == b_);
    a_text_ = to_toml(a_, CanIdKeys::kNonDefault);
    b_text_ = to_toml(b_, CanIdKeys::kNonDefault);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path dir_, path_;
  Settings a_, b_;
  std::string a_text_, b_text_;
};

TEST_F(SettingsFileKill, AKilledSaveLeavesTheOldOrTheNewFileAndNoPileOfTemporaries) {
  std::uint32_t seed = std::random_device{}();
  if (const char* s = std::getenv("GYROGATE_KILL_SEED"); s && *s)
    seed = std::strtoul(s, nullptr, 10);
  std::printf("settings kill: seed %" PRIu32 " (replay: GYROGATE_KILL_SEED=%" PRIu32 ")\n", seed,
              seed);
  std::mt19937 rng(seed);
  ASSERT_TRUE(save_settings_file(path_, a_));

  // How long one save takes here (tmpfs or a disk with fsync): the kill delays span a few.
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(save_settings_file(path_, i % 2 ? a_ : b_));
  const auto save_us = std::max<std::int64_t>(
      1,
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0)
              .count() /
          10);

  // Up to ~6 saves' time after the fork (the child's start-up included), so that the kill
  // lands at every step of a save: before the temporary, during the write, the fsyncs, the
  // rename. Doubled whenever 8 kills in a row found the file as it was while A or B has not
  // been seen yet: the child's start or its saves are slower than measured (a loaded machine,
  // fork under a sanitizer), and the kills must land after completed saves too.
  std::uint64_t window_us = 200 + 6 * static_cast<std::uint64_t>(save_us);
  int unchanged_in_a_row = 0;

  const auto started = std::chrono::steady_clock::now();
  int kills = 0, saw_a = 0, saw_b = 0;
  std::size_t most_temporaries = 0;
  bool file_is_b = false;
  for (;;) {
    const auto elapsed = std::chrono::steady_clock::now() - started;
    const bool enough = kills >= kKills || (kills >= kMinKills && elapsed >= kTimeLimit);
    if ((enough && saw_a > 0 && saw_b > 0) || elapsed >= kGiveUp) break;
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // The first save changes the file (the other one of the two), so that every completed
      // save shows, however slow the child's start (fork under a sanitizer is).
      for (unsigned i = file_is_b ? 0 : 1;; ++i) {
        if (!save_settings_file(path_, i % 2 ? b_ : a_)) ::_exit(3);
      }
    }
    sleep_us(static_cast<std::uint32_t>(rng() % window_us));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status))
        << "the saving child failed (exit " << WEXITSTATUS(status) << ") before kill " << kills;
    ++kills;

    auto loaded = load_settings_file(path_);
    ASSERT_TRUE(loaded) << "after kill " << kills << ": " << loaded.error().message();
    const std::string bytes = read_bytes(path_);
    const bool is_a = loaded.value() == a_ && bytes == a_text_;
    const bool is_b = loaded.value() == b_ && bytes == b_text_;
    ASSERT_TRUE(is_a || is_b) << "after kill " << kills << " the file is neither A nor B:\n"
                              << bytes;
    saw_a += is_a;
    saw_b += is_b;
    unchanged_in_a_row = is_b == file_is_b ? unchanged_in_a_row + 1 : 0;
    if (unchanged_in_a_row == 8 && (saw_a == 0 || saw_b == 0) && window_us < 10'000'000) {
      window_us *= 2;
      unchanged_in_a_row = 0;
    }
    file_is_b = is_b;
    const std::size_t t = temporaries(dir_, path_.filename().string());
    most_temporaries = std::max(most_temporaries, t);
    // The killed child's temporary, and one of the child before it if this one was killed
    // before its first save cleaned up.
    EXPECT_LE(t, 2U) << "after kill " << kills << ": temporaries pile up";
  }
  const auto elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started);
  // A save by a live process removes what the dead ones left.
  ASSERT_TRUE(save_settings_file(path_, a_));
  const std::size_t left = temporaries(dir_, path_.filename().string());
  std::printf("settings kill: %d kills in %.1f s (a save takes ~%" PRId64
              " us, kill delays up to %" PRIu64
              " us): A %d times, B %d times; at most %zu temporaries after a kill, %zu after a "
              "last save\n",
              kills, elapsed.count(), static_cast<std::int64_t>(save_us), window_us, saw_a, saw_b,
              most_temporaries, left);
  EXPECT_GE(kills, kMinKills) << "stopped by the guard of " << kGiveUp.count() << " s";
  EXPECT_GT(saw_a, 0);
  EXPECT_GT(saw_b, 0);  // the kills did land after completed saves of both
  EXPECT_EQ(left, 0U);
}

}  // namespace
}  // namespace gyrogate::config
