// inference_count: applies a three-axis model to SAMPLES samples (the recording's, over and over)
// and prints the sum of the outputs, for counting instructions per sample with an instruction
// counter (valgrind --tool=callgrind on x86-64, qemu-user with bench/qemu_insn_count.c on arm64):
// the count of a run of 2N samples minus that of N samples, over N, is the inference's cost per
// sample without the program's start, the model's parsing and the recording's reading.
//
//   inference_count v2|v1 MODEL_FILE RECORDING_CSV SAMPLES
//
// v2: a schema-2 gyro model through model::GyroCompensator (what the gateway runs for a
// schema-2 file); v1: schema-1 per-axis models x, y, z through model::AxisCompensatorPack. No
// Google Benchmark, so that it builds in the arm64 tree too (target inference_count, not built by
// default). docs/performance.md, "Inference on arm64". Exit code 0, or 1 with the reason.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "model/axis_compensator.hpp"
#include "model/axis_compensator_pack.hpp"
#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"
#include "protocol/recording_csv.hpp"

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "inference_count: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace gyrogate;
  if (argc != 5) return fail("usage: inference_count v2|v1 MODEL_FILE RECORDING_CSV SAMPLES");
  const std::string kind = argv[1];
  std::ifstream model_in(argv[2], std::ios::binary);
  std::ostringstream text;
  text << model_in.rdbuf();
  std::ifstream rec_in(argv[3], std::ios::binary);
  auto read = protocol::read_recording(rec_in, argv[3]);
  if (!read.ok()) return fail(read.error().message());
  const protocol::Recording& rec = read.value();
  if (!rec.has_z || rec.size() == 0) return fail(std::string(argv[3]) + ": not three-axis");
  const long samples = std::strtol(argv[4], nullptr, 10);

  double sum = 0.0;
  if (kind == "v2") {
    auto file = model::parse_gyro_model_file(text.str());
    if (!file.ok()) return fail(std::string(argv[2]) + ": " + file.error().message());
    model::GyroCompensator compensator(
        std::make_shared<const model::GyroModel>(file.value().model));
    for (long s = 0; s < samples; ++s) {
      const std::size_t i = static_cast<std::size_t>(s) % rec.size();
      const std::array<double, 3> raw = {rec.raw_x_dps[i], rec.raw_y_dps[i], rec.raw_z_dps[i]};
      const model::GyroOutput y = compensator.correct(raw, rec.temp_degC[i]);
      sum += y.rate_dps[0] + y.rate_dps[1] + y.rate_dps[2];
    }
  } else if (kind == "v1") {
    auto file = model::parse_axis_model_file(text.str());
    if (!file.ok()) return fail(std::string(argv[2]) + ": " + file.error().message());
    std::array<model::AxisCompensator, 3> axes;
    const char* const names[3] = {"x", "y", "z"};
    for (std::size_t a = 0; a < 3; ++a) {
      const model::AxisModel* m = file.value().find(names[a]);
      if (m == nullptr || !m->elm) return fail(std::string("no network for axis ") + names[a]);
      axes[a] = model::AxisCompensator(std::make_shared<const model::ElmModel>(*m->elm));
    }
    model::AxisCompensatorPack pack(axes);
    for (long s = 0; s < samples; ++s) {
      const std::size_t i = static_cast<std::size_t>(s) % rec.size();
      const model::AxisCompensatorPack::Rates raw = {rec.raw_x_dps[i], rec.raw_y_dps[i],
                                                     rec.raw_z_dps[i]};
      model::AxisCompensatorPack::Rates y{};
      pack.correct(raw, rec.temp_degC[i], 0b111u, y);
      sum += y[0] + y[1] + y[2];
    }
  } else {
    return fail("the first argument is v2 or v1, not '" + kind + "'");
  }
  std::printf("%.17g\n", sum);
  return 0;
}
