#include "calib/sim/simulation_scenarios.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "base/two_pi.hpp"

namespace gyrogate::calib {
namespace {

// New names go at the end: a recording's sub-seed is its index (held_out_index).
constexpr std::array<std::string_view, 19> kHeldOutNames = {
    "heldout-sine-1hz",        "heldout-sine-10hz",      "heldout-steps",
    "heldout-chirp",           "heldout-ramp",           "heldout-one-axis",
    "heldout-two-axes",        "heldout-outside-range",  "heldout-thermal-ramp",
    "heldout-shocks",          "heldout-vibration-60hz", "heldout-vibration-120hz",
    "heldout-vibration-200hz", "heldout-broadband",      "heldout-tilt",
    "heldout-centrifuge",      "heldout-shaker",         "heldout-thermal-cycle",
    "heldout-combined"};

// The rates of one segment about axis `axis` alone (0 x, 1 y, 2 z).
TurntableProfile about_axis(std::size_t axis, const RateProfile& profile) {
  TurntableProfile rates{RateProfile::constant(0.0), RateProfile::constant(0.0),
                         RateProfile::constant(0.0)};
  (axis == 0 ? rates.x : axis == 1 ? rates.y : rates.z) = profile;
  return rates;
}

TurntableProfile three_phases(double amplitude_dps, double frequency_hz) {
  return TurntableProfile{RateProfile::sine(amplitude_dps, frequency_hz, 0.0, 0.0),
                          RateProfile::sine(amplitude_dps, frequency_hz, 0.0, kTwoPi / 3.0),
                          RateProfile::sine(amplitude_dps, frequency_hz, 0.0, 2.0 * kTwoPi / 3.0)};
}

// Holds at level_dps for dwell_s, reached from from_dps at the table's acceleration: a ramp of
// |level - from| / kTableAccelerationDps2 seconds inside the dwell, then constant.
RateProfile table_move(double from_dps, double level_dps, double dwell_s,
                       double acceleration_dps2 = kTableAccelerationDps2) {
  const double ramp_s = std::abs(level_dps - from_dps) / acceleration_dps2;
  if (ramp_s == 0.0) return RateProfile::constant(level_dps);
  return RateProfile::sequence({{ramp_s, RateProfile::ramp(from_dps, level_dps, ramp_s)},
                                {dwell_s - ramp_s, RateProfile::constant(level_dps)}});
}

// Steps through fractions of range_dps, dwell_s each, starting from rest at t = 0 (from the
// first level when start_at_first): each change at the table's acceleration.
RateProfile table_steps(double range_dps, std::initializer_list<double> fractions, double dwell_s,
                        bool start_at_first) {
  std::vector<ProfileSegment> segments;
  double previous_dps = start_at_first ? *fractions.begin() * range_dps : 0.0;
  for (double f : fractions) {
    segments.push_back({dwell_s, table_move(previous_dps, f * range_dps, dwell_s)});
    previous_dps = f * range_dps;
  }
  return RateProfile::sequence(std::move(segments));
}

// The shocks' levels (deg/s), 0.4 s each: instant jumps of 2 to 48 deg/s, both signs.
constexpr std::array<double, 25> kShockLevelsDps = {
    0.0, 24.0, 8.0, 17.0,  -24.0, -8.0, -17.0, 0.0,  12.0,  -12.0, 20.0, 2.0, -20.0,
    5.0, 24.0, 0.0, -17.0, 8.0,   -5.0, 17.0,  -2.0, -24.0, 12.0,  0.0,  -8.0};
constexpr double kShockDwellS = 0.4;

// The shock levels rotated by `rotation` and jumping `delay_s` after the others' jumps (the
// first level held for kShockDwellS + delay_s).
RateProfile shocks(std::size_t rotation, double delay_s) {
  std::vector<RateStep> steps;
  for (std::size_t i = 0; i < kShockLevelsDps.size(); ++i) {
    steps.push_back({i == 0 ? kShockDwellS + delay_s : kShockDwellS,
                     kShockLevelsDps[(i + rotation) % kShockLevelsDps.size()]});
  }
  return RateProfile::steps(std::move(steps));
}

SimulationPlan one_segment(double duration_s, TurntableProfile rates,
                           const TemperatureProfile& temperature) {
  return SimulationPlan{{SimulationSegment{duration_s, std::move(rates), temperature}}};
}

}  // namespace

std::vector<BroadbandComponent> broadband_components(std::uint64_t seed) {
  // splitmix64: a fixed, documented generator, so the phases never depend on a library's.
  std::uint64_t state = seed;
  auto next = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  };
  const std::size_t count = static_cast<std::size_t>(kBroadbandMaxHz);
  // A sum of n sines of amplitude a has an RMS of a sqrt(n / 2).
  const double amplitude_dps = kBroadbandRmsDps * std::sqrt(2.0 / static_cast<double>(count));
  std::vector<BroadbandComponent> out;
  for (std::size_t k = 1; k <= count; ++k) {
    const double unit = static_cast<double>(next() >> 11U) * 0x1.0p-53;  // [0, 1)
    out.push_back({static_cast<double>(k), amplitude_dps, kTwoPi * unit});
  }
  return out;
}

RateProfile broadband_profile(std::uint64_t seed) {
  std::vector<RateProfile> parts;
  for (const BroadbandComponent& c : broadband_components(seed)) {
    parts.push_back(RateProfile::sine(c.amplitude_dps, c.frequency_hz, 0.0, c.phase_rad));
  }
  return RateProfile::sum(std::move(parts));
}

double centrifuge_radius_m(double range_dps) {
  const double w_rad_per_s = range_dps * std::numbers::pi / 180.0;
  return kCentrifugeAtRangeG * kStandardGravity / (w_rad_per_s * w_rad_per_s);
}

std::array<CalibrationTilt, 6> calibration_tilts() {
  // Gravity along +z (level), -z, +y, -y, +x, -x (calib/sim/specific_force.hpp's convention).
  return {{{{1.0, 0.0, 0.0}, 0.0},
           {{1.0, 0.0, 0.0}, 180.0},
           {{1.0, 0.0, 0.0}, 90.0},
           {{1.0, 0.0, 0.0}, -90.0},
           {{0.0, 1.0, 0.0}, -90.0},
           {{0.0, 1.0, 0.0}, 90.0}}};
}

namespace {

// The lab's segments that excite the acceleration terms, at `temperature`, starting and ending
// at rest and level: the tilt table, the centrifuge (offset along x, then along y), the shaker.
void append_acceleration_segments(SimulationPlan& plan, double r,
                                  const TemperatureProfile& temperature) {
  const TurntableProfile rest = TurntableProfile::same(RateProfile::constant(0.0));
  for (const CalibrationTilt& tilt : calibration_tilts()) {
    SimulationSegment segment(kTiltDwellS, rest, temperature);
    segment.tilt = TableTilt{tilt.axis, tilt.angle_deg};
    plan.segments.push_back(std::move(segment));
  }
  const double radius_m = centrifuge_radius_m(r);
  for (const Vector3 offset : {Vector3{radius_m, 0.0, 0.0}, Vector3{0.0, radius_m, 0.0}}) {
    double previous_dps = 0.0;
    bool first = true;
    for (const double fraction : kCentrifugeLevels) {
      const double level_dps = fraction * r;
      SimulationSegment segment(kCentrifugeDwellS,
                                about_axis(2, table_move(previous_dps, level_dps, kCentrifugeDwellS,
                                                         kCentrifugeAccelerationDps2)),
                                temperature);
      if (first) segment.tilt = TableTilt{};  // level, z up: the spin axis vertical
      first = false;
      segment.offset_m = offset;
      plan.segments.push_back(std::move(segment));
      previous_dps = level_dps;
    }
  }
  for (const Vector3 direction :
       {Vector3{1.0, 0.0, 0.0}, Vector3{0.0, 1.0, 0.0}, Vector3{0.0, 0.0, 1.0}}) {
    for (const CalibrationVibration& v : kCalibrationVibrations) {
      SimulationSegment segment(kShakerDwellS, rest, temperature);
      segment.vibration = LinearVibration{v.amplitude_g, v.frequency_hz, 0.0, direction};
      plan.segments.push_back(std::move(segment));
    }
  }
}

}  // namespace

SimulationPlan calibration_plan(double range_dps, double reference_temp_degC) {
  const double r = range_dps;
  SimulationPlan plan;
  const TurntableProfile rest = TurntableProfile::same(RateProfile::constant(0.0));
  for (const double offset_degC : {-20.0, 0.0, 20.0}) {
    const double temp_degC = reference_temp_degC + offset_degC;
    const TemperatureProfile temperature = TemperatureProfile::constant(temp_degC);
    plan.segments.push_back({0.5, rest, temperature});
    for (std::size_t axis = 0; axis < 3; ++axis) {
      for (const double sign : {1.0, -1.0}) {
        double previous_dps = 0.0;
        for (const double fraction : {0.05, 0.2, 0.4, 0.6, 0.8, 1.0, 0.0}) {
          const double level_dps = sign * fraction * r;
          plan.segments.push_back(
              {0.3, about_axis(axis, table_move(previous_dps, level_dps, 0.3)), temperature});
          previous_dps = level_dps;
        }
      }
    }
    for (std::size_t axis = 0; axis < 3; ++axis) {
      plan.segments.push_back(
          {2.0, about_axis(axis, RateProfile::chirp(0.25 * r, 0.5, 39.5, 2.0)), temperature});
    }
    plan.segments.push_back(
        {2.0,
         TurntableProfile{RateProfile::sine(0.3 * r, 1.5), RateProfile::sine(0.3 * r, 3.0),
                          RateProfile::sine(0.3 * r, 4.5)},
         temperature});
    if (offset_degC == 0.0) append_acceleration_segments(plan, r, temperature);
    // The warm-up to the next temperature, at rest.
    if (offset_degC < 20.0) {
      plan.segments.push_back({60.0 * 20.0 / kCalibrationRampDegCPerMin, rest,
                               TemperatureProfile::chamber_ramp(temp_degC, temp_degC + 20.0,
                                                                kCalibrationRampDegCPerMin)});
    }
  }
  // The cool-down over the whole range, at rest.
  plan.segments.push_back(
      {60.0 * 40.0 / kCalibrationRampDegCPerMin, rest,
       TemperatureProfile::chamber_ramp(reference_temp_degC + 20.0, reference_temp_degC - 20.0,
                                        kCalibrationRampDegCPerMin)});
  return plan;
}

std::span<const std::string_view> held_out_scenario_names() { return kHeldOutNames; }

int held_out_index(std::string_view name) {
  for (std::size_t i = 0; i < kHeldOutNames.size(); ++i) {
    if (kHeldOutNames[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Expected<SimulationPlan> held_out_plan(std::string_view name, double range_dps,
                                       double reference_temp_degC,
                                       const TemperatureProfile& ambient) {
  const double r = range_dps;
  const RateProfile still = RateProfile::constant(0.0);
  if (name == "heldout-sine-1hz") return one_segment(10.0, three_phases(0.5 * r, 1.0), ambient);
  if (name == "heldout-sine-10hz") return one_segment(10.0, three_phases(0.1 * r, 10.0), ambient);
  if (name == "heldout-steps") {
    return one_segment(
        10.0,
        TurntableProfile{
            table_steps(r, {0.9, -0.45, 0.15, -0.7, 0.2, -0.95, 0.55, -0.1, 0.35, -0.6}, 1.0, true),
            table_steps(r, {-0.6, 0.9, -0.45, 0.15, -0.7, 0.2, -0.95, 0.55, -0.1, 0.35}, 1.0, true),
            table_steps(r, {0.35, -0.6, 0.9, -0.45, 0.15, -0.7, 0.2, -0.95, 0.55, -0.1}, 1.0,
                        true)},
        ambient);
  }
  if (name == "heldout-chirp") {
    return one_segment(10.0,
                       TurntableProfile{RateProfile::chirp(0.1 * r, 0.5, 30.0, 10.0),
                                        RateProfile::chirp(0.07 * r, 0.5, 30.0, 10.0),
                                        RateProfile::chirp(0.05 * r, 0.5, 30.0, 10.0)},
                       ambient);
  }
  if (name == "heldout-ramp") {
    return one_segment(
        10.0,
        TurntableProfile{RateProfile::ramp(-r, r, 10.0), RateProfile::ramp(r, -r, 10.0),
                         RateProfile::ramp(-0.5 * r, 0.5 * r, 10.0)},
        ambient);
  }
  if (name == "heldout-one-axis") {
    return one_segment(
        10.0,
        TurntableProfile{RateProfile::sum({table_steps(r, {0.3, -0.5, 0.7, -0.2}, 2.5, false),
                                           RateProfile::sine(0.2 * r, 3.0)}),
                         still, still},
        ambient);
  }
  if (name == "heldout-two-axes") {
    return one_segment(
        10.0,
        TurntableProfile{RateProfile::sine(0.6 * r, 1.5),
                         RateProfile::sum({table_steps(r, {-0.6, 0.4, -0.1, 0.8}, 2.5, false),
                                           RateProfile::sine(0.1 * r, 7.0)}),
                         still},
        ambient);
  }
  if (name == "heldout-outside-range") {
    return one_segment(
        10.0,
        TurntableProfile{RateProfile::constant(1.5 * r), RateProfile::constant(-1.5 * r),
                         RateProfile::constant(1.5 * r)},
        ambient);
  }
  if (name == "heldout-thermal-ramp") {
    return one_segment(60.0, TurntableProfile::same(still),
                       TemperatureProfile::chamber_ramp(reference_temp_degC - 20.0,
                                                        reference_temp_degC + 20.0, 40.0));
  }
  if (name == "heldout-shocks") {
    return one_segment(10.0,
                       TurntableProfile{shocks(0, 0.0), shocks(8, kShockDwellS / 3.0),
                                        shocks(16, 2.0 * kShockDwellS / 3.0)},
                       ambient);
  }
  for (const double hz : {60.0, 120.0, 200.0}) {
    const std::string vibration =
        "heldout-vibration-" + std::to_string(static_cast<int>(hz)) + "hz";
    if (name == vibration) {
      return one_segment(10.0, three_phases(kVibrationAmplitudeDps, hz), ambient);
    }
  }
  if (name == "heldout-broadband") {
    return one_segment(10.0,
                       TurntableProfile{broadband_profile(kBroadbandSeeds[0]),
                                        broadband_profile(kBroadbandSeeds[1]),
                                        broadband_profile(kBroadbandSeeds[2])},
                       ambient);
  }
  const TurntableProfile rest = TurntableProfile::same(still);
  if (name == "heldout-tilt") {
    // Other attitudes than the calibration's six: gravity between the axes.
    SimulationPlan plan;
    for (const CalibrationTilt& tilt :
         {CalibrationTilt{{1.0, 0.0, 0.0}, 45.0}, CalibrationTilt{{0.0, 1.0, 0.0}, 30.0},
          CalibrationTilt{{1.0, 0.0, 0.0}, -120.0}, CalibrationTilt{{1.0, 1.0, 0.0}, 60.0},
          CalibrationTilt{{0.0, 1.0, 0.0}, 150.0}}) {
      SimulationSegment segment(2.0, rest, ambient);
      segment.tilt = TableTilt{tilt.axis, tilt.angle_deg};
      plan.segments.push_back(std::move(segment));
    }
    return plan;
  }
  if (name == "heldout-centrifuge") {
    // Another radius (0.8 of the calibration's), another direction (between +x and -y), other
    // levels.
    const double radius_m = 0.8 * centrifuge_radius_m(r);
    const double c = radius_m / std::sqrt(2.0);
    std::vector<ProfileSegment> levels;
    double previous_dps = 0.0;
    for (const double fraction : {0.3, 0.85, -0.65, -0.9}) {
      levels.push_back(
          {2.5, table_move(previous_dps, fraction * r, 2.5, kCentrifugeAccelerationDps2)});
      previous_dps = fraction * r;
    }
    SimulationSegment segment(10.0, about_axis(2, RateProfile::sequence(std::move(levels))),
                              ambient);
    segment.tilt = TableTilt{};
    segment.offset_m = {c, -c, 0.0};
    return SimulationPlan{{std::move(segment)}};
  }
  if (name == "heldout-shaker") {
    // Other directions, frequencies and amplitudes than the calibration's.
    SimulationPlan plan;
    const struct {
      Vector3 direction;
      double amplitude_g, frequency_hz;
    } shakes[] = {{{1.0, 1.0, 1.0}, 2.0, 50.0},
                  {{0.0, 0.0, 1.0}, 2.5, 120.0},
                  {{0.0, 1.0, 0.0}, 0.5, 15.0},
                  {{1.0, 0.0, 0.0}, 1.5, 200.0}};
    for (const auto& shake : shakes) {
      SimulationSegment segment(2.5, rest, ambient);
      segment.vibration =
          LinearVibration{shake.amplitude_g, shake.frequency_hz, 0.0, shake.direction};
      plan.segments.push_back(std::move(segment));
    }
    plan.segments.front().tilt = TableTilt{};
    return plan;
  }
  if (name == "heldout-thermal-cycle") {
    // Another thermal cycle: +-10 degC around T_ref at 40 degC/min, up, down, up.
    const double t = reference_temp_degC;
    return SimulationPlan{
        {SimulationSegment(15.0, rest, TemperatureProfile::chamber_ramp(t, t + 10.0, 40.0)),
         SimulationSegment(30.0, rest, TemperatureProfile::chamber_ramp(t + 10.0, t - 10.0, 40.0)),
         SimulationSegment(15.0, rest, TemperatureProfile::chamber_ramp(t - 10.0, t, 40.0))}};
  }
  if (name == "heldout-combined") {
    // Everything at once: tilted 30 deg about x, offset 0.5 of the calibration's radius along x,
    // turning about z (0.6 R at 0.5 Hz) and x (0.05 R at 2 Hz), shaken (1 g at 60 Hz along z),
    // warming from T_ref at 30 degC/min.
    SimulationSegment segment(
        10.0,
        TurntableProfile{RateProfile::sine(0.05 * r, 2.0), still, RateProfile::sine(0.6 * r, 0.5)},
        TemperatureProfile::chamber_ramp(reference_temp_degC, reference_temp_degC + 5.0, 30.0));
    segment.tilt = TableTilt{{1.0, 0.0, 0.0}, 30.0};
    segment.offset_m = {0.5 * centrifuge_radius_m(r), 0.0, 0.0};
    segment.vibration = LinearVibration{1.0, 60.0, 0.0, {0.0, 0.0, 1.0}};
    return SimulationPlan{{std::move(segment)}};
  }
  std::string known;
  for (std::string_view n : kHeldOutNames) known += (known.empty() ? "" : ", ") + std::string(n);
  return Error{"--scenario",
               "unknown held-out scenario '" + std::string(name) + "' (known: " + known + ")"};
}

}  // namespace gyrogate::calib
