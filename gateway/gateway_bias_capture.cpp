// The Gateway's bias capture, on the control thread: started (Modbus command or SDO 0x2100) by a
// command to the serial thread, whose DataPath sums the published rates (gateway/bias_capture.hpp);
// stopped when its duration has passed, evaluated from the sums the serial thread published,
// the trims applied (and saved to the settings file when asked), the result in 0x2100 sub 3.
#include <spdlog/spdlog.h>

#include "config/settings_file.hpp"
#include "gateway/gateway.hpp"

namespace gyrogate::gateway {

bool Gateway::start_bias_capture(bool save, Clock::time_point now) {
  if (bias_running_) {
    spdlog::warn("bias capture refused: one is running");
    return false;
  }
  bias_running_ = true;
  bias_stopping_ = false;
  bias_save_ = save;
  bias_started_ = now;
  bias_end_ = now + std::chrono::seconds(settings_.model.bias_capture_s);
  pending().bias_start = ++bias_id_;
  push_pending();
  bias_last_ = BiasEstimate{};
  bias_last_.result = BiasCaptureResult::kRunning;
  spdlog::info("bias capture {}: averaging {} s of the published rates{}", bias_id_,
               settings_.model.bias_capture_s, save ? ", then saving" : "");
  return true;
}

void Gateway::check_bias_capture(Clock::time_point now) {
  if (!bias_running_) return;
  if (!bias_stopping_) {
    if (now < bias_end_) return;
    pending().bias_stop = true;
    push_pending();
    bias_stopping_ = true;
    bias_end_ = now;
  }
  const SerialState s = links_.serial_state.load();
  // The serial thread took the stop (its state says so after its next read, or after its read
  // timeout of 100 ms while the gyro is quiet).
  if (s.path.bias.capture_id != bias_id_ || s.path.bias.active) {
    if (s.serial_open && now - bias_end_ < std::chrono::seconds(1)) {
      return;
    }
  }
  bias_running_ = false;
  bias_stopping_ = false;
  const double seconds = std::chrono::duration<double>(bias_end_ - bias_started_).count();
  BiasNoise noise;
  noise.white_dps_per_sqrt_hz = settings_.model.bias_capture_noise_dps_per_sqrt_hz;
  noise.quantisation_dps = protocol::kCanRateFactorDpsPerLsb;
  BiasSums sums = s.path.bias;
  if (sums.capture_id != bias_id_) sums = BiasSums{};  // the serial thread never ran it
  bias_last_ =
      evaluate_bias_capture(sums, seconds,
                            {settings_.model.bias_trim_x_dps, settings_.model.bias_trim_y_dps,
                             settings_.model.bias_trim_z_dps},
                            noise);
  spdlog::info(
      "bias capture {}: result {}, {} samples in {:.3f} s, bias x {:.6f} +- {:.6f} deg/s, y "
      "{:.6f} +- {:.6f} deg/s (variance x {:.3g}, y {:.3g}, allowed {:.3g} (deg/s)^2)",
      bias_id_, static_cast<int>(bias_last_.result), bias_last_.samples, seconds,
      bias_last_.bias_dps[0], bias_last_.u_dps[0], bias_last_.bias_dps[1], bias_last_.u_dps[1],
      bias_last_.variance_dps2[0], bias_last_.variance_dps2[1], bias_last_.allowed_variance_dps2);
  if (bias_last_.result != BiasCaptureResult::kDone) return;
  config::Settings next = intended_settings();
  next.model.bias_trim_x_dps = bias_last_.bias_dps[0];
  next.model.bias_trim_y_dps = bias_last_.bias_dps[1];
  if (sums.axes == 3) next.model.bias_trim_z_dps = bias_last_.bias_dps[2];
  apply_settings(next, now);
  ++config_generation_;
  if (bias_save_) {
    if (options_.config_path.empty()) {
      spdlog::error("bias capture: cannot save, the gateway runs without a configuration file");
      bias_last_.result = BiasCaptureResult::kSaveFailed;
    } else if (Status st = config::save_settings_file(options_.config_path, intended_settings());
               !st) {
      spdlog::error("bias capture: saving failed: {}", st.error().message());
      bias_last_.result = BiasCaptureResult::kSaveFailed;
    } else {
      bias_last_.result = BiasCaptureResult::kDoneSaved;
      spdlog::info("bias capture: trims saved to {}", options_.config_path);
    }
  }
  canopen_.dictionary().set_value(protocol::kOdBiasCapture, protocol::kOdBiasCaptureResult,
                                  static_cast<std::uint8_t>(bias_last_.result));
}

}  // namespace gyrogate::gateway
