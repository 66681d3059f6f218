#include "calib/sim/turntable_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "base/two_pi.hpp"

namespace gyrogate::calib {

namespace {
struct ConstantNode {
  double rate_dps;
};
struct StepsNode {
  std::vector<RateStep> steps;
};
struct SineNode {
  double amplitude_dps, frequency_hz, offset_dps, phase_rad;
};
struct ChirpNode {
  double amplitude_dps, start_frequency_hz, end_frequency_hz, duration_s, offset_dps;
};
struct RampNode {
  double start_dps, end_dps, duration_s;
};
struct SumNode {
  std::vector<RateProfile> parts;
};
struct SequenceNode {
  std::vector<ProfileSegment> segments;
};

}  // namespace

struct RateProfile::Node {
  std::variant<ConstantNode, StepsNode, SineNode, ChirpNode, RampNode, SumNode, SequenceNode> value;
};

namespace {

double chirp_phase_rad(const ChirpNode& c, double t_s) {
  if (t_s <= 0.0) return kTwoPi * c.start_frequency_hz * t_s;
  const double sweep_hz_per_s = (c.end_frequency_hz - c.start_frequency_hz) / c.duration_s;
  if (t_s <= c.duration_s) {
    return kTwoPi * (c.start_frequency_hz * t_s + 0.5 * sweep_hz_per_s * t_s * t_s);
  }
  const double phase_at_end =
      kTwoPi * c.duration_s * 0.5 * (c.start_frequency_hz + c.end_frequency_hz);
  return phase_at_end + kTwoPi * c.end_frequency_hz * (t_s - c.duration_s);
}

std::optional<Error> check(const std::string& where, const char* field, double value, bool positive,
                           bool non_negative) {
  const std::string path = where + "." + field;
  if (!std::isfinite(value)) return Error{path, "must be finite, got " + std::to_string(value)};
  if (positive && !(value > 0.0)) return Error{path, "must be > 0, got " + std::to_string(value)};
  if (non_negative && value < 0.0) {
    return Error{path, "must be >= 0, got " + std::to_string(value)};
  }
  return std::nullopt;
}

}  // namespace

RateProfile::RateProfile() : RateProfile(constant(0.0)) {}

RateProfile RateProfile::constant(double rate_dps) {
  return RateProfile(std::make_shared<const Node>(Node{ConstantNode{rate_dps}}));
}

RateProfile RateProfile::steps(std::vector<RateStep> steps) {
  return RateProfile(std::make_shared<const Node>(Node{StepsNode{std::move(steps)}}));
}

RateProfile RateProfile::sine(double amplitude_dps, double frequency_hz, double offset_dps,
                              double phase_rad) {
  return RateProfile(std::make_shared<const Node>(
      Node{SineNode{amplitude_dps, frequency_hz, offset_dps, phase_rad}}));
}

RateProfile RateProfile::chirp(double amplitude_dps, double start_frequency_hz,
                               double end_frequency_hz, double duration_s, double offset_dps) {
  return RateProfile(std::make_shared<const Node>(Node{
      ChirpNode{amplitude_dps, start_frequency_hz, end_frequency_hz, duration_s, offset_dps}}));
}

RateProfile RateProfile::ramp(double start_dps, double end_dps, double duration_s) {
  return RateProfile(std::make_shared<const Node>(Node{RampNode{start_dps, end_dps, duration_s}}));
}

RateProfile RateProfile::sum(std::vector<RateProfile> parts) {
  return RateProfile(std::make_shared<const Node>(Node{SumNode{std::move(parts)}}));
}

RateProfile RateProfile::sequence(std::vector<ProfileSegment> segments) {
  return RateProfile(std::make_shared<const Node>(Node{SequenceNode{std::move(segments)}}));
}

double RateProfile::rate_dps(double t_s) const {
  return std::visit(
      [t_s](const auto& node) -> double {
        using T = std::decay_t<decltype(node)>;
        if constexpr (std::is_same_v<T, ConstantNode>) {
          return node.rate_dps;
        } else if constexpr (std::is_same_v<T, StepsNode>) {
          if (node.steps.empty()) return 0.0;
          double end_s = 0.0;
          for (const RateStep& step : node.steps) {
            end_s += step.duration_s;
            if (t_s < end_s) return step.rate_dps;
          }
          return node.steps.back().rate_dps;
        } else if constexpr (std::is_same_v<T, SineNode>) {
          return node.offset_dps +
                 node.amplitude_dps * std::sin(kTwoPi * node.frequency_hz * t_s + node.phase_rad);
        } else if constexpr (std::is_same_v<T, ChirpNode>) {
          return node.offset_dps + node.amplitude_dps * std::sin(chirp_phase_rad(node, t_s));
        } else if constexpr (std::is_same_v<T, RampNode>) {
          if (t_s <= 0.0) return node.start_dps;
          if (t_s >= node.duration_s) return node.end_dps;
          return node.start_dps + (node.end_dps - node.start_dps) * (t_s / node.duration_s);
        } else if constexpr (std::is_same_v<T, SumNode>) {
          double total = 0.0;
          for (const RateProfile& part : node.parts) total += part.rate_dps(t_s);
          return total;
        } else {
          static_assert(std::is_same_v<T, SequenceNode>);
          if (node.segments.empty()) return 0.0;
          double start_s = 0.0;
          for (std::size_t i = 0; i + 1 < node.segments.size(); ++i) {
            const double end_s = start_s + node.segments[i].duration_s;
            if (t_s < end_s) return node.segments[i].profile.rate_dps(t_s - start_s);
            start_s = end_s;
          }
          return node.segments.back().profile.rate_dps(t_s - start_s);
        }
      },
      node_->value);
}

double RateProfile::duration_s() const {
  return std::visit(
      [](const auto& node) -> double {
        using T = std::decay_t<decltype(node)>;
        if constexpr (std::is_same_v<T, StepsNode>) {
          double total = 0.0;
          for (const RateStep& step : node.steps) total += step.duration_s;
          return total;
        } else if constexpr (std::is_same_v<T, ChirpNode> || std::is_same_v<T, RampNode>) {
          return node.duration_s;
        } else if constexpr (std::is_same_v<T, SumNode>) {
          double longest = 0.0;
          for (const RateProfile& part : node.parts) longest = std::max(longest, part.duration_s());
          return longest;
        } else if constexpr (std::is_same_v<T, SequenceNode>) {
          double total = 0.0;
          for (const ProfileSegment& segment : node.segments) total += segment.duration_s;
          return total;
        } else {
          return 0.0;
        }
      },
      node_->value);
}

Status RateProfile::validate() const {
  // Validates with paths relative to this profile; a child's path is prefixed by its parent's.
  std::optional<Error> error = std::visit(
      [](const auto& node) -> std::optional<Error> {
        using T = std::decay_t<decltype(node)>;
        if constexpr (std::is_same_v<T, ConstantNode>) {
          return check("constant", "rate_dps", node.rate_dps, false, false);
        } else if constexpr (std::is_same_v<T, StepsNode>) {
          if (node.steps.empty()) return Error{"steps", "needs at least one step"};
          for (std::size_t i = 0; i < node.steps.size(); ++i) {
            const std::string where = "steps[" + std::to_string(i) + "]";
            if (auto e = check(where, "duration_s", node.steps[i].duration_s, true, false))
              return e;
            if (auto e = check(where, "rate_dps", node.steps[i].rate_dps, false, false)) return e;
          }
          return std::nullopt;
        } else if constexpr (std::is_same_v<T, SineNode>) {
          if (auto e = check("sine", "amplitude_dps", node.amplitude_dps, false, false)) return e;
          if (auto e = check("sine", "frequency_hz", node.frequency_hz, false, true)) return e;
          if (auto e = check("sine", "offset_dps", node.offset_dps, false, false)) return e;
          return check("sine", "phase_rad", node.phase_rad, false, false);
        } else if constexpr (std::is_same_v<T, ChirpNode>) {
          if (auto e = check("chirp", "amplitude_dps", node.amplitude_dps, false, false)) return e;
          if (auto e = check("chirp", "start_frequency_hz", node.start_frequency_hz, false, true)) {
            return e;
          }
          if (auto e = check("chirp", "end_frequency_hz", node.end_frequency_hz, false, true)) {
            return e;
          }
          if (auto e = check("chirp", "duration_s", node.duration_s, true, false)) return e;
          return check("chirp", "offset_dps", node.offset_dps, false, false);
        } else if constexpr (std::is_same_v<T, RampNode>) {
          if (auto e = check("ramp", "start_dps", node.start_dps, false, false)) return e;
          if (auto e = check("ramp", "end_dps", node.end_dps, false, false)) return e;
          return check("ramp", "duration_s", node.duration_s, true, false);
        } else if constexpr (std::is_same_v<T, SumNode>) {
          if (node.parts.empty()) return Error{"sum", "needs at least one part"};
          for (std::size_t i = 0; i < node.parts.size(); ++i) {
            Status status = node.parts[i].validate();
            if (!status.ok()) {
              return Error{"sum[" + std::to_string(i) + "]." + status.error().where,
                           status.error().what};
            }
          }
          return std::nullopt;
        } else {
          if (node.segments.empty()) return Error{"sequence", "needs at least one segment"};
          for (std::size_t i = 0; i < node.segments.size(); ++i) {
            const std::string where = "sequence[" + std::to_string(i) + "]";
            if (auto e = check(where, "duration_s", node.segments[i].duration_s, true, false)) {
              return e;
            }
            Status status = node.segments[i].profile.validate();
            if (!status.ok()) {
              return Error{where + "." + status.error().where, status.error().what};
            }
          }
          return std::nullopt;
        }
      },
      node_->value);
  if (error) return *error;
  return Done{};
}

Status TurntableProfile::validate() const {
  for (const auto& [name, profile] :
       {std::pair{"x.", &x}, std::pair{"y.", &y}, std::pair{"z.", &z}}) {
    Status status = profile->validate();
    if (!status.ok()) return Error{name + status.error().where, status.error().what};
  }
  return Done{};
}

}  // namespace gyrogate::calib
