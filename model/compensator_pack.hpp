// The per-axis Compensators of one gyro (model/compensator.hpp, schema-1 models) run as one,
// for the data path: every model's numbers copied into one block of memory, every axis' delay
// line in the same few cache lines, and one kernel call per sample for all the axes
// (model/elm_kernel.hpp elm_outputs). A sample's work after the serial thread slept in read()
// is mostly cache misses; the pack makes the third axis cost a few contiguous lines instead of
// a model, its weights and a compensator spread over the heap.
//
// Contract: for every axis it is asked for, correct() gives exactly what that axis' Compensator
// gives for the same sequence of samples (bit for bit: the same operations in the same order;
// tests/model/compensator_pack_test.cpp compares them), and the delay lines behave as the
// Compensator's (filled with the first sample after construction or reset(); an axis not asked
// for keeps its delay line as it was). An axis without a model passes its raw rate through.
// Constructing a pack with a model allocates (the block, shared by copies); copying, correct()
// and reset() allocate nothing and never throw. A pack belongs to one thread at a time.
#pragma once

#include <array>
#include <cstddef>
#include <memory>

#include "model/compensator.hpp"
#include "model/input_layout.hpp"

namespace gyrogate::model {

class CompensatorPack {
 public:
  static constexpr std::size_t kMaxAxes = 3;
  using Rates = std::array<double, kMaxAxes>;

  // Every axis bypass.
  CompensatorPack() = default;
  // The models of `axes` (a bypass compensator gives a bypass axis); their delay lines start
  // fresh.
  explicit CompensatorPack(const std::array<Compensator, kMaxAxes>& axes);

  // For each axis a whose bit is set in `axes` (bit 0 x, 1 y, 2 z): rate_dps[a] = the corrected
  // rate [deg/s] of raw_dps[a] at the sensor temperature [degC]. Other entries are left as they
  // are.
  void correct(const Rates& raw_dps, double temp_degC, unsigned axes, Rates& rate_dps) noexcept;

  // Forgets the delay lines (as Compensator::reset on every axis).
  void reset() noexcept { filled_ = 0; }

  [[nodiscard]] bool is_bypass(std::size_t axis) const;

 private:
  struct Block;
  std::shared_ptr<const Block> block_;  // null: every axis bypass
  unsigned filled_ = 0;                 // bit a: axis a's delay line holds samples
  // history_[t][a]: axis a's raw rate t samples ago (a row per tap: one line holds the newest
  // sample of every axis).
  alignas(64) std::array<std::array<double, 4>, InputLayout::kMaxDelayTaps> history_{};
};

}  // namespace gyrogate::model
