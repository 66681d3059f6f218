// The fuzz targets' invariants (tests/fuzz/<target>_check.hpp) on every file kept in
// tests/fuzz/corpus/<target>/, in the normal test build: the inputs fuzzing once found failing
// (crash-*, regression-*), so that they stay fixed, and the seeds (seed-*), so that no target is
// ever checked on nothing and the checks keep compiling and passing with GCC too.
//
// A new crash from `ctest --preset fuzz` or `./run fuzz`: fix it, then copy the input from
// build/fuzz/tests/fuzz/work/<target>/artifacts/ to tests/fuzz/corpus/<target>/crash-<what it
// was>; this test then runs it with every build.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "../fuzz/canopen_nmt_check.hpp"
#include "../fuzz/canopen_sdo_check.hpp"
#include "../fuzz/frame_decoder_check.hpp"
#include "../fuzz/frame_layout_check.hpp"
#include "../fuzz/modbus_request_check.hpp"
#include "../fuzz/model_file_check.hpp"
#include "../fuzz/settings_check.hpp"

namespace gyrogate::fuzz {
namespace {

namespace fs = std::filesystem;
using Check = std::optional<std::string> (*)(std::span<const std::uint8_t>);

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

std::vector<std::uint8_t> file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file of the target's corpus, in name order; fails the test when there is none.
void check_corpus(const std::string& target, Check check) {
  const fs::path dir = fs::path(GYROGATE_SOURCE_DIR) / "tests/fuzz/corpus" / target;
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::size_t seeds = 0;
  std::size_t regressions = 0;
  for (const fs::path& file : files) {
    const std::string name = file.filename().string();
    if (starts_with(name, "crash-") || starts_with(name, "regression-")) {
      ++regressions;
    } else if (starts_with(name, "seed-")) {
      ++seeds;
    }
    const std::vector<std::uint8_t> bytes = file_bytes(file);
    const std::optional<std::string> failure = check(bytes);
    EXPECT_FALSE(failure.has_value()) << target << "/" << name << ": " << failure.value_or("");
  }
  EXPECT_GT(seeds, 0U) << "no seed-* file in " << dir;
  ::testing::Test::RecordProperty("regression_inputs", static_cast<int>(regressions));
  ::testing::Test::RecordProperty("seed_inputs", static_cast<int>(seeds));
}

TEST(FuzzRegressions, FrameDecoder) { check_corpus("frame_decoder", check_frame_decoder); }
TEST(FuzzRegressions, FrameLayout) { check_corpus("frame_layout", check_frame_layout); }
TEST(FuzzRegressions, Settings) { check_corpus("settings", check_settings); }
TEST(FuzzRegressions, AxisModelFile) { check_corpus("model_file", check_model_file); }
TEST(FuzzRegressions, ModbusRequest) { check_corpus("modbus_request", check_modbus_request); }
TEST(FuzzRegressions, CanopenNmt) { check_corpus("canopen_nmt", check_canopen_nmt); }
TEST(FuzzRegressions, CanopenSdo) { check_corpus("canopen_sdo", check_canopen_sdo); }

// The invariants catch what they are meant to: the first bug the layout target found (an
// "other" field with a NaN scale passed validate() and made the settings unequal to themselves
// after to_toml -> load_settings) is refused now, and a broken byte balance is reported.
TEST(FuzzRegressions, ChecksReportViolations) {
  const std::string nan_other =
      "sync = [0x90]\nlength = 8\n"
      "[[frame.layout.fields]]\nname = \"x\"\nrole = \"rate_x\"\noffset = 1\ntype = \"int16\"\n"
      "[[frame.layout.fields]]\nname = \"o\"\nrole = \"other\"\noffset = 3\ntype = \"int16\"\n"
      "scale = nan\n";
  const auto bytes =
      std::span(reinterpret_cast<const std::uint8_t*>(nan_other.data()), nan_other.size());
  EXPECT_EQ(check_frame_layout(bytes), std::nullopt);
  const Expected<config::Settings> loaded =
      config::load_settings("[frame.layout]\n" + nan_other, "nan.toml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().what.find("must be finite"), std::string::npos)
      << loaded.error().message();

  protocol::FrameDecoder decoder(protocol::stim300_rate_layout());
  const std::vector<std::uint8_t> garbage = {0x00, 0x90, 0x01};
  decoder.feed(std::span<const std::uint8_t>(garbage), [](const protocol::GyroSample&) {});
  EXPECT_EQ(frame_decoder_detail::check_balance(decoder, "garbage"), std::nullopt);
  decoder.reset_counters();  // the balance then holds only up to the buffered bytes
  const auto broken = frame_decoder_detail::check_balance(decoder, "after reset_counters()");
  ASSERT_TRUE(broken.has_value());
  EXPECT_NE(broken->find("exceeds bytes_fed"), std::string::npos) << *broken;
}

}  // namespace
}  // namespace gyrogate::fuzz
