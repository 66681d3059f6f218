// The gateway's real-time data path as pure logic: serial bytes in, CAN frames out.
//
//   bytes --FrameDecoder--> GyroSample --models (the per-axis compensators x, y, z, packed; or
//         one per-gyro model)--> corrected sample --bias trim--> --transmission policy (every
//         sample / decimated / averaged / on SYNC)--> rate frame (+ z frame)
//
// No I/O, no clock, no thread: the caller (the gateway's serial thread,
// gateway/serial_thread.hpp) reads the serial port, passes the bytes in, and sends the frames
// the DataPath hands to its DataPathOutput. Each call runs to
// completion without allocating, so the path can be tested byte for byte without a device.
//
// Rules (the integration tests check them end to end):
// - Every good frame is compensated; nothing is published from a damaged frame (the decoder
//   drops it). Every axis' compensator sees exactly the good samples, in order.
// - Axes: as many as the frame layout has rate fields (x; x, y; x, y, z). A layout without
//   rate_y publishes y as 0 (no compensator runs on it, no trim). With rate_z, every rate frame
//   is followed by its z frame (protocol/can_layout.hpp gyro_rate_z: the same counter, the
//   status with the compensation bit for z); without, no z frame is ever sent.
// - Published rates are the compensator's output (or the raw rate when compensation is off)
//   minus the axis' bias trim.
// - Rate frame counter: +1 per published rate frame, modulo 256, continuous across reconnects.
// - Inhibit time (DataPathOptions::inhibit_time_us, the CANopen TPDO inhibit time; modes
//   every_sample, decimated, averaged): a rate frame (with its z frame) due less than that
//   after the previous one, by the times set_time() gave, is not sent and advances no counter;
//   the sample itself counts as any other (state, averaging block, bias capture).
// - Status bits (protocol/can_layout.hpp kCanStatus*): model loaded, compensation on (the rates
//   are the model's output), after gap (frames were lost or damaged since the previous
//   published frame), saturated (set by the encoder), fault (set_fault_active), gyro status (a
//   status field of the sample fails its rule; every status field of the layout counts), model
//   rejected (set_model_rejected).
// - Transmission modes: every_sample publishes each sample; decimated publishes samples
//   N, 2N, ... (the N-th, 2N-th good sample since start or the last reconfigure()); averaged
//   publishes the mean of each N consecutive good samples (the aux frame then carries the means of
//   the raw rates too); sync publishes nothing by itself: on_sync() sends the rate frame of the
//   latest sample, followed by its aux frame when the aux frame is enabled, which is then not sent
//   periodically (both are synchronous PDOs, as CANopen drives expect them). Before the first
//   sample a SYNC gets no answer.
// - Fault bit: set_fault_active(), and, with DataPathOptions::fault_bit_from_path, also while the
//   path itself sees one of the gateway's faults: frames lost or damaged since the previous
//   published frame (kGyroFrameErrors), the sample's gyro status (kGyroStatus), a rejected
//   model (kModelRejected). The gateway sets it, so that the frame after a gap carries the fault
//   without the serial thread waiting for the thread that keeps the fault list.
// - Rate frames are numbered by a RateFrameSequence that the DataPath shares (rate_sequence()):
//   a publisher on another thread (the gateway's SYNC answers, publish_sync_answer()) continues
//   the same counter.
// - Models: per axis (schema-1 files: one model::AxisCompensator per axis, bypass for an axis
//   without a model; the path runs them packed, model/axis_compensator_pack.hpp, with the same
//   output bit for bit), or one model::GyroCompensator over the first axes (a schema-2 file: its
//   axes x[, y[, z]] are compensated together, any further axis of the layout is bypassed).
// - A frame without temperature (STIM300 rate datagram) gives a schema-2 model its reference
//   temperature (LinearStage::reference_temp_degC), not 0 degC: its bias polynomial is then the
//   bias at T_ref and no sample leaves the envelope for want of a temperature. (Schema-1 models
//   get the frame's 0 as before.)
// - Trained envelope (schema 2, compensation on): a sample outside the model's trained envelope
//   is published from the model's lead filter and linear stage alone (GyroModel's fallback),
//   counted (out_of_envelope_samples), and its rate frame and z frame carry
//   kCanStatusOutOfEnvelope; in averaged mode a frame carries it when a sample of its block was
//   outside.
// - The delay lines of the compensators restart (AxisCompensator::reset) on reset_stream() (the
//   serial device was reopened) and when models are set. A lost frame inside a stream does not
//   restart them: the next good sample is fed as the next input.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "base/expected.hpp"
#include "config/settings.hpp"
#include "gateway/bias_capture.hpp"
#include "model/axis_compensator.hpp"
#include "model/axis_compensator_pack.hpp"
#include "model/gyro_compensator.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_layout.hpp"
#include "protocol/gyro_sample.hpp"

namespace gyrogate::gateway {

// One compensated sample as the data path saw it.
struct CompensatedSample {
  protocol::GyroSample raw;
  double corrected_x_dps = 0.0;
  double corrected_y_dps = 0.0;
  double corrected_z_dps = 0.0;  // 0 when the layout has no rate_z
  bool gyro_status_ok = true;
  bool out_of_envelope = false;  // outside the gyro model's trained envelope (see above)
};

// One compensator per axis, x, y, z (an axis without a model: a bypass compensator).
inline constexpr std::size_t kMaxRateAxes = 3;
using AxisCompensators = std::array<model::AxisCompensator, kMaxRateAxes>;

// What compensates the axes: the per-axis compensators (packed: model/axis_compensator_pack.hpp,
// what they give bit for bit), or (when gyro has a model) the gyro model over its axes, the
// per-axis compensators then standing for the axes it does not have.
struct PathModels {
  PathModels() = default;
  // Packs `axes` (allocates: not on the serial thread).
  PathModels(const AxisCompensators& axes, model::GyroCompensator gyro);

  model::AxisCompensatorPack axes;
  model::GyroCompensator gyro;
};

// Rate fields of a frame layout: 1 (x), 2 (x, y) or 3 (x, y, z; rate_z without rate_y counts 3
// too, y then being 0). DataPath::rate_axes() of a path with that layout.
[[nodiscard]] std::size_t rate_axes_of(const protocol::FrameLayout& frame);

// Where the data path's results go. Called synchronously from on_bytes / on_sync / send_* (and
// publish_sync_answer); the implementation must not call back into the DataPath, not even its
// const accessors (the DataPath is in the middle of a change).
class DataPathOutput {
 public:
  virtual ~DataPathOutput() = default;
  // A CAN frame to transmit (rate, aux, heartbeat or error frame).
  virtual void send_frame(const protocol::CanFrameBytes& frame) = 0;
  // Frames to transmit in this order, at once (a rate frame and its z frame): by default one
  // send_frame() each; an output may send them with one system call.
  virtual void send_frames(std::span<const protocol::CanFrameBytes> frames) {
    for (const protocol::CanFrameBytes& f : frames) send_frame(f);
  }
  // Every good sample, after compensation, before any frame it leads to is sent.
  virtual void on_sample(const CompensatedSample& sample) = 0;
};

struct DataPathOptions {
  protocol::FrameLayout frame;  // must pass validate()
  protocol::CanLayout can;      // must pass validate()
  config::CanTxMode mode = config::CanTxMode::kEverySample;
  std::uint32_t decimation = 10;  // >= 1; decimated and averaged only
  bool compensation = true;       // false: publish the raw rates even with a model
  // Residual biases subtracted from the published (corrected or bypassed) rate of each axis;
  // the raw rates (aux frame, recording) are never trimmed.
  double bias_trim_x_dps = 0.0;
  double bias_trim_y_dps = 0.0;
  double bias_trim_z_dps = 0.0;
  // false: no z frame even when the layout has rate_z (z is still decoded, compensated and in
  // the state); the CAN output of a two-axis gateway.
  bool z_frame = true;
  // The fault bit also from the faults the path sees itself (see above).
  bool fault_bit_from_path = false;
  // The least time between two rate frames (see above); 0 = none.
  std::chrono::microseconds inhibit_time_us{0};
};

// The rate frames' numbering, shared by every publisher of rate frames (lock-free: the serial
// thread's DataPath and the control thread's SYNC answers may publish at the same time during a
// change of mode; each frame still gets a number of its own).
struct RateFrameSequence {
  std::atomic<std::uint32_t> counter{0};    // the next frame's counter (mod 256 on the wire)
  std::atomic<std::uint64_t> published{0};  // since start or reset_counters()
  std::atomic<std::uint64_t> errors_at_last_publish{0};  // lost + damaged frames then
};

// What a publisher outside the DataPath's thread needs of it (SYNC answers, aux and heartbeat
// frames): trivially copyable, so that it can travel through a Seqlock.
struct DataPathState {
  bool has_sample = false;
  CompensatedSample latest;
  std::uint8_t status_bits = 0;    // status_bits()
  std::uint64_t frame_errors = 0;  // lost + damaged frames (decoder, cumulative)
  // What send_aux() would send (the block means in averaged mode).
  double aux_raw_x_dps = 0.0;
  double aux_raw_y_dps = 0.0;
  double aux_raw_z_dps = 0.0;  // the z frame's raw rate (the block mean when averaged)
  double aux_temp_degC = 0.0;
  BiasSums bias;               // the bias capture's sums (gateway/bias_capture.hpp)
  bool has_z = false;          // the frame layout has rate_z: rate frames are followed by z frames
  bool z_compensated = false;  // the z frame's compensation-on bit
  std::uint8_t rate_axes = 1;  // rate_axes()
  std::uint8_t compensated_axes = 0;          // compensated_axes()
  std::uint64_t out_of_envelope_samples = 0;  // since start or reset_counters()
};

// The answer to a SYNC frame (see the rules above) from a published state: in sync mode and
// after the first sample, the rate frame of state.latest (status: state.status_bits | extra_status,
// after gap when state.frame_errors moved since the sequence's previous frame) and its z frame
// when state.has_z, then its aux frame when the aux frame is enabled. Any thread; `options` must
// pass DataPath::check_options.
void publish_sync_answer(const DataPathOptions& options, const DataPathState& state,
                         std::uint8_t extra_status, RateFrameSequence& sequence,
                         DataPathOutput& out);

// The frames of the four TPDOs (rate, aux, rate z, diagnostic) for `state`, without publishing
// (no counter step, nothing sent): what SDO reads of the PDO value objects 0x2000-0x2003 show
// (protocol/canopen_pdo_mapping.hpp). The rate frames carry `counter` and `status` (the z frame
// its own compensation bit); in decimated and averaged modes the values are the latest
// sample's, not the block's. Any thread.
struct PdoFrames {
  protocol::CanFrameBytes rate, aux, rate_z, diagnostic;
};
[[nodiscard]] PdoFrames pdo_frames_of(const DataPathOptions& options, const DataPathState& state,
                                      std::uint8_t status, std::uint8_t counter,
                                      const protocol::CanHeartbeatValues& diagnostic);

class DataPath {
 public:
  // Fails when a layout does not validate or decimation is 0 (the Error names which).
  [[nodiscard]] static Expected<DataPath> create(const DataPathOptions& options);
  // What create() checks (the Error names the layout or key).
  [[nodiscard]] static Status check_options(const DataPathOptions& options);

  // Changes what is published, between two samples, keeping the decoder (its state and
  // counters), the compensators and the rate frame counter; an averaging block or decimation
  // phase in progress starts over. Fails (and changes nothing) when the frame layout differs
  // (that needs a new DataPath), when the CAN layout is invalid or decimation is 0.
  [[nodiscard]] Status reconfigure(const DataPathOptions& options);
  // reconfigure() without allocating: the new options are swapped in and `options` holds the
  // previous ones afterwards (to be destroyed elsewhere). Same checks and failure as reconfigure().
  [[nodiscard]] Status reconfigure_swap(DataPathOptions& options);
  // Zeroes the decoder counters, the published-frame count and the out-of-envelope count (the
  // CAN counter runs on).
  void reset_counters();

  // Replaces the models (the per-axis compensators x, y, z, packed, or the per-gyro model; fresh
  // delay lines); `model_loaded` sets the status bit. The compensator of an axis the layout does
  // not have is kept but never used. Destroys the previous models (a whole model file, maybe):
  // the serial thread uses swap_models().
  void set_models(PathModels models, bool model_loaded);
  // set_models() without destroying or allocating anything: `models` holds the previous ones
  // afterwards (whose destruction may free a whole model file). Runs one prediction of each new
  // model on a copy, so that its weights are in the calling thread's cache before the next
  // sample.
  void swap_models(PathModels& models, bool model_loaded);
  void set_model_rejected(bool rejected) { model_rejected_ = rejected; }
  void set_fault_active(bool active) { fault_active_ = active; }
  // CANopen NMT: false (not operational) publishes no rate frame and advances no counter, so
  // that the frames after NMT "start" continue the counter where it stopped. Default true.
  void set_pdo_enabled(bool enabled) { pdo_enabled_ = enabled; }
  // Bias capture: from start to stop, every good sample's published rates are summed
  // (state().bias).
  void start_bias_capture(std::uint32_t id) { bias_.start(id, has_z_ ? 3 : 2); }
  void stop_bias_capture() { bias_.stop(); }

  // Decodes `bytes` (any split), compensates each good sample and publishes per the mode.
  void on_bytes(std::span<const std::uint8_t> bytes, DataPathOutput& out);
  // The time of the bytes passed next (the caller's clock), for the inhibit time only.
  void set_time(std::chrono::steady_clock::time_point now) { now_ = now; }
  // A SYNC frame arrived: in sync mode, the frame set of the latest sample (see above).
  void on_sync(DataPathOutput& out);
  // The periodic aux frame of the latest sample (nothing before the first sample, nothing in
  // sync mode, where it follows the SYNC answer). The caller keeps the period.
  void send_aux(DataPathOutput& out);
  // A heartbeat frame (state operational) and the diagnostic frame with the current status bits.
  void send_heartbeat(std::uint32_t uptime_s, std::uint16_t can_dropped, DataPathOutput& out);
  // An error (EMCY) frame.
  void send_error(const protocol::CanErrorValues& values, DataPathOutput& out);

  // The serial device was reopened: forget the partial frame and restart the delay lines. The
  // bytes of the partial frame count as skipped; the gyro counter's jump shows as lost frames.
  void reset_stream();

  // Status bits as the next rate frame would carry them (without saturated and after-gap).
  [[nodiscard]] std::uint8_t status_bits() const;
  [[nodiscard]] const protocol::FrameDecoderCounters& decoder_counters() const {
    return decoder_.counters();
  }
  [[nodiscard]] std::uint64_t out_of_envelope_samples() const { return out_of_envelope_samples_; }
  [[nodiscard]] std::uint64_t rate_frames_published() const {
    return sequence_->published.load(std::memory_order_relaxed);
  }
  // The numbering this path shares with other publishers (never null).
  [[nodiscard]] const std::shared_ptr<RateFrameSequence>& rate_sequence() const {
    return sequence_;
  }
  // The latest sample, status and aux values as one value (for publishers on other threads).
  [[nodiscard]] DataPathState state() const;
  [[nodiscard]] bool has_sample() const { return has_latest_; }
  [[nodiscard]] const CompensatedSample& latest() const { return latest_; }
  [[nodiscard]] const DataPathOptions& options() const { return options_; }
  // rate_axes_of(options().frame).
  [[nodiscard]] std::size_t rate_axes() const { return rate_axes_; }
  [[nodiscard]] bool has_z() const { return has_z_; }
  // Bit 0 x, bit 1 y, bit 2 z: the axes of the layout whose published rate is a model's output
  // (compensation on and a model for the axis).
  [[nodiscard]] std::uint8_t compensated_axes() const { return compensated_axes_; }

 private:
  explicit DataPath(const DataPathOptions& options);
  void on_sample(const protocol::GyroSample& sample, DataPathOutput& out);
  void compensate(const protocol::GyroSample& sample, CompensatedSample& s);
  void publish(double x_dps, double y_dps, double z_dps, double raw_z_dps,
               std::uint8_t extra_status, DataPathOutput& out);
  void publish_aux(double raw_x_dps, double raw_y_dps, double temp_degC, DataPathOutput& out);

  void refresh_compensated_axes();

  DataPathOptions options_;
  protocol::FrameDecoder decoder_;
  model::AxisCompensatorPack comps_;
  unsigned layout_axes_ = 1;  // bit a: the layout has axis a (x always; y, z when present)
  model::GyroCompensator gyro_;
  std::size_t gyro_axes_ = 0;  // axes gyro_ compensates: min(its model's axes, rate_axes_)
  // The temperature gyro_ is given for a frame that carries none (has_temp false): its model's
  // reference temperature, where its temperature terms vanish and which lies inside its
  // envelope, rather than the frame's 0 degC.
  double gyro_temp_without_frame_temp_degC_ = 25.0;
  std::uint64_t out_of_envelope_samples_ = 0;
  bool block_out_of_envelope_ = false;  // averaged mode: a sample of this block was outside
  std::uint8_t compensated_axes_ = 0;   // compensated_axes(), kept with options_ and comps_
  std::size_t rate_axes_ = 1;
  bool has_y_ = false;
  bool has_z_ = false;
  bool model_loaded_ = false;
  bool model_rejected_ = false;
  bool fault_active_ = false;
  bool pdo_enabled_ = true;
  BiasAccumulator bias_;

  CompensatedSample latest_;
  bool has_latest_ = false;
  bool gyro_status_ok_ = true;
  std::uint64_t good_samples_ = 0;
  std::shared_ptr<RateFrameSequence> sequence_ = std::make_shared<RateFrameSequence>();
  // Averaged mode: sums over the current block.
  double sum_x_ = 0.0, sum_y_ = 0.0, sum_z_ = 0.0, sum_raw_x_ = 0.0, sum_raw_y_ = 0.0,
         sum_raw_z_ = 0.0, sum_temp_ = 0.0;
  std::uint32_t in_block_ = 0;
  std::chrono::steady_clock::time_point now_{};
  std::optional<std::chrono::steady_clock::time_point> last_rate_at_;  // inhibit time
  std::uint32_t decimation_phase_ = 0;  // decimated mode: good samples since the last publish
  // Averaged mode: the means of the last block, for the aux frame.
  double mean_raw_x_ = 0.0, mean_raw_y_ = 0.0, mean_raw_z_ = 0.0, mean_temp_ = 0.0;
};

}  // namespace gyrogate::gateway
