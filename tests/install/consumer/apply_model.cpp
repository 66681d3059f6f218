// apply_model: applies one axis of a gyrogate model file to a sequence of raw rates, as the
// gateway does (one AxisCompensator, samples in order, so the delay line carries over), and prints
// one corrected rate per line with 17 significant digits (round-trip exact).
//
//   apply_model MODEL_FILE AXIS TEMP_degC RAW_dps...
//
// An example of a program built against the installed library (find_package(gyrogate) ->
// gyrogate::model); the install test also builds it inside the project's build tree and
// compares the two outputs. Exit code 0, or 1 with the reason on standard error.
#include <charconv>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "model/axis_compensator.hpp"
#include "model/model_file.hpp"

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "apply_model: %s\n", message.c_str());
  return 1;
}

bool parse_double(std::string_view text, double& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc{} && ptr == end;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) return fail("usage: apply_model MODEL_FILE AXIS TEMP_degC RAW_dps...");
  const std::string path = argv[1];
  const std::string axis = argv[2];

  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path + ": cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  auto file = gyrogate::model::parse_axis_model_file(text.str());
  if (!file) return fail(path + ": " + file.error().message());
  const gyrogate::model::AxisModel* model = file.value().find(axis);
  if (model == nullptr) return fail(path + ": has no axis \"" + axis + "\"");

  double temp_degC = 0.0;
  if (!parse_double(argv[3], temp_degC)) {
    return fail(std::string("TEMP_degC: not a number: ") + argv[3]);
  }
  std::vector<double> raw_dps;
  for (int i = 4; i < argc; ++i) {
    double value = 0.0;
    if (!parse_double(argv[i], value))
      return fail(std::string("RAW_dps: not a number: ") + argv[i]);
    raw_dps.push_back(value);
  }

  // No elm: the axis is a bypass (output = input), as in the gateway.
  gyrogate::model::AxisCompensator compensator(
      model->elm ? std::make_shared<const gyrogate::model::ElmModel>(*model->elm) : nullptr);
  for (const double raw : raw_dps) {
    std::printf("%.17g\n", compensator.correct(raw, temp_degC));
  }
  return 0;
}
