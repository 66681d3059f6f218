#include "calib/cli/bias_command.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "base/axes.hpp"
#include "calib/allan/allan_analysis.hpp"
#include "calib/cli/static_inputs.hpp"

namespace gyrogate::calib {
Status run_bias(const BiasCommand& command, CommandStreams io) {
  const std::string& recording = command.recording;
  auto inputs = read_static_inputs(recording, command.reading, command.model, io.err);
  if (!inputs) return inputs.error();
  const std::optional<model::AnyModelFile>& model = inputs.value().model;
  const StaticRecording& s = inputs.value().recording;
  const ImportedRecording& r = s.recording;
  for (const std::string& note : s.notes) std::fprintf(io.err, "gyrocal: note: %s\n", note.c_str());
  const double fs_hz = s.timing.sample_rate_hz;
  const double duration_s = static_cast<double>(r.size()) / fs_hz;
  std::fprintf(io.out, "# gyrocal bias: %s, %zu samples, %.6g s at %.6g Hz (%s)\n",
               recording.c_str(), r.size(), duration_s, fs_hz,
               s.timing.rate_given ? "--rate-hz" : "1 / median time step");
  std::fprintf(io.out, "# the rate %s; uncertainty: 1 sigma, the Allan deviation at tau = %.6g s\n",
               model.has_value() ? "after --model's compensation" : "as recorded (raw)",
               duration_s);
  std::string toml = "[model]\n", registers;
  static constexpr std::array<int, 3> kHolding = {10, 11, 22};
  for (std::size_t a = 0; a < 3; ++a) {
    if (!r.has_axis[a]) continue;
    const std::string name(axis_name(a));
    const std::vector<double>& rate =
        model.has_value() ? inputs.value().compensated[a] : r.rate_dps[a];
    long double sum = 0.0L;
    for (double v : rate) sum += v;
    const double bias = static_cast<double>(sum / static_cast<long double>(rate.size()));
    auto a_result = analyse_allan(rate, fs_hz);
    if (!a_result) return Error{recording + " axis " + name, a_result.error().message()};
    const AllanAnalysis& an = a_result.value();
    double sd = 0.0;
    std::string how;
    if (an.fit) {
      sd = std::sqrt(model_allan_variance(an.fit->coefficients, duration_s));
      how = "the fitted curve";
    } else {
      sd = an.confidence.back().interval.high;
      how = "the upper bound of the longest cluster time (no fit: " + an.fit_note + ")";
    }
    std::fprintf(io.out, "# %s: bias %.6f deg/s +- %.6f deg/s (from %s)\n", name.c_str(), bias, sd,
                 how.c_str());
    const double steps = std::round(bias / 0.0001);
    if (std::abs(steps) > 32767) {
      return Error{recording + " axis " + name,
                   "bias " + std::to_string(bias) +
                       " deg/s is beyond the trim's range +-3.2767 deg/s (model.bias_trim_" + name +
                       "_dps)"};
    }
    char line[160];
    std::snprintf(line, sizeof line, "bias_trim_%s_dps = %.4f\n", name.c_str(), steps * 0.0001);
    toml += line;
    std::snprintf(line, sizeof line, "#   holding %d (bias_trim_%s_dps) = %d\n", kHolding[a],
                  name.c_str(), static_cast<int>(steps));
    registers += line;
  }
  std::fprintf(io.out, "%s# Modbus holding registers to write (int16, steps of 0.0001 deg/s):\n%s",
               toml.c_str(), registers.c_str());
  return Done{};
}

}  // namespace gyrogate::calib
