#include "calib/recording/recording_file.hpp"

#include <fstream>
#include <system_error>

#include "calib/io/text_file.hpp"

namespace gyrogate::calib {

Expected<RecordingSpec> parse_recording_spec(const std::string& text) {
  const auto at = text.rfind('@');
  std::error_code ec;
  if (at == std::string::npos || std::filesystem::exists(text, ec)) {
    return RecordingSpec{text, std::nullopt};
  }
  const std::string rate = text.substr(at + 1);
  auto rates = parse_axis_rates(rate, text);
  if (!rates) {
    return Error{text, "expected PATH@RATE or PATH@x=RATE,y=RATE,z=RATE (deg/s), got '@" + rate +
                           "': " + rates.error().what};
  }
  return RecordingSpec{text.substr(0, at), rates.value()};
}

Expected<protocol::Recording> load_recording(const RecordingSpec& spec) {
  std::ifstream in(spec.path, std::ios::binary);
  if (!in) return Error{spec.path.string(), "cannot be opened for reading"};
  auto read = protocol::read_recording(in, spec.path.string());
  if (!read.ok()) return Error{"", read.error().message()};
  protocol::Recording r = std::move(read).value();
  if (spec.reference) {
    if (auto s = apply_constant_reference(r, *spec.reference, spec.path.string()); !s) {
      return s.error();
    }
  }
  return r;
}

Status save_recording(const std::filesystem::path& path, const protocol::Recording& recording) {
  return write_file_atomically(path, [&](std::ostream& out) -> Status {
    if (auto e = protocol::write_recording(out, recording, path.string())) {
      return Error{"", e->message()};
    }
    return Done{};
  });
}

Expected<double> sample_rate_hz(const protocol::Recording& r) {
  if (r.size() < 2) return Error{"recording", "needs at least 2 samples to know its sample rate"};
  return static_cast<double>(r.size() - 1) / (r.time_s.back() - r.time_s.front());
}

}  // namespace gyrogate::calib
