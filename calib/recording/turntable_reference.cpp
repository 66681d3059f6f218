#include "calib/recording/turntable_reference.hpp"

#include "base/axes.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

namespace gyrogate::calib {
namespace {

std::optional<double> Number(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

}  // namespace

Expected<AxisRates> parse_axis_rates(std::string_view text, std::string_view where) {
  AxisRates rates;
  if (text.find('=') == std::string_view::npos) {
    const auto v = Number(text);
    if (!v) {
      return Error{std::string(where), "'" + std::string(text) +
                                           "' is neither a rate in deg/s nor x=RATE,y=RATE,z=RATE"};
    }
    rates.dps = {v, v, v};
    return rates;
  }
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string_view part = text.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const std::size_t eq = part.find('=');
    const std::string_view key = eq == std::string_view::npos ? part : part.substr(0, eq);
    int axis = -1;
    if (key == "x") axis = 0;
    if (key == "y") axis = 1;
    if (key == "z") axis = 2;
    if (axis < 0 || eq == std::string_view::npos) {
      return Error{std::string(where),
                   "'" + std::string(part) + "' is not AXIS=RATE with AXIS x, y or z"};
    }
    if (rates.dps[static_cast<std::size_t>(axis)]) {
      return Error{std::string(where), "axis " + std::string(key) + " given twice"};
    }
    const auto v = Number(part.substr(eq + 1));
    if (!v) {
      return Error{std::string(where), "'" + std::string(part.substr(eq + 1)) + "' (axis " +
                                           std::string(key) + ") is not a finite rate in deg/s"};
    }
    rates.dps[static_cast<std::size_t>(axis)] = v;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return rates;
}

Status apply_constant_reference(protocol::Recording& r, const AxisRates& rates,
                                std::string_view source) {
  if (r.has_reference) {
    return Error{std::string(source),
                 "has reference columns and a reference rate was given too: use one of them"};
  }
  for (std::size_t a = 0; a < r.axis_count(); ++a) {
    if (!rates.dps[a]) {
      return Error{std::string(source), std::string("has axis ") + std::string(axis_name(a)) +
                                            " but the reference gives it no rate (add " +
                                            std::string(axis_name(a)) + "=RATE)"};
    }
  }
  for (std::size_t a = 0; a < r.axis_count(); ++a) r.ref_dps(a).assign(r.size(), *rates.dps[a]);
  r.has_reference = true;
  return Done{};
}

}  // namespace gyrogate::calib
