#include "model/axis_compensator_pack.hpp"

#include <algorithm>
#include <span>
#include <vector>

#include "model/elm_kernel.hpp"

namespace gyrogate::model {

struct AxisCompensatorPack::Block {
  // What a sample reads of one axis: two cache lines, the axes one after another.
  struct alignas(64) Axis {
    ElmNetwork network;
    const double* input_offset = nullptr;  // layout.dimension() entries, in `numbers`
    const double* input_scale = nullptr;
    int taps = 0;
    bool temperature = false;
    bool residual = false;
    double output_bias = 0.0;
    double target_scale = 1.0;
    double target_offset = 0.0;
  };
  std::array<Axis, kMaxAxes> axis{};
  unsigned modelled = 0;  // bit a: axis a has a model
  // The axes' numbers in the order a sample reads them (x, y, z; for each, the input offsets
  // and scales, then the network's input weights, hidden biases and output weights), packed
  // without gaps, so that the hardware prefetcher streams them.
  std::vector<double> numbers;
};

AxisCompensatorPack::AxisCompensatorPack(const std::array<AxisCompensator, kMaxAxes>& axes) {
  std::size_t count = 0;
  for (const AxisCompensator& c : axes) {
    if (c.is_bypass()) continue;
    const auto d = static_cast<std::size_t>(c.model()->layout.dimension());
    const auto l = static_cast<std::size_t>(c.model()->hidden_neurons());
    count += 2 * d + l * d + 2 * l;
  }
  if (count == 0) return;
  auto block = std::make_shared<Block>();
  block->numbers.resize(count);
  double* next = block->numbers.data();
  // Copies n numbers to the block's next free place.
  const auto put = [&next](const double* from, std::size_t n) {
    double* at = next;
    next = std::copy_n(from, n, at);
    return at;
  };
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    if (axes[a].is_bypass()) continue;
    const ElmModel& m = *axes[a].model();
    const auto d = static_cast<std::size_t>(m.layout.dimension());
    const auto l = static_cast<std::size_t>(m.hidden_neurons());
    Block::Axis& x = block->axis[a];
    x.input_offset = put(m.normalisation.input_offset.data(), d);
    x.input_scale = put(m.normalisation.input_scale.data(), d);
    x.taps = m.layout.delay_taps;
    x.temperature = m.layout.temperature;
    x.residual = m.residual;
    x.output_bias = m.output_bias;
    x.target_scale = m.normalisation.target_scale;
    x.target_offset = m.normalisation.target_offset;
    ElmNetwork& n = x.network;
    n.weights = put(m.input_weights.data(), l * d);  // column-major, as elm_output() takes it
    n.biases = put(m.hidden_biases.data(), l);
    n.output_weights = put(m.output_weights.data(), l);
    n.l = l;
    n.d = d;
    n.activation = m.activation;
    block->modelled |= 1U << a;
  }
  block_ = std::move(block);
}

bool AxisCompensatorPack::is_bypass(std::size_t axis) const {
  return block_ == nullptr || (block_->modelled & (1U << axis)) == 0;
}

void AxisCompensatorPack::correct(const Rates& raw_dps, double temp_degC, unsigned axes,
                                  Rates& rate_dps) noexcept {
  const unsigned modelled = block_ ? block_->modelled & axes : 0U;
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    if ((axes & ~modelled & (1U << a)) != 0) rate_dps[a] = raw_dps[a];
  }
  if (modelled == 0) return;
  const Block& b = *block_;
  // Each axis' normalised inputs (AxisCompensator::correct and ElmModel::predict_one, per axis).
  double x[kMaxAxes][InputLayout::max_dimension()];
  const ElmNetwork* networks[kMaxAxes];
  const double* inputs[kMaxAxes];
  std::size_t axis_of[kMaxAxes];
  std::size_t n = 0;
  for (std::size_t a = 0; a < kMaxAxes; ++a) {
    if ((modelled & (1U << a)) == 0) continue;
    const Block::Axis& m = b.axis[a];
    double* xa = x[a];
    normalise_inputs(lines_[a].push(raw_dps[a], m.taps), m.temperature, temp_degC, m.input_offset,
                     m.input_scale, xa);
    networks[n] = &m.network;
    inputs[n] = xa;
    axis_of[n] = a;
    ++n;
  }
  double y[kMaxAxes];
  elm_outputs(std::span<const ElmNetwork* const>(networks, n), inputs, y);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = axis_of[i];
    const Block::Axis& m = b.axis[a];
    const double out = y[i] + m.output_bias;
    rate_dps[a] = out * m.target_scale + m.target_offset + (m.residual ? raw_dps[a] : 0.0);
  }
}

}  // namespace gyrogate::model
