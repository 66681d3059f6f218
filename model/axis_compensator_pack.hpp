// The per-axis Compensators of one gyro (model/axis_compensator.hpp, schema-1 models) run as one,
// for the data path: every model's numbers copied into one block of memory, the axes' delay
// lines (model/delay_line.hpp) side by side in the pack, and one kernel call per sample for all
// the axes
// (model/elm_kernel.hpp elm_outputs). A sample's work after the serial thread slept in read()
// is mostly cache misses; the pack makes the third axis cost a few contiguous lines instead of
// a model, its weights and a compensator spread over the heap.
//
// Contract: for every axis it is asked for, correct() gives exactly what that axis' AxisCompensator
// gives for the same sequence of samples (bit for bit: the same operations in the same order;
// tests/model/axis_compensator_pack_test.cpp compares them), and the delay lines behave as the
// AxisCompensator's (filled with the first sample after construction or reset(); an axis not asked
// for keeps its delay line as it was). An axis without a model passes its raw rate through.
// Constructing a pack with a model allocates (the block, shared by copies); copying, correct()
// and reset() allocate nothing and never throw. A pack belongs to one thread at a time.
#pragma once

#include <array>
#include <cstddef>
#include <memory>

#include "base/axes.hpp"
#include "model/axis_compensator.hpp"
#include "model/delay_line.hpp"
#include "model/input_layout.hpp"

namespace gyrogate::model {

class AxisCompensatorPack {
 public:
  static constexpr std::size_t kMaxAxes = gyrogate::kMaxAxes;  // base/axes.hpp
  using Rates = std::array<double, kMaxAxes>;

  // Every axis bypass.
  AxisCompensatorPack() = default;
  // The models of `axes` (a bypass compensator gives a bypass axis); their delay lines start
  // fresh.
  explicit AxisCompensatorPack(const std::array<AxisCompensator, kMaxAxes>& axes);

  // For each axis a whose bit is set in `axes` (bit 0 x, 1 y, 2 z): rate_dps[a] = the corrected
  // rate [deg/s] of raw_dps[a] at the sensor temperature [degC]. Other entries are left as they
  // are.
  void correct(const Rates& raw_dps, double temp_degC, unsigned axes, Rates& rate_dps) noexcept;

  // Forgets the delay lines (as AxisCompensator::reset on every axis).
  void reset() noexcept {
    for (auto& line : lines_) line.reset();
  }

  [[nodiscard]] bool is_bypass(std::size_t axis) const;

 private:
  struct Block;
  std::shared_ptr<const Block> block_;  // null: every axis bypass
  // lines_[a]: axis a's raw rates [deg/s].
  alignas(64) std::array<DelayLine<double, InputLayout::kMaxDelayTaps>, kMaxAxes> lines_{};
};

}  // namespace gyrogate::model
