// A model trained on x86-64 gives, on whatever machine applies it, the outputs it gave on x86-64:
// bit for bit (tolerance 0), on every sample of a whole three-axis recording, for both runtimes
// of the gateway: the schema-2 gyro model (model::GyroCompensator, model/residual_kernel.cpp) and
// the schema-1 per-axis models run as one pack (model::AxisCompensatorPack, model/elm_kernel.cpp).
// The same test runs in the release suite (x86-64: the AVX-512, AVX2 or SSE2 clone the machine
// picks) and in the arm64 suite under qemu-user (NEON), against the same stored outputs.
//
// tests/model/data/cross_arch/ (made on x86-64 by gyrocal, see README.md there):
//   model-xyz-v2.json      three-axis schema-2 model (gyrocal train --calibration-run, ours v2)
//   model-xyz-v1.json      three-axis schema-1 models (gyrocal train --method ours_v1)
//   recording.csv          a three-axis recording the models never saw (gyrocal simulate)
//   outputs-v2.csv, outputs-v1.csv   x86-64's outputs, one row per sample, x, y and z as C99
//                          hexadecimal floats (exact)
// With GYROGATE_WRITE_CROSS_ARCH_OUTPUTS=1 in the environment the test writes the two outputs
// files from this machine's results instead of comparing (on x86-64 only, after a model change).
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "model/axis_compensator.hpp"
#include "model/axis_compensator_pack.hpp"
#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::model {
namespace {

using Rates = std::array<double, 3>;

const std::string kDataDir = std::string(GYROGATE_SOURCE_DIR) + "/tests/model/data/cross_arch/";

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

protocol::Recording recording() {
  std::ifstream in(kDataDir + "recording.csv", std::ios::binary);
  auto read = protocol::read_recording(in, "recording.csv");
  if (!read.ok()) ADD_FAILURE() << read.error().message();
  return read.ok() ? std::move(read).value() : protocol::Recording{};
}

// Also counts the samples inside the trained envelope (where the residual ELMs run).
std::vector<Rates> schema2_outputs(const protocol::Recording& rec,
                                   std::size_t* in_envelope = nullptr) {
  auto file = parse_gyro_model_file(read_text(kDataDir + "model-xyz-v2.json"));
  if (!file.ok()) {
    ADD_FAILURE() << "model-xyz-v2.json: " << file.error().message();
    return {};
  }
  EXPECT_EQ(file.value().model.axes(), 3);
  GyroCompensator compensator(std::make_shared<const GyroModel>(file.value().model));
  std::vector<Rates> out;
  out.reserve(rec.size());
  for (std::size_t i = 0; i < rec.size(); ++i) {
    const Rates raw = {rec.raw_x_dps[i], rec.raw_y_dps[i], rec.raw_z_dps[i]};
    const GyroOutput y = compensator.correct(raw, rec.temp_degC[i]);
    if (in_envelope != nullptr && y.in_envelope) ++*in_envelope;
    out.push_back({y.rate_dps[0], y.rate_dps[1], y.rate_dps[2]});
  }
  return out;
}

std::vector<Rates> schema1_outputs(const protocol::Recording& rec) {
  auto file = parse_axis_model_file(read_text(kDataDir + "model-xyz-v1.json"));
  if (!file.ok()) {
    ADD_FAILURE() << "model-xyz-v1.json: " << file.error().message();
    return {};
  }
  std::array<AxisCompensator, 3> axes;
  const char* const names[3] = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisModel* m = file.value().find(names[a]);
    EXPECT_TRUE(m != nullptr && m->elm) << "no network for axis " << names[a];
    if (m != nullptr && m->elm)
      axes[a] = AxisCompensator(std::make_shared<const ElmModel>(*m->elm));
  }
  AxisCompensatorPack pack(axes);
  std::vector<Rates> out;
  out.reserve(rec.size());
  for (std::size_t i = 0; i < rec.size(); ++i) {
    const AxisCompensatorPack::Rates raw = {rec.raw_x_dps[i], rec.raw_y_dps[i], rec.raw_z_dps[i]};
    AxisCompensatorPack::Rates y{};
    pack.correct(raw, rec.temp_degC[i], 0b111u, y);
    out.push_back({y[0], y[1], y[2]});
  }
  return out;
}

void write_outputs(const std::string& path, const std::vector<Rates>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr) << "cannot write " << path;
  std::fprintf(f, "x_dps,y_dps,z_dps\n");
  for (const Rates& r : rows) std::fprintf(f, "%a,%a,%a\n", r[0], r[1], r[2]);
  std::fclose(f);
}

double parse_hex(const std::string& field) {
  // std::from_chars' hex format has no "0x" prefix and no sign of its own before it.
  std::string_view s = field;
  const bool negative = !s.empty() && s.front() == '-';
  if (negative) s.remove_prefix(1);
  if (s.size() >= 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) s.remove_prefix(2);
  double v = std::nan("");
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::hex);
  if (ec != std::errc{} || ptr != s.data() + s.size())
    ADD_FAILURE() << "not a hex float: " << field;
  return negative ? -v : v;
}

std::vector<Rates> read_outputs(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Rates> rows;
  while (std::getline(in, line)) {
    Rates r{};
    std::stringstream fields(line);
    std::string field;
    for (double& v : r) {
      std::getline(fields, field, ',');
      v = parse_hex(field);
    }
    rows.push_back(r);
  }
  return rows;
}

// Compares per sample and axis; the report names the first differing sample and the largest
// difference, so that a failure says how far apart the two machines are.
void expect_same_bits(const std::vector<Rates>& got, const std::vector<Rates>& x86,
                      const std::string& what) {
  ASSERT_EQ(got.size(), x86.size()) << what << ": one output row per recorded sample";
  std::size_t differing = 0, first = got.size();
  double largest_dps = 0.0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    for (std::size_t a = 0; a < 3; ++a) {
      if (std::bit_cast<std::uint64_t>(got[i][a]) != std::bit_cast<std::uint64_t>(x86[i][a])) {
        ++differing;
        if (first == got.size()) first = i;
        largest_dps = std::max(largest_dps, std::abs(got[i][a] - x86[i][a]));
      }
    }
  }
  EXPECT_EQ(differing, 0u) << what << ": " << differing << " of " << 3 * got.size()
                           << " outputs differ from x86-64's, the first at sample " << first
                           << ", by up to " << largest_dps << " deg/s";
}

bool writing() {
  const char* w = std::getenv("GYROGATE_WRITE_CROSS_ARCH_OUTPUTS");
  return w != nullptr && std::string(w) == "1";
}

TEST(CrossArchitecture, TheRecordingIsAWholeThreeAxisRun) {
  const protocol::Recording rec = recording();
  EXPECT_TRUE(rec.has_z);
  EXPECT_GE(rec.size(), 1000u);
}

TEST(CrossArchitecture, TheGyroModelGivesX86OutputsBitForBit) {
  const protocol::Recording rec = recording();
  std::size_t in_envelope = 0;
  const std::vector<Rates> got = schema2_outputs(rec, &in_envelope);
  // The residual networks (and so the vectorised kernel) run on most samples.
  EXPECT_GT(in_envelope, rec.size() * 9 / 10);
  if (writing()) {
    write_outputs(kDataDir + "outputs-v2.csv", got);
    GTEST_SKIP() << "wrote outputs-v2.csv";
  }
  expect_same_bits(got, read_outputs(kDataDir + "outputs-v2.csv"), "schema 2 (GyroCompensator)");
}

TEST(CrossArchitecture, ThePerAxisModelsGiveX86OutputsBitForBit) {
  const std::vector<Rates> got = schema1_outputs(recording());
  if (writing()) {
    write_outputs(kDataDir + "outputs-v1.csv", got);
    GTEST_SKIP() << "wrote outputs-v1.csv";
  }
  expect_same_bits(got, read_outputs(kDataDir + "outputs-v1.csv"),
                   "schema 1 (AxisCompensatorPack)");
}

}  // namespace
}  // namespace gyrogate::model
