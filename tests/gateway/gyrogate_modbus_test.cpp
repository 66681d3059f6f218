// The real gyrogate binary read and configured over Modbus TCP by libmodbus clients, fed with
// gyro frames through a pseudo-terminal (no CAN on this host: the CAN output is checked in
// tests/integration/). The float32 rates must be the model's output for the latest sample; a
// configuration written over Modbus must reach the running data path and, on "save", the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include <sys/stat.h>

#include <memory>

#include "config/settings_file.hpp"
#include "model/axis_compensator.hpp"
#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_presets.hpp"
#include "protocol/modbus_word_order.hpp"
#include "tests/gateway/daemon_process.hpp"
#include "tests/gateway/modbus_test_client.hpp"

namespace gyrogate::testing {
namespace {

using namespace std::chrono_literals;

constexpr int kPollAttempts = 2000;  // of 10 ms

std::vector<std::uint8_t> frames(std::uint32_t first, std::uint32_t n) {
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t i = first; i < first + n; ++i) {
    protocol::GyroSample s;
    s.rate_x_dps = -15.0 + 0.01 * i;
    s.rate_y_dps = 12.0 - 0.02 * i;
    s.rate_z_dps = 7.0 - 0.015 * i;
    s.counter = i;
    (void)encoder.append(s, bytes);
  }
  return bytes;
}

// The model's outputs for the last of `bytes`' samples (after the ones before it: delay lines),
// axis by axis; an axis without a model passes its raw rate.
struct LastOutputs {
  double x = 0, y = 0, z = 0, raw_x = 0, raw_z = 0;
};
LastOutputs last_outputs(const std::shared_ptr<model::AxisModelFile>& file,
                         const std::vector<std::uint8_t>& bytes) {
  std::array<model::AxisCompensator, 3> c;
  for (std::size_t a = 0; a < 3; ++a) {
    const model::AxisModel* m = file->find(std::string(1, "xyz"[a]));
    if (m && m->elm)
      c[a] = model::AxisCompensator(std::shared_ptr<const model::ElmModel>(file, &*m->elm));
  }
  protocol::FrameDecoder decoder(protocol::stim300_rate_layout());
  LastOutputs out;
  decoder.feed(bytes, [&](const protocol::GyroSample& s) {
    out.x = c[0].correct(s.rate_x_dps);
    out.y = c[1].correct(s.rate_y_dps);
    out.z = c[2].correct(s.rate_z_dps);
    out.raw_x = s.rate_x_dps;
    out.raw_z = s.rate_z_dps;
  });
  return out;
}

std::uint16_t input_address(std::string_view name) {
  const auto* r = protocol::find_modbus_register(protocol::ModbusTable::kInputRegisters, name);
  EXPECT_NE(r, nullptr) << name;
  return r ? r->address : 0;
}

std::uint32_t read_u32(modbus_t* ctx, std::string_view name) {
  const auto r = read_input(ctx, input_address(name), 2);
  return protocol::decode_modbus_uint32(r[0], r[1], protocol::ModbusWordOrder::kABCD);
}

float input_float(modbus_t* ctx, std::string_view name) {
  const auto r = read_input(ctx, input_address(name), 2);
  return protocol::decode_modbus_float32(r[0], r[1], protocol::ModbusWordOrder::kABCD);
}

std::int16_t input_int16(modbus_t* ctx, std::string_view name) {
  return static_cast<std::int16_t>(read_input(ctx, input_address(name), 1)[0]);
}

class GyrogateModbus : public ::testing::Test {
 protected:
  void SetUp() override {
    port_ = free_tcp_port();
    model_ = write_test_model(dir_.path());
    link_ = dir_ / "gyro";
    auto p = posix::PtyPair::open({link_.string()});
    ASSERT_TRUE(p.ok());
    pty_.emplace(std::move(p).value());
    config_ = dir_ / "gyrogate.toml";
    write_text(config_, "[serial]\ndevice = \"" + link_.string() + "\"\n[model]\npath = \"" +
                            model_.string() + "\"\n[can]\ninterface = \"vcan9\"\n[modbus]\n" +
                            "tcp_port = " + std::to_string(port_) + "\n");
    daemon_ = std::make_unique<Daemon>(
        std::vector<std::string>{"--config", config_.string(), "--stats-json",
                                 (dir_ / "stats.json").string()},
        dir_ / "log.txt");
    ASSERT_TRUE(daemon_->wait_for_log("serial device")) << daemon_->log();
    ASSERT_TRUE(daemon_->wait_for_log("Modbus")) << daemon_->log();
  }

  ScratchDir dir_;
  std::uint16_t port_ = 0;
  std::filesystem::path model_, link_, config_;
  std::optional<posix::PtyPair> pty_;
  std::unique_ptr<Daemon> daemon_;
};

// Today's committed configuration (config/gyrogate.toml: the STIM300 preset, whose frame has z)
// and a committed schema-1 model file with x and y only, as installed gateways have them: x and
// y are the model's output at the addresses they always had, z is published raw, and the
// status says so (bit 11, compensated_axes 3, a warning in the log).
TEST(GyrogateModbusTwoAxisModel, TheCommittedConfigurationAndASchema1ModelKeepXAndYAndPassZRaw) {
  ScratchDir dir;
  const std::filesystem::path model = std::filesystem::path(GYROGATE_SOURCE_DIR) / "tests" /
                                      "gateway" / "data" / "model_schema1_xy.json";
  auto parsed = model::parse_axis_model_file(read_text(model));
  ASSERT_TRUE(parsed.ok()) << parsed.error().message();
  const auto file = std::make_shared<model::AxisModelFile>(std::move(parsed).value());
  ASSERT_EQ(file->find("z"), nullptr);
  const std::uint16_t port = free_tcp_port();
  const auto link = dir / "gyro";
  auto pty = posix::PtyPair::open({link.string()});
  ASSERT_TRUE(pty.ok());
  Daemon d({"--config",
            (std::filesystem::path(GYROGATE_SOURCE_DIR) / "config" / "gyrogate.toml").string(),
            "--device", link.string(), "--model", model.string(), "--can-interface", "vcan9",
            "--modbus-port", std::to_string(port)},
           dir / "log.txt");
  ASSERT_TRUE(d.wait_for_log("Modbus")) << d.log();
  EXPECT_TRUE(d.wait_for_log("no model for z")) << d.log();
  const auto bytes = frames(0, 300);
  ASSERT_TRUE(pty.value().write_all(bytes, 10s).ok());
  ASSERT_TRUE(wait_until_read(pty.value()));
  ModbusClient c = tcp_client(port);
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < 300; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(read_u32(c.get(), "good_frames"), 300U);
  const LastOutputs want = last_outputs(file, bytes);
  // x and y where they were (addresses of map version 1), the model's output.
  EXPECT_EQ(input_address("rate_x_dps"), 10);
  EXPECT_EQ(input_address("rate_y_dps"), 12);
  EXPECT_EQ(input_float(c.get(), "rate_x_dps"), static_cast<float>(want.x));
  EXPECT_EQ(input_float(c.get(), "rate_y_dps"), static_cast<float>(want.y));
  EXPECT_EQ(input_float(c.get(), "raw_rate_x_dps"), static_cast<float>(want.raw_x));
  EXPECT_EQ(input_int16(c.get(), "rate_x_dps_i16"), std::lround(want.x / 0.01));
  // z raw, said in the status.
  EXPECT_EQ(input_float(c.get(), "rate_z_dps"), static_cast<float>(want.raw_z));
  EXPECT_EQ(input_float(c.get(), "raw_rate_z_dps"), static_cast<float>(want.raw_z));
  const auto status = read_input(c.get(), input_address("status"), 1)[0];
  EXPECT_EQ(status & 0x3, protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn);
  EXPECT_NE(status & protocol::kModbusStatusZUncompensated, 0);
  EXPECT_EQ(read_input(c.get(), input_address("compensated_axes"), 1)[0], 3);
  EXPECT_EQ(read_input(c.get(), input_address("rate_axes"), 1)[0], 3);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

// A schema-2 model (one model over x, y, z) that says it saw only constant rates: the daemon
// loads it with a warning; the float32 rates are its GyroCompensator's output; a sample outside
// its trained envelope sets status bit 12 (and bit 7) while it is the latest, counts in input
// registers 80..81, and is published from the linear stage alone.
TEST(GyrogateModbusGyroModel, ASchema2ModelsEnvelopeShowsInStatusBit12AndRegisters80And81) {
  ScratchDir dir;
  const model::GyroModelFile file = test_gyro_model_file(/*trained_only_on_constant_rates=*/true);
  const auto model_path = dir / "gyro-model.json";
  write_text(model_path, model::to_json(file));
  const std::uint16_t port = free_tcp_port();
  const auto link = dir / "gyro";
  auto pty = posix::PtyPair::open({link.string()});
  ASSERT_TRUE(pty.ok());
  Daemon d({"--device", link.string(), "--model", model_path.string(), "--can-interface", "vcan9",
            "--modbus-port", std::to_string(port)},
           dir / "log.txt");
  ASSERT_TRUE(d.wait_for_log("Modbus")) << d.log();
  ASSERT_TRUE(d.wait_for_log("model loaded: gyro-model.json (test-gyro-v2)")) << d.log();
  EXPECT_TRUE(d.wait_for_log("was trained on constant rates only")) << d.log();
  EXPECT_EQ(d.count_in_log("no model for z"), 0U) << d.log();

  // 300 samples inside the envelope (+-40 deg/s), then one at x = 90 deg/s, outside.
  std::vector<protocol::GyroSample> samples;
  for (std::uint32_t i = 0; i < 301; ++i) {
    protocol::GyroSample s;
    s.rate_x_dps = i == 300 ? 90.0 : -15.0 + 0.01 * i;
    s.rate_y_dps = 12.0 - 0.02 * i;
    s.rate_z_dps = 7.0 - 0.015 * i;
    s.counter = i;
    samples.push_back(s);
  }
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (const auto& s : samples) (void)encoder.append(s, bytes);
  // What the gateway must publish: the decoded samples through one GyroCompensator.
  model::GyroCompensator reference(std::make_shared<const model::GyroModel>(file.model));
  protocol::FrameDecoder decoder(protocol::stim300_rate_layout());
  model::GyroOutput last;
  protocol::GyroSample last_raw;
  decoder.feed(bytes, [&](const protocol::GyroSample& s) {
    last = reference.correct(std::array<double, 3>{s.rate_x_dps, s.rate_y_dps, s.rate_z_dps},
                             s.temp_degC);
    last_raw = s;
  });
  ASSERT_FALSE(last.in_envelope);
  const auto linear = file.model.linear.evaluate(
      std::array<double, 3>{last_raw.rate_x_dps, last_raw.rate_y_dps, last_raw.rate_z_dps}, 0.0);
  EXPECT_EQ(last.rate_dps, linear);

  ASSERT_TRUE(pty.value().write_all(bytes, 10s).ok());
  ASSERT_TRUE(wait_until_read(pty.value()));
  ModbusClient c = tcp_client(port);
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < 301; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(read_u32(c.get(), "good_frames"), 301U);
  EXPECT_GE(read_input(c.get(), 0, 1)[0], 3);  // map version 3 or later (4: the bus budget)
  EXPECT_EQ(input_address("out_of_envelope_samples"), 80);
  EXPECT_EQ(read_u32(c.get(), "out_of_envelope_samples"), 1U);
  auto status = read_input(c.get(), input_address("status"), 1)[0];
  EXPECT_NE(status & protocol::kModbusStatusOutOfEnvelope, 0);
  EXPECT_NE(status & protocol::kCanStatusOutOfEnvelope, 0);
  EXPECT_EQ(read_input(c.get(), input_address("compensated_axes"), 1)[0], 7);
  EXPECT_EQ(input_float(c.get(), "rate_x_dps"), static_cast<float>(last.rate_dps[0]));
  EXPECT_EQ(input_float(c.get(), "rate_y_dps"), static_cast<float>(last.rate_dps[1]));
  EXPECT_EQ(input_float(c.get(), "rate_z_dps"), static_cast<float>(last.rate_dps[2]));

  // One more sample inside: bit 12 clears, the count stays.
  protocol::GyroSample inside = samples[299];
  inside.counter = 301;
  std::vector<std::uint8_t> one;
  (void)encoder.append(inside, one);
  ASSERT_TRUE(pty.value().write_all(one, 10s).ok());
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < 302; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(read_u32(c.get(), "good_frames"), 302U);
  status = read_input(c.get(), input_address("status"), 1)[0];
  EXPECT_EQ(status & protocol::kModbusStatusOutOfEnvelope, 0);
  EXPECT_EQ(read_u32(c.get(), "out_of_envelope_samples"), 1U);
  // Command 3 resets it with the other counters.
  write_ok(c.get(), holding_address("unlock"), {protocol::kModbusUnlockKey});
  write_ok(c.get(), holding_address("command"), {3});
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "out_of_envelope_samples") != 0; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(read_u32(c.get(), "out_of_envelope_samples"), 0U);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST_F(GyrogateModbus, ZRegistersAreTheZModelsOutput) {
  const auto xyz = write_test_model_xyz(dir_.path());
  ModbusClient c = tcp_client(port_);
  std::filesystem::rename(xyz, model_);
  daemon_->signal(SIGHUP);
  ASSERT_TRUE(daemon_->wait_for_log("(generation 2)")) << daemon_->log();
  const auto bytes = frames(0, 400);
  ASSERT_TRUE(pty_->write_all(bytes, 10s).ok());
  ASSERT_TRUE(wait_until_read(*pty_));
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < 400; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(read_u32(c.get(), "good_frames"), 400U);
  const LastOutputs want =
      last_outputs(std::make_shared<model::AxisModelFile>(test_model_file_xyz()), bytes);
  EXPECT_EQ(input_float(c.get(), "rate_z_dps"), static_cast<float>(want.z));
  EXPECT_EQ(input_float(c.get(), "raw_rate_z_dps"), static_cast<float>(want.raw_z));
  EXPECT_EQ(input_int16(c.get(), "rate_z_dps_i16"), std::lround(want.z / 0.01));
  EXPECT_EQ(input_int16(c.get(), "raw_rate_z_dps_i16"), std::lround(want.raw_z / 0.01));
  EXPECT_NE(want.z, want.raw_z);
  const auto status = read_input(c.get(), input_address("status"), 1)[0];
  EXPECT_EQ(status & protocol::kModbusStatusZUncompensated, 0);
  EXPECT_EQ(read_input(c.get(), input_address("compensated_axes"), 1)[0], 7);
  // The z trim over Modbus: the published z only.
  write_ok(c.get(), holding_address("unlock"), {protocol::kModbusUnlockKey});
  write_ok(c.get(), holding_address("bias_trim_z_dps"), {1250});  // 0.125 deg/s
  ASSERT_TRUE(daemon_->wait_for_log("settings applied")) << daemon_->log();
  // The serial thread takes the change between two reads: one frame at a time until a frame
  // after the change is published (bounded: a frame a try).
  std::vector<std::uint8_t> all = bytes;
  LastOutputs trimmed;
  float z = 0;
  for (std::uint32_t i = 400; i < 400 + 200; ++i) {
    const auto one = frames(i, 1);
    ASSERT_TRUE(pty_->write_all(one, 10s).ok());
    all.insert(all.end(), one.begin(), one.end());
    for (int k = 0; k < kPollAttempts && read_u32(c.get(), "good_frames") < i + 1; ++k) {
      std::this_thread::sleep_for(10ms);
    }
    trimmed = last_outputs(std::make_shared<model::AxisModelFile>(test_model_file_xyz()), all);
    z = input_float(c.get(), "rate_z_dps");
    if (z == static_cast<float>(trimmed.z - 0.125)) break;
  }
  EXPECT_EQ(z, static_cast<float>(trimmed.z - 0.125));
  EXPECT_EQ(input_float(c.get(), "raw_rate_z_dps"), static_cast<float>(trimmed.raw_z));
  EXPECT_EQ(daemon_->stop(), 0) << daemon_->log();
}

TEST_F(GyrogateModbus, Float32RatesAreTheModelOutputOfTheLatestSample) {
  const auto bytes = frames(0, 500);
  ASSERT_TRUE(pty_->write_all(bytes, 10s).ok());
  ASSERT_TRUE(wait_until_read(*pty_));
  // What the model gives for the last sample, after the 499 before it (delay line).
  auto file = std::make_shared<model::AxisModelFile>(test_model_file());
  model::AxisCompensator cx(std::shared_ptr<const model::ElmModel>(file, &*file->axes[0].elm));
  model::AxisCompensator cy(std::shared_ptr<const model::ElmModel>(file, &*file->axes[1].elm));
  protocol::FrameDecoder decoder(protocol::stim300_rate_layout());
  double x = 0, y = 0, raw_x = 0;
  decoder.feed(bytes, [&](const protocol::GyroSample& s) {
    x = cx.correct(s.rate_x_dps);
    y = cy.correct(s.rate_y_dps);
    raw_x = s.rate_x_dps;
  });
  ModbusClient c = tcp_client(port_);
  // The gateway may still be between its read and its snapshot: poll until the count is there
  // (kPollAttempts x 10 ms: a bound for a loaded machine and sanitizer builds, never reached
  // when things work).
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < 500; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(read_u32(c.get(), "good_frames"), 500U);
  const auto r = read_input(c.get(), input_address("rate_x_dps"), 6);
  EXPECT_EQ(protocol::decode_modbus_float32(r[0], r[1], protocol::ModbusWordOrder::kABCD),
            static_cast<float>(x));
  EXPECT_EQ(protocol::decode_modbus_float32(r[2], r[3], protocol::ModbusWordOrder::kABCD),
            static_cast<float>(y));
  EXPECT_EQ(protocol::decode_modbus_float32(r[4], r[5], protocol::ModbusWordOrder::kABCD),
            static_cast<float>(raw_x));
  const auto status = read_input(c.get(), input_address("status"), 1)[0];
  EXPECT_EQ(status & 0x3, protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn);
  EXPECT_EQ(daemon_->stop(), 0) << daemon_->log();
}

// A model reload whose file read is held up (the model path is now a FIFO that nobody writes
// yet: the reload's open() waits for a writer) holds up no frame: the serial thread decodes
// every frame meanwhile (counted on Modbus, which reads the serial thread's snapshot), and the
// reload completes with the new model once the file arrives.
TEST_F(GyrogateModbus, AModelReloadStuckOnItsFileHoldsUpNoFrame) {
  ASSERT_TRUE(daemon_->wait_for_log("model loaded")) << daemon_->log();
  std::filesystem::remove(model_);
  ASSERT_EQ(::mkfifo(model_.c_str(), 0600), 0);
  daemon_->signal(SIGHUP);
  ASSERT_TRUE(daemon_->wait_for_log("SIGHUP: reloading the model file")) << daemon_->log();
  constexpr std::uint32_t kFrames = 2000;
  ASSERT_TRUE(pty_->write_all(frames(0, kFrames), 10s).ok());
  ModbusClient c = tcp_client(port_);
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < kFrames; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(read_u32(c.get(), "good_frames"), kFrames) << "frames waited for the reload";
  // The reload is still waiting for its file: what passed went past it.
  EXPECT_EQ(daemon_->count_in_log("(generation 2)"), 0U) << daemon_->log();
  {
    std::ofstream fifo(model_, std::ios::binary);  // the daemon's open() is waiting: no block
    fifo << model::to_json(test_model_file());
  }
  ASSERT_TRUE(daemon_->wait_for_log("(generation 2)")) << daemon_->log();
  EXPECT_EQ(daemon_->stop(), 0) << daemon_->log();
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], kFrames);
  EXPECT_EQ(stats["model_generation"], 2);
}

TEST_F(GyrogateModbus, AConfigurationWrittenOverModbusRunsAndIsSaved) {
  ModbusClient c = tcp_client(port_);
  // Locked: refused with ILLEGAL FUNCTION, nothing changes.
  EXPECT_EQ(write_error(c.get(), holding_address("decimation"), {4}), EMBXILFUN);
  // Unlock, then mode decimated with N = 4 and "save" in one request.
  write_ok(c.get(), holding_address("unlock"), {protocol::kModbusUnlockKey});
  EXPECT_EQ(write_error(c.get(), holding_address("decimation"), {0}), EMBXILVAL);
  write_ok(c.get(), holding_address("can_mode"), {1, 4});
  write_ok(c.get(), holding_address("command"), {1});  // save
  auto saved = config::load_settings_file(config_);
  ASSERT_TRUE(saved.ok()) << saved.error().message();
  EXPECT_EQ(saved.value().can.mode, config::CanTxMode::kDecimated);
  EXPECT_EQ(saved.value().can.decimation, 4U);
  EXPECT_EQ(saved.value().serial.device, link_.string());  // the rest as it was
  // The running gateway publishes every 4th sample now.
  ASSERT_TRUE(daemon_->wait_for_log("settings applied: mode decimated")) << daemon_->log();
  ASSERT_TRUE(pty_->write_all(frames(0, 40), 10s).ok());
  ASSERT_TRUE(wait_until_read(*pty_));
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < 40; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(read_u32(c.get(), "published_samples"), 10U);
  // Reset counters, then reload a garbage model: refused, the status bit says so.
  write_ok(c.get(), holding_address("command"), {3});
  write_text(model_, "not json");
  write_ok(c.get(), holding_address("command"), {2});
  ASSERT_TRUE(daemon_->wait_for_log("model file refused")) << daemon_->log();
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") != 0; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(read_u32(c.get(), "good_frames"), 0U);
  // The refusal reaches the published status through the serial thread, which takes the
  // control thread's hand-over between two reads (within its 100-ms read timeout while no frame
  // comes): wait for it.
  auto status = read_input(c.get(), input_address("status"), 1)[0];
  for (int i = 0; i < kPollAttempts && (status & protocol::kCanStatusModelRejected) == 0; ++i) {
    std::this_thread::sleep_for(10ms);
    status = read_input(c.get(), input_address("status"), 1)[0];
  }
  EXPECT_NE(status & protocol::kCanStatusModelRejected, 0);
  EXPECT_EQ(daemon_->stop(), 0) << daemon_->log();
}

// Bias capture through the real binary: Modbus command 4 with a 1 s capture while the gyro sends
// a still platform's frames (a constant rate, the model's output constant too): status bit 9
// while it runs, result 2, the trims set to the published rate seen (so the published rate is
// then about 0), the holding registers showing the new trims.
TEST_F(GyrogateModbus, BiasCaptureOverModbusSetsTheTrims) {
  ModbusClient c = tcp_client(port_);
  write_ok(c.get(), holding_address("unlock"), {protocol::kModbusUnlockKey});
  write_ok(c.get(), holding_address("bias_capture_s"), {1});
  std::atomic<bool> stop{false};
  std::thread gyro([&] {
    const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
    PacedWriter w(500.0);
    for (std::uint32_t i = 0; !stop; ++i) {
      protocol::GyroSample g;
      g.rate_x_dps = 0.02;
      g.rate_y_dps = -0.015;
      g.rate_z_dps = 0.01;
      g.counter = i;
      std::vector<std::uint8_t> bytes;
      (void)encoder.append(g, bytes);
      if (!w.write(*pty_, bytes)) break;
    }
  });
  for (int i = 0; i < kPollAttempts && read_u32(c.get(), "good_frames") < 100; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  const float before = input_float(c.get(), "rate_x_dps");
  write_ok(c.get(), holding_address("command"), {4});
  bool seen_running = false;
  std::uint16_t result = 0;
  for (int i = 0; i < kPollAttempts; ++i) {
    const auto status = read_input(c.get(), input_address("status"), 1)[0];
    seen_running = seen_running || (status & protocol::kModbusStatusBiasCapture) != 0;
    result = read_input(c.get(), input_address("bias_capture_result"), 1)[0];
    if (result >= 2) break;
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(seen_running);
  ASSERT_EQ(result, 2) << daemon_->log();
  const float bias_x = input_float(c.get(), "bias_capture_x_dps");
  EXPECT_NEAR(bias_x, before, 1e-4);  // no trim was in force: the published rate itself
  EXPECT_GE(input_float(c.get(), "bias_capture_s"), 0.9F);
  EXPECT_GE(input_float(c.get(), "bias_capture_x_u_dps"), 0.0F);
  // The holding register shows the new trim (steps of 1e-4 deg/s) ...
  std::int16_t trim = 0;
  for (int i = 0; i < kPollAttempts; ++i) {
    trim =
        static_cast<std::int16_t>(read_holding(c.get(), holding_address("bias_trim_x_dps"), 1)[0]);
    if (trim != 0) break;
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_NEAR(trim * 1e-4, bias_x, 1e-4);
  // ... and the published rate is now about 0.
  float after = before;
  for (int i = 0; i < kPollAttempts && std::abs(after) > 1e-3; ++i) {
    std::this_thread::sleep_for(10ms);
    after = input_float(c.get(), "rate_x_dps");
  }
  EXPECT_NEAR(after, 0.0F, 1e-3F);
  stop = true;
  gyro.join();
  EXPECT_EQ(daemon_->stop(), 0) << daemon_->log();
}

// The CAN interface is missing (vcan9 does not exist): a fault at once, fault code 0x8140 on
// Modbus and the status bits "fault" and "CAN down" (its EMCY goes out when the interface is
// back: tests/integration).
TEST_F(GyrogateModbus, AMissingCanInterfaceIsAFaultAtOnce) {
  ModbusClient c = tcp_client(port_);
  std::uint16_t code = 0;
  for (int i = 0; i < kPollAttempts && code == 0; ++i) {
    code = read_input(c.get(), input_address("fault_code"), 1)[0];
    if (code == 0) std::this_thread::sleep_for(10ms);
  }
  // The missing interface, not the drops it causes (they are counted, not raised as overrun).
  EXPECT_EQ(code, static_cast<std::uint16_t>(protocol::CanFaultCode::kCanRecoveredBusOff));
  const auto status = read_input(c.get(), input_address("status"), 1)[0];
  EXPECT_NE(status & protocol::kModbusStatusCanDown, 0);
  EXPECT_NE(status & protocol::kCanStatusFault, 0);
  EXPECT_EQ(daemon_->stop(), 0) << daemon_->log();
}

}  // namespace
}  // namespace gyrogate::testing
