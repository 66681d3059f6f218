#include "gateway/data_path.hpp"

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

}  // namespace

Expected<DataPath> DataPath::create(const DataPathOptions& options) {
  if (auto error = options.frame.validate()) return Error{"frame layout", *error};
  if (Status s = check_output_options(options); !s) return s.error();
  return DataPath(options);
}

Status DataPath::reconfigure(const DataPathOptions& options) {
  if (!config::same_frame_layout(options.frame, options_.frame)) {
    return Error{"frame layout", "cannot change while running (restart the gateway)"};
  }
  if (Status s = check_output_options(options); !s) return s;
  options_.can = options.can;
  options_.mode = options.mode;
  options_.decimation = options.decimation;
  options_.compensation = options.compensation;
  options_.bias_trim_x_dps = options.bias_trim_x_dps;
  options_.bias_trim_y_dps = options.bias_trim_y_dps;
  sum_x_ = sum_y_ = sum_raw_x_ = sum_raw_y_ = sum_temp_ = 0.0;
  in_block_ = 0;
  decimation_phase_ = 0;
  return Done{};
}

void DataPath::reset_counters() {
  decoder_.reset_counters();
  errors_at_last_publish_ = 0;
  rate_frames_ = 0;
  good_samples_ = 0;
}

DataPath::DataPath(const DataPathOptions& options) : options_(options), decoder_(options_.frame) {
  if (const auto* f = options_.frame.field_for(protocol::FrameFieldRole::kStatus)) {
    status_rule_ = *f;
  }
}

void DataPath::set_models(model::Compensator x, model::Compensator y, bool model_loaded) {
  comp_x_ = std::move(x);
  comp_y_ = std::move(y);
  model_loaded_ = model_loaded;
}

void DataPath::reset_stream() {
  decoder_.restart_stream();
  comp_x_.reset();
  comp_y_.reset();
}

std::uint8_t DataPath::status_bits() const {
  std::uint8_t bits = 0;
  if (model_loaded_) bits |= protocol::kCanStatusModelLoaded;
  const bool compensating = options_.compensation && !(comp_x_.is_bypass() && comp_y_.is_bypass());
  if (compensating) bits |= protocol::kCanStatusCompensationOn;
  if (fault_active_) bits |= protocol::kCanStatusFault;
  if (!gyro_status_ok_) bits |= protocol::kCanStatusGyroStatus;
  if (model_rejected_) bits |= protocol::kCanStatusModelRejected;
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

void DataPath::on_sample(const protocol::GyroSample& sample, DataPathOutput& out) {
  CompensatedSample& s = latest_;
  s.raw = sample;
  if (options_.compensation) {
    s.corrected_x_dps = comp_x_.correct(sample.rate_x_dps, sample.temp_degC);
    s.corrected_y_dps = comp_y_.correct(sample.rate_y_dps, sample.temp_degC);
  } else {
    s.corrected_x_dps = sample.rate_x_dps;
    s.corrected_y_dps = sample.rate_y_dps;
  }
  s.corrected_x_dps -= options_.bias_trim_x_dps;
  s.corrected_y_dps -= options_.bias_trim_y_dps;
  s.gyro_status_ok = !sample.has_status || status_rule_.status_ok(sample.status);
  gyro_status_ok_ = s.gyro_status_ok;
  has_latest_ = true;
  ++good_samples_;
  out.on_sample(s);

  switch (options_.mode) {
    case CanTxMode::kEverySample:
      publish(s.corrected_x_dps, s.corrected_y_dps, out);
      break;
    case CanTxMode::kDecimated:
      if (++decimation_phase_ == options_.decimation) {
        decimation_phase_ = 0;
        publish(s.corrected_x_dps, s.corrected_y_dps, out);
      }
      break;
    case CanTxMode::kAveraged: {
      sum_x_ += s.corrected_x_dps;
      sum_y_ += s.corrected_y_dps;
      sum_raw_x_ += sample.rate_x_dps;
      sum_raw_y_ += sample.rate_y_dps;
      sum_temp_ += sample.temp_degC;
      if (++in_block_ == options_.decimation) {
        const double n = options_.decimation;
        mean_raw_x_ = sum_raw_x_ / n;
        mean_raw_y_ = sum_raw_y_ / n;
        mean_temp_ = sum_temp_ / n;
        publish(sum_x_ / n, sum_y_ / n, out);
        sum_x_ = sum_y_ = sum_raw_x_ = sum_raw_y_ = sum_temp_ = 0.0;
        in_block_ = 0;
      }
      break;
    }
    case CanTxMode::kSync:
      break;  // on_sync() publishes
  }
}

void DataPath::publish(double x_dps, double y_dps, DataPathOutput& out) {
  const protocol::FrameDecoderCounters& c = decoder_.counters();
  const std::uint64_t errors = c.lost_frames + c.damaged_frames();
  std::uint8_t status = status_bits();
  if (errors != errors_at_last_publish_) status |= protocol::kCanStatusAfterGap;
  errors_at_last_publish_ = errors;
  out.send_frame(protocol::encode_rate_frame(options_.can, x_dps, y_dps, counter_, status));
  ++counter_;
  ++rate_frames_;
}

void DataPath::publish_aux(double raw_x_dps, double raw_y_dps, double temp_degC,
                           DataPathOutput& out) {
  out.send_frame(protocol::encode_aux_frame(options_.can, temp_degC, raw_x_dps, raw_y_dps));
}

void DataPath::on_sync(DataPathOutput& out) {
  if (options_.mode != CanTxMode::kSync || !has_latest_) return;
  publish(latest_.corrected_x_dps, latest_.corrected_y_dps, out);
  if (options_.can.aux.period_ms != 0) {
    publish_aux(latest_.raw.rate_x_dps, latest_.raw.rate_y_dps, latest_.raw.temp_degC, out);
  }
}

void DataPath::send_aux(DataPathOutput& out) {
  if (options_.mode == CanTxMode::kSync || !has_latest_) return;
  if (options_.mode == CanTxMode::kAveraged && rate_frames_ > 0) {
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
}

void DataPath::send_error(const protocol::CanErrorValues& values, DataPathOutput& out) {
  out.send_frame(protocol::encode_error_frame(options_.can, values));
}

}  // namespace gyrogate::gateway
