#include "gateway/data_path.hpp"

#include <algorithm>
#include <array>
#include <utility>

namespace gyrogate::gateway {

using config::CanTxMode;

namespace {

Status check_output_options(const DataPathOptions& options) {
  if (auto error = options.can.validate()) return Error{"CAN layout", *error};
  if (options.decimation == 0) return Error{"can.decimation", "must be at least 1 (got 0)"};
  return Done{};
}

std::uint64_t frame_errors(const protocol::FrameDecoderCounters& c) {
  return c.lost_frames + c.damaged_frames();
}

// The z frame's part of a published sample.
struct ZPart {
  bool present = false;      // the layout has rate_z
  bool compensated = false;  // the z frame's compensation-on bit
  double z_dps = 0.0;
  double raw_z_dps = 0.0;
};

// Numbers and encodes one rate frame (after gap, and then fault with fault_bit_from_path, when
// frames were lost or damaged since the sequence's previous frame), then its z frame.
void publish_rate(const DataPathOptions& options, double x_dps, double y_dps, const ZPart& z,
                  std::uint8_t status, std::uint64_t errors, RateFrameSequence& sequence,
                  DataPathOutput& out) {
  const std::uint64_t before =
      sequence.errors_at_last_publish.exchange(errors, std::memory_order_relaxed);
  if (errors != before) {
    status |= protocol::kCanStatusAfterGap;
    if (options.fault_bit_from_path) status |= protocol::kCanStatusFault;
  }
  protocol::CanRateFramesValues v;
  v.rate_x_dps = x_dps;
  v.rate_y_dps = y_dps;
  v.with_z = z.present;
  v.rate_z_dps = z.z_dps;
  v.raw_rate_z_dps = z.raw_z_dps;
  v.counter = static_cast<std::uint8_t>(sequence.counter.fetch_add(1, std::memory_order_relaxed));
  v.status = status;
  v.z_status = static_cast<std::uint8_t>(status & ~protocol::kCanStatusCompensationOn);
  if (z.compensated) v.z_status |= protocol::kCanStatusCompensationOn;
  std::array<protocol::CanFrameBytes, 2> frames;
  const std::size_t n = protocol::encode_rate_frames(options.can, v, frames);
  if (n == 2) {
    out.send_frames(frames);
  } else {
    out.send_frame(frames[0]);
  }
  sequence.published.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

PathModels::PathModels(const AxisCompensators& axes, model::GyroCompensator gyro)
    : axes(axes), gyro(std::move(gyro)) {}

std::size_t rate_axes_of(const protocol::FrameLayout& frame) {
  if (frame.field_for(protocol::FrameFieldRole::kRateZ) != nullptr) return 3;
  if (frame.field_for(protocol::FrameFieldRole::kRateY) != nullptr) return 2;
  return 1;
}

void publish_sync_answer(const DataPathOptions& options, const DataPathState& state,
                         std::uint8_t extra_status, RateFrameSequence& sequence,
                         DataPathOutput& out) {
  if (options.mode != CanTxMode::kSync || !state.has_sample) return;
  const ZPart z{state.has_z && options.z_frame, state.z_compensated, state.latest.corrected_z_dps,
                state.aux_raw_z_dps};
  publish_rate(options, state.latest.corrected_x_dps, state.latest.corrected_y_dps, z,
               static_cast<std::uint8_t>(state.status_bits | extra_status), state.frame_errors,
               sequence, out);
  if (options.can.aux.period_ms != 0) {
    out.send_frame(protocol::encode_aux_frame(options.can, state.latest.raw.temp_degC,
                                              state.latest.raw.rate_x_dps,
                                              state.latest.raw.rate_y_dps));
  }
}

PdoFrames pdo_frames_of(const DataPathOptions& options, const DataPathState& state,
                        std::uint8_t status, std::uint8_t counter,
                        const protocol::CanHeartbeatValues& diagnostic) {
  const CompensatedSample& s = state.latest;
  auto z_status = static_cast<std::uint8_t>(status & ~protocol::kCanStatusCompensationOn);
  if (state.z_compensated) z_status |= protocol::kCanStatusCompensationOn;
  return {protocol::encode_rate_frame(options.can, s.corrected_x_dps, s.corrected_y_dps, counter,
                                      status),
          protocol::encode_aux_frame(options.can, state.aux_temp_degC, state.aux_raw_x_dps,
                                     state.aux_raw_y_dps),
          protocol::encode_rate_z_frame(options.can, s.corrected_z_dps, state.aux_raw_z_dps,
                                        counter, z_status),
          protocol::encode_diagnostic_frame(options.can, diagnostic)};
}

Status DataPath::check_options(const DataPathOptions& options) {
  if (auto error = options.frame.validate()) return Error{"frame layout", *error};
  return check_output_options(options);
}

Expected<DataPath> DataPath::create(const DataPathOptions& options) {
  if (Status s = check_options(options); !s) return s.error();
  return DataPath(options);
}

Status DataPath::reconfigure(const DataPathOptions& options) {
  if (options.frame != options_.frame) {
    return Error{"frame layout", "cannot change while running (restart the gateway)"};
  }
  DataPathOptions copy = options;
  return reconfigure_swap(copy);
}

Status DataPath::reconfigure_swap(DataPathOptions& options) {
  if (options.frame != options_.frame) {
    return Error{"frame layout", "cannot change while running (restart the gateway)"};
  }
  if (Status s = check_output_options(options); !s) return s;
  std::swap(options_.can, options.can);
  std::swap(options_.mode, options.mode);
  std::swap(options_.decimation, options.decimation);
  std::swap(options_.compensation, options.compensation);
  std::swap(options_.bias_trim_x_dps, options.bias_trim_x_dps);
  std::swap(options_.bias_trim_y_dps, options.bias_trim_y_dps);
  std::swap(options_.bias_trim_z_dps, options.bias_trim_z_dps);
  std::swap(options_.z_frame, options.z_frame);
  std::swap(options_.fault_bit_from_path, options.fault_bit_from_path);
  std::swap(options_.inhibit_time_us, options.inhibit_time_us);
  refresh_compensated_axes();
  sum_x_ = sum_y_ = sum_z_ = sum_raw_x_ = sum_raw_y_ = sum_raw_z_ = sum_temp_ = 0.0;
  in_block_ = 0;
  block_out_of_envelope_ = false;
  decimation_phase_ = 0;
  return Done{};
}

void DataPath::reset_counters() {
  decoder_.reset_counters();
  sequence_->errors_at_last_publish.store(0, std::memory_order_relaxed);
  sequence_->published.store(0, std::memory_order_relaxed);
  good_samples_ = 0;
  out_of_envelope_samples_ = 0;
}

DataPath::DataPath(const DataPathOptions& options)
    : options_(options),
      decoder_(options_.frame),
      rate_axes_(rate_axes_of(options_.frame)),
      has_y_(options_.frame.field_for(protocol::FrameFieldRole::kRateY) != nullptr),
      has_z_(options_.frame.field_for(protocol::FrameFieldRole::kRateZ) != nullptr) {
  layout_axes_ = 1U | (has_y_ ? 2U : 0U) | (has_z_ ? 4U : 0U);
}

void DataPath::set_models(PathModels models, bool model_loaded) {
  swap_models(models, model_loaded);
}

void DataPath::swap_models(PathModels& models, bool model_loaded) {
  std::swap(comps_, models.axes);
  std::swap(gyro_, models.gyro);
  comps_.reset();
  gyro_.reset();
  gyro_axes_ = gyro_.model() ? std::min<std::size_t>(
                                   static_cast<std::size_t>(gyro_.model()->axes()), rate_axes_)
                             : 0;
  if (gyro_.model()) {
    gyro_temp_without_frame_temp_degC_ = gyro_.model()->linear.reference_temp_degC;
  }
  model_loaded_ = model_loaded;
  refresh_compensated_axes();
  // One prediction on copies (no allocation: a copy shares the model) brings the new weights
  // into this thread's cache now, between two reads, rather than on the next sample's path.
  {
    model::AxisCompensatorPack warm = comps_;
    model::AxisCompensatorPack::Rates out{};
    warm.correct({}, 0.0, layout_axes_, out);
  }
  if (gyro_axes_ != 0) {
    model::GyroCompensator warm = gyro_;
    // A sample inside the envelope (its lower corner), so that the networks run too.
    const model::TrainedEnvelope& e = gyro_.model()->envelope;
    const std::array<double, kMaxRateAxes> corner = {e.rate_range_dps[0].lo, e.rate_range_dps[1].lo,
                                                     e.rate_range_dps[2].lo};
    model::SensorContext context{e.temp_range_degC.lo};
    context.has_acc = true;
    for (std::size_t a = 0; a < 3; ++a) context.acc_g[a] = e.acc_range_g[a].lo;
    (void)warm.correct(corner, context);
  }
}

void DataPath::refresh_compensated_axes() {
  compensated_axes_ = 0;
  if (options_.compensation) {
    const std::array<bool, kMaxRateAxes> present = {true, has_y_, has_z_};
    for (std::size_t a = 0; a < kMaxRateAxes; ++a) {
      if (present[a] && (a < gyro_axes_ || !comps_.is_bypass(a))) {
        compensated_axes_ |= static_cast<std::uint8_t>(1U << a);
      }
    }
  }
}

DataPathState DataPath::state() const {
  DataPathState s;
  s.has_sample = has_latest_;
  s.latest = latest_;
  s.status_bits = status_bits();
  s.frame_errors = frame_errors(decoder_.counters());
  s.bias = bias_.sums();
  s.has_z = has_z_;
  s.compensated_axes = compensated_axes();
  s.z_compensated = (s.compensated_axes & 4U) != 0;
  s.rate_axes = static_cast<std::uint8_t>(rate_axes_);
  s.out_of_envelope_samples = out_of_envelope_samples_;
  if (options_.mode == CanTxMode::kAveraged && rate_frames_published() > 0) {
    s.aux_raw_x_dps = mean_raw_x_;
    s.aux_raw_y_dps = mean_raw_y_;
    s.aux_raw_z_dps = mean_raw_z_;
    s.aux_temp_degC = mean_temp_;
  } else {
    s.aux_raw_x_dps = latest_.raw.rate_x_dps;
    s.aux_raw_y_dps = latest_.raw.rate_y_dps;
    s.aux_raw_z_dps = latest_.raw.rate_z_dps;
    s.aux_temp_degC = latest_.raw.temp_degC;
  }
  return s;
}

void DataPath::reset_stream() {
  decoder_.restart_stream();
  comps_.reset();
  gyro_.reset();
}

std::uint8_t DataPath::status_bits() const {
  std::uint8_t bits = 0;
  if (model_loaded_) bits |= protocol::kCanStatusModelLoaded;
  // x and y: the rate frame's bit (z has its own in the z frame).
  const bool compensating = (compensated_axes() & 3U) != 0;
  if (compensating) bits |= protocol::kCanStatusCompensationOn;
  if (fault_active_) bits |= protocol::kCanStatusFault;
  if (options_.fault_bit_from_path && (!gyro_status_ok_ || model_rejected_)) {
    bits |= protocol::kCanStatusFault;
  }
  if (!gyro_status_ok_) bits |= protocol::kCanStatusGyroStatus;
  if (model_rejected_) bits |= protocol::kCanStatusModelRejected;
  if (latest_.out_of_envelope) bits |= protocol::kCanStatusOutOfEnvelope;
  return bits;
}

void DataPath::on_bytes(std::span<const std::uint8_t> bytes, DataPathOutput& out) {
  // One sample at a time: the decoder stops right after each good frame, so its counters say
  // exactly what was lost or damaged before this sample (the after-gap bit).
  protocol::GyroSample sample;
  while (!bytes.empty()) {
    const auto r = decoder_.feed(bytes, std::span<protocol::GyroSample>(&sample, 1));
    if (r.samples == 1) on_sample(sample, out);
    bytes = bytes.subspan(r.bytes_consumed);
  }
}

void DataPath::compensate(const protocol::GyroSample& sample, CompensatedSample& s) {
  s.out_of_envelope = false;
  if (!options_.compensation) {
    s.corrected_x_dps = sample.rate_x_dps;
    s.corrected_y_dps = sample.rate_y_dps;
    s.corrected_z_dps = sample.rate_z_dps;
    return;
  }
  if (gyro_axes_ == 0) {  // per axis, the layout's axes in one pass
    model::AxisCompensatorPack::Rates out{};
    comps_.correct({sample.rate_x_dps, sample.rate_y_dps, sample.rate_z_dps}, sample.temp_degC,
                   layout_axes_, out);
    s.corrected_x_dps = out[0];
    s.corrected_y_dps = out[1];  // 0 without y (not asked for)
    s.corrected_z_dps = out[2];
    return;
  }
  const std::array<double, kMaxRateAxes> raw = {sample.rate_x_dps, sample.rate_y_dps,
                                                sample.rate_z_dps};
  model::SensorContext context;
  context.temp_degC = sample.has_temp ? sample.temp_degC : gyro_temp_without_frame_temp_degC_;
  context.acc_g = {sample.acc_x_g, sample.acc_y_g, sample.acc_z_g};
  context.has_acc = sample.has_acc;
  const model::GyroOutput o = gyro_.correct(raw, context);
  s.corrected_x_dps = o.rate_dps[0];
  s.corrected_y_dps = !has_y_ ? 0.0 : gyro_axes_ > 1 ? o.rate_dps[1] : sample.rate_y_dps;
  s.corrected_z_dps = !has_z_ ? 0.0 : gyro_axes_ > 2 ? o.rate_dps[2] : sample.rate_z_dps;
  if (!o.in_envelope) {
    s.out_of_envelope = true;
    ++out_of_envelope_samples_;
  }
}

void DataPath::on_sample(const protocol::GyroSample& sample, DataPathOutput& out) {
  CompensatedSample& s = latest_;
  s.raw = sample;
  compensate(sample, s);
  s.corrected_x_dps -= options_.bias_trim_x_dps;
  if (has_y_) s.corrected_y_dps -= options_.bias_trim_y_dps;
  if (has_z_) s.corrected_z_dps -= options_.bias_trim_z_dps;
  bias_.add(s.corrected_x_dps, s.corrected_y_dps, s.corrected_z_dps);
  s.gyro_status_ok = sample.status_ok;  // the decoder applied every status field's rule
  gyro_status_ok_ = s.gyro_status_ok;
  has_latest_ = true;
  ++good_samples_;
  out.on_sample(s);

  switch (options_.mode) {
    case CanTxMode::kEverySample:
      publish(s.corrected_x_dps, s.corrected_y_dps, s.corrected_z_dps, sample.rate_z_dps, 0, out);
      break;
    case CanTxMode::kDecimated:
      if (++decimation_phase_ == options_.decimation) {
        decimation_phase_ = 0;
        publish(s.corrected_x_dps, s.corrected_y_dps, s.corrected_z_dps, sample.rate_z_dps, 0, out);
      }
      break;
    case CanTxMode::kAveraged: {
      sum_x_ += s.corrected_x_dps;
      sum_y_ += s.corrected_y_dps;
      sum_z_ += s.corrected_z_dps;
      sum_raw_x_ += sample.rate_x_dps;
      sum_raw_y_ += sample.rate_y_dps;
      sum_raw_z_ += sample.rate_z_dps;
      sum_temp_ += sample.temp_degC;
      block_out_of_envelope_ = block_out_of_envelope_ || s.out_of_envelope;
      if (++in_block_ == options_.decimation) {
        const double n = options_.decimation;
        mean_raw_x_ = sum_raw_x_ / n;
        mean_raw_y_ = sum_raw_y_ / n;
        mean_raw_z_ = sum_raw_z_ / n;
        mean_temp_ = sum_temp_ / n;
        publish(sum_x_ / n, sum_y_ / n, sum_z_ / n, mean_raw_z_,
                block_out_of_envelope_ ? protocol::kCanStatusOutOfEnvelope : 0, out);
        sum_x_ = sum_y_ = sum_z_ = sum_raw_x_ = sum_raw_y_ = sum_raw_z_ = sum_temp_ = 0.0;
        in_block_ = 0;
        block_out_of_envelope_ = false;
      }
      break;
    }
    case CanTxMode::kSync:
      break;  // on_sync() publishes
  }
}

void DataPath::publish(double x_dps, double y_dps, double z_dps, double raw_z_dps,
                       std::uint8_t extra_status, DataPathOutput& out) {
  if (!pdo_enabled_) return;  // NMT not operational: no frame, and the counter waits
  if (options_.inhibit_time_us.count() > 0) {
    if (last_rate_at_ && now_ - *last_rate_at_ < options_.inhibit_time_us) return;
    last_rate_at_ = now_;
  }
  const ZPart z{has_z_ && options_.z_frame, (compensated_axes() & 4U) != 0, z_dps, raw_z_dps};
  publish_rate(options_, x_dps, y_dps, z, static_cast<std::uint8_t>(status_bits() | extra_status),
               frame_errors(decoder_.counters()), *sequence_, out);
}

void DataPath::publish_aux(double raw_x_dps, double raw_y_dps, double temp_degC,
                           DataPathOutput& out) {
  out.send_frame(protocol::encode_aux_frame(options_.can, temp_degC, raw_x_dps, raw_y_dps));
}

void DataPath::on_sync(DataPathOutput& out) {
  publish_sync_answer(options_, state(), 0, *sequence_, out);
}

void DataPath::send_aux(DataPathOutput& out) {
  if (options_.mode == CanTxMode::kSync || !has_latest_) return;
  if (options_.mode == CanTxMode::kAveraged && rate_frames_published() > 0) {
    publish_aux(mean_raw_x_, mean_raw_y_, mean_temp_, out);
  } else {
    publish_aux(latest_.raw.rate_x_dps, latest_.raw.rate_y_dps, latest_.raw.temp_degC, out);
  }
}

void DataPath::send_heartbeat(std::uint32_t uptime_s, std::uint16_t can_dropped,
                              DataPathOutput& out) {
  protocol::CanHeartbeatValues v;
  v.state = protocol::kCanNmtOperational;
  v.device_status = status_bits();
  v.uptime_s = uptime_s;
  v.can_dropped = can_dropped;
  out.send_frame(protocol::encode_heartbeat_frame(options_.can, v));
  out.send_frame(protocol::encode_diagnostic_frame(options_.can, v));
}

void DataPath::send_error(const protocol::CanErrorValues& values, DataPathOutput& out) {
  out.send_frame(protocol::encode_error_frame(options_.can, values));
}

}  // namespace gyrogate::gateway
