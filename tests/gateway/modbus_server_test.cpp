// The Modbus server with real clients: libmodbus' own client API over TCP on 127.0.0.1 and
// over RTU (two pseudo-terminal pairs bridged by a relay thread), and raw sockets / a raw pty
// for what a well-behaved client never sends (half requests, malformed headers, unsupported
// functions, bad CRCs, broadcasts, other units' frames). The server runs in-process with a fixed
// snapshot and a real ControlMailbox; the tests check the registers read, the exception codes
// (libmodbus' EMBX* errno), what reaches the mailbox, the saved file and the counters.
#include "gateway/modbus_server.hpp"
#include "protocol/device_identity.hpp"
#include "protocol/modbus_device_id.hpp"

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "config/settings_file.hpp"
#include "gateway/modbus_input_values.hpp"
#include "posix/pty_pair.hpp"
#include "posix/unique_fd.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/modbus_adu.hpp"
#include "protocol/modbus_register_map.hpp"
#include "tests/gateway/modbus_test_client.hpp"

namespace gyrogate::gateway {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using protocol::ModbusWordOrder;
using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using namespace gyrogate::testing;
constexpr std::uint16_t kKey = protocol::kModbusUnlockKey;

GatewaySnapshot fake_snapshot() {
  GatewaySnapshot s;
  s.has_sample = true;
  s.raw_x_dps = 12.75;
  s.raw_y_dps = -3.0;
  s.corrected_x_dps = 12.5;
  s.corrected_y_dps = -3.25;
  s.has_temp = true;
  s.temp_degC = 31.5;
  s.status_bits = protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn;
  s.fault_code = 0;
  s.decoder.good_frames = 100000;
  s.decoder.bad_checksums = 3;
  s.decoder.bytes_skipped = 17;
  s.decoder.lost_frames = 2;
  s.samples = 99998;
  s.rate_frames = 24999;
  s.can_frames_sent = 120000;
  s.can_frames_dropped = 4;
  s.model_generation = 70000;  // 70000 mod 65536 = 4464
  s.uptime_s = 3600;
  const std::string id = "elm-2024-07.json";
  std::memcpy(s.model_identity.data(), id.data(), id.size());
  return s;
}

// ---- raw sockets ----------------------------------------------------------------------------

// ---- the fixture ----------------------------------------------------------------------------

class ModbusServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto mailbox = ControlMailbox::create();
    ASSERT_TRUE(mailbox) << mailbox.error().message();
    mailbox_ = std::move(mailbox).value();
    std::string pattern = (fs::temp_directory_path() / "gyrogate-modbus-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    settings_.modbus.tcp_enabled = true;
    settings_.modbus.tcp_bind = "127.0.0.1";
  }
  void TearDown() override {
    server_.reset();
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Starts the server on a free port (retrying when another process took the port between the
  // probe and the bind).
  void start(const fs::path& config_path = {}, const ModbusServerOptions& options = {}) {
    for (int attempt = 0; attempt < 5; ++attempt) {
      if (settings_.modbus.tcp_enabled) settings_.modbus.tcp_port = free_tcp_port();
      auto server = ModbusServer::start(
          settings_, config_path, [this] { return snapshot_; }, *mailbox_, options);
      if (server) {
        server_ = std::move(server).value();
        return;
      }
      last_error_ = server.error().message();
      if (last_error_.find("EADDRINUSE") == std::string::npos) break;
    }
    FAIL() << last_error_;
  }

  std::uint16_t port() const { return settings_.modbus.tcp_port; }

  config::Settings settings_;
  GatewaySnapshot snapshot_ = fake_snapshot();
  std::unique_ptr<ControlMailbox> mailbox_;
  std::unique_ptr<ModbusServer> server_;
  fs::path dir_;
  std::string last_error_;
};

// ---- the input values -----------------------------------------------------------------------

TEST(ModbusInputValues, FromTheSnapshotAndTheCounters) {
  ModbusServerCounters counters;
  counters.requests = 41;
  counters.exceptions = 5;
  const protocol::ModbusInputValues v = modbus_input_values(fake_snapshot(), counters, false);
  EXPECT_EQ(v.rate_x_dps, 12.5);
  EXPECT_EQ(v.rate_y_dps, -3.25);
  EXPECT_EQ(v.raw_rate_x_dps, 12.75);
  EXPECT_EQ(v.raw_rate_y_dps, -3.0);
  EXPECT_EQ(v.temp_degC, 31.5);
  EXPECT_EQ(v.status, protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn);
  EXPECT_EQ(v.model_generation, 4464);
  EXPECT_EQ(v.published_samples, 24999U);  // rate frames, not samples
  EXPECT_EQ(v.good_frames, 100000U);
  EXPECT_EQ(v.bad_checksums, 3U);
  EXPECT_EQ(v.bytes_skipped, 17U);
  EXPECT_EQ(v.lost_frames, 2U);
  EXPECT_EQ(v.can_frames_sent, 120000U);
  EXPECT_EQ(v.can_frames_dropped, 4U);
  EXPECT_EQ(v.modbus_requests, 41U);
  EXPECT_EQ(v.modbus_exceptions, 5U);
  EXPECT_EQ(v.uptime_s, 3600U);
  EXPECT_EQ(std::string(v.model_identity.data()), "elm-2024-07.json");
}

TEST(ModbusInputValues, NoSampleGivesNaNAndUnlockSetsItsBit) {
  GatewaySnapshot s = fake_snapshot();
  s.has_sample = false;
  const protocol::ModbusInputValues v = modbus_input_values(s, {}, true);
  EXPECT_TRUE(std::isnan(v.rate_x_dps));
  EXPECT_TRUE(std::isnan(v.rate_y_dps));
  EXPECT_TRUE(std::isnan(v.raw_rate_x_dps));
  EXPECT_TRUE(std::isnan(v.raw_rate_y_dps));
  EXPECT_TRUE(std::isnan(v.temp_degC));
  EXPECT_EQ(v.status, protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn |
                          protocol::kModbusStatusConfigUnlocked);
}

TEST(ModbusInputValues, AFrameWithoutTemperatureGivesNaNNotZero) {
  GatewaySnapshot s = fake_snapshot();
  s.has_temp = false;  // e.g. STIM300 rate-only datagrams
  s.temp_degC = 0.0;
  const protocol::ModbusInputValues v = modbus_input_values(s, {}, false);
  EXPECT_TRUE(std::isnan(v.temp_degC));
  EXPECT_EQ(v.rate_x_dps, 12.5);  // the rates are there
}

// ---- TCP: reads -----------------------------------------------------------------------------

TEST_F(ModbusServerTest, InputRegistersInEveryWordOrder) {
  start();
  ModbusClient c = tcp_client(port());
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  for (const ModbusWordOrder order : protocol::kModbusWordOrders) {
    write_ok(c.get(), holding_address("word_order"), {static_cast<std::uint16_t>(order)});
    const ControlRequest posted = mailbox_->take();
    ASSERT_TRUE(posted.settings.has_value() || order == ModbusWordOrder::kABCD);
    if (posted.settings) {
      EXPECT_EQ(posted.settings->modbus.word_order, order);
    }

    const std::vector<std::uint16_t> r =
        read_input(c.get(), 0, protocol::kModbusInputRegisterCount);
    ASSERT_EQ(r.size(), protocol::kModbusInputRegisterCount);
    SCOPED_TRACE(std::string(protocol::to_string(order)));
    EXPECT_EQ(r[0], protocol::kModbusMapVersion);
    EXPECT_EQ(r[4], static_cast<std::uint16_t>(order));
    EXPECT_EQ(protocol::decode_modbus_float32(r[10], r[11], order), 12.5F);
    EXPECT_EQ(protocol::decode_modbus_float32(r[12], r[13], order), -3.25F);
    EXPECT_EQ(protocol::decode_modbus_float32(r[14], r[15], order), 12.75F);
    EXPECT_EQ(protocol::decode_modbus_float32(r[16], r[17], order), -3.0F);
    EXPECT_EQ(protocol::decode_modbus_float32(r[18], r[19], order), 31.5F);
    EXPECT_EQ(protocol::decode_modbus_uint32(r[22], r[23], order), 100000U);
    EXPECT_EQ(protocol::decode_modbus_uint32(r[38], r[39], order), 3600U);
    // libmodbus' own getters read the same floats.
    const std::uint16_t* rate_x = &r[10];
    switch (order) {
      case ModbusWordOrder::kABCD:
        EXPECT_EQ(modbus_get_float_abcd(rate_x), 12.5F);
        break;
      case ModbusWordOrder::kBADC:
        EXPECT_EQ(modbus_get_float_badc(rate_x), 12.5F);
        break;
      case ModbusWordOrder::kCDAB:
        EXPECT_EQ(modbus_get_float_cdab(rate_x), 12.5F);
        break;
      case ModbusWordOrder::kDCBA:
        EXPECT_EQ(modbus_get_float_dcba(rate_x), 12.5F);
        break;
    }
    // Order-independent registers.
    EXPECT_EQ(r[1], protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn |
                        protocol::kModbusStatusConfigUnlocked);
    EXPECT_EQ(r[3], 4464);
    EXPECT_EQ(r[5], 3150);                              // 31.5 degC / 0.01
    EXPECT_EQ(r[6], 1250);                              // 12.5 deg/s / 0.01
    EXPECT_EQ(r[7], static_cast<std::uint16_t>(-325));  // -3.25 deg/s
    EXPECT_EQ(protocol::decode_modbus_string(std::span(r).subspan(40, 16)), "elm-2024-07.json");
  }
}

TEST_F(ModbusServerTest, NoSampleReadsAsQuietNaN) {
  snapshot_.has_sample = false;
  start();
  ModbusClient c = tcp_client(port());
  const std::vector<std::uint16_t> r = read_input(c.get(), 5, 15);
  EXPECT_EQ(r[0], protocol::kModbusInt16NotAvailable);  // temperature_degC_i16
  EXPECT_EQ(r[1], protocol::kModbusInt16NotAvailable);  // rate_x_dps_i16
  EXPECT_THAT(std::vector(r.begin() + 5, r.begin() + 7), ElementsAre(0x7FC0, 0x0000));
  // A read of a partial range and of one half of a float is allowed.
  EXPECT_THAT(read_input(c.get(), 11, 1), ElementsAre(0x0000));
}

TEST_F(ModbusServerTest, HoldingRegistersShowTheSettings) {
  settings_.can.decimation = 33;
  settings_.can.mode = config::CanTxMode::kDecimated;
  start();
  ModbusClient c = tcp_client(port());
  const std::vector<std::uint16_t> r = read_holding(c.get(), 0, 5);
  EXPECT_THAT(r, ElementsAre(0, 0, 1, 1, 33));  // locked, no command, compensation, mode, N
}

// ---- TCP: writes ----------------------------------------------------------------------------

TEST_F(ModbusServerTest, WritesWithoutUnlockAreIllegalFunction) {
  start();
  ModbusClient c = tcp_client(port());
  EXPECT_EQ(write_error(c.get(), holding_address("can_mode"), {1}), EMBXILFUN);
  EXPECT_EQ(write_error(c.get(), holding_address("can_mode"), {1, 25}), EMBXILFUN);
  EXPECT_EQ(write_error(c.get(), protocol::kModbusHoldingCommand, {1}), EMBXILFUN);
  EXPECT_TRUE(mailbox_->take().empty());
  EXPECT_THAT(read_holding(c.get(), 3, 2), ElementsAre(0, 10));
  EXPECT_EQ(server_->settings(), settings_);
  EXPECT_EQ(server_->counters().exceptions, 3U);
}

TEST_F(ModbusServerTest, UnlockThenWriteCanModeAndDecimation) {
  start();
  ModbusClient c = tcp_client(port());
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  EXPECT_TRUE(mailbox_->take().empty());  // the unlock alone changes no setting
  write_ok(c.get(), holding_address("can_mode"), {1, 25});

  const ControlRequest posted = mailbox_->take();
  ASSERT_TRUE(posted.settings.has_value());
  EXPECT_EQ(posted.settings->can.mode, config::CanTxMode::kDecimated);
  EXPECT_EQ(posted.settings->can.decimation, 25U);
  EXPECT_FALSE(posted.reload_model);
  EXPECT_FALSE(posted.reset_counters);
  config::Settings expected = settings_;
  expected.can.mode = config::CanTxMode::kDecimated;
  expected.can.decimation = 25;
  EXPECT_EQ(*posted.settings, expected);
  EXPECT_EQ(server_->settings(), expected);

  EXPECT_THAT(read_holding(c.get(), 0, 5), ElementsAre(kKey, 0, 1, 1, 25));
  EXPECT_EQ(read_input(c.get(), 1, 1)[0] & protocol::kModbusStatusConfigUnlocked,
            protocol::kModbusStatusConfigUnlocked);
  // Writing anything else to the unlock register locks again.
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {0});
  EXPECT_EQ(write_error(c.get(), holding_address("decimation"), {7}), EMBXILFUN);
  EXPECT_EQ(read_input(c.get(), 1, 1)[0] & protocol::kModbusStatusConfigUnlocked, 0);
}

TEST_F(ModbusServerTest, OutOfRangeIsIllegalValueAndChangesNothing) {
  start();
  ModbusClient c = tcp_client(port());
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  EXPECT_EQ(write_error(c.get(), holding_address("decimation"), {0}), EMBXILVAL);
  EXPECT_EQ(write_error(c.get(), holding_address("can_mode"), {4}), EMBXILVAL);
  EXPECT_EQ(write_error(c.get(), holding_address("unit_id"), {248}), EMBXILVAL);
  EXPECT_EQ(write_error(c.get(), protocol::kModbusHoldingCommand, {7}), EMBXILVAL);
  EXPECT_THAT(read_holding(c.get(), 2, 3), ElementsAre(1, 0, 10));
  EXPECT_TRUE(mailbox_->take().empty());
  EXPECT_EQ(server_->settings(), settings_);
}

TEST_F(ModbusServerTest, IllegalAddresses) {
  start();
  ModbusClient c = tcp_client(port());
  EXPECT_EQ(read_input_error(c.get(), protocol::kModbusInputRegisterCount, 1), EMBXILADD);
  EXPECT_EQ(read_input_error(c.get(), 81, 10), EMBXILADD);
  EXPECT_EQ(read_holding_error(c.get(), protocol::kModbusHoldingRegisterCount, 1), EMBXILADD);
  EXPECT_EQ(read_holding_error(c.get(), 0xFFFF, 1), EMBXILADD);
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  EXPECT_EQ(write_error(c.get(), protocol::kModbusHoldingRegisterCount, {0}), EMBXILADD);
  // One half of a 32-bit register.
  EXPECT_EQ(write_error(c.get(), holding_address("rate_id"), {0x0000}), EMBXILADD);
  EXPECT_EQ(write_error(c.get(), holding_address("rate_id") + 1, {0x0123}), EMBXILADD);
  EXPECT_TRUE(mailbox_->take().empty());
  EXPECT_EQ(server_->counters().exceptions, 7U);
}

TEST_F(ModbusServerTest, MultiRegisterWriteIsAllOrNothing) {
  start();
  ModbusClient c = tcp_client(port());
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  const std::vector<std::uint16_t> before = read_holding(c.get(), 2, 7);
  // compensation off, averaged, N 50, aux 0, heartbeat 0, extended, word order 9 (bad).
  EXPECT_EQ(write_error(c.get(), 2, {0, 2, 50, 0, 0, 1, 9}), EMBXILVAL);
  EXPECT_EQ(read_holding(c.get(), 2, 7), before);
  EXPECT_TRUE(mailbox_->take().empty());
  // The same with a good word order goes through whole. Extended ids with the default 11-bit
  // ids are consistent.
  write_ok(c.get(), 2, {0, 2, 50, 0, 0, 1, 2});
  EXPECT_THAT(read_holding(c.get(), 2, 7), ElementsAre(0, 2, 50, 0, 0, 1, 2));
  const ControlRequest posted = mailbox_->take();
  ASSERT_TRUE(posted.settings.has_value());
  EXPECT_FALSE(posted.settings->model.compensation);
  EXPECT_EQ(posted.settings->can.mode, config::CanTxMode::kAveraged);
  EXPECT_EQ(posted.settings->can.decimation, 50U);
  EXPECT_TRUE(posted.settings->can.extended_ids);
  EXPECT_EQ(posted.settings->modbus.word_order, ModbusWordOrder::kCDAB);
}

TEST_F(ModbusServerTest, ANewWordOrderAppliesToThe32BitHoldingValuesOfLaterRequests) {
  start();
  ModbusClient c = tcp_client(port());
  const std::uint16_t rate_id = holding_address("rate_id");
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  write_ok(c.get(), holding_address("word_order"), {2});
  const std::vector<std::uint16_t> r = read_holding(c.get(), rate_id, 2);
  EXPECT_EQ(protocol::decode_modbus_uint32(r[0], r[1], ModbusWordOrder::kCDAB),
            protocol::kCanDefaultRateId);
  EXPECT_EQ(r[0], protocol::kCanDefaultRateId);  // CDAB: the low word first
  EXPECT_EQ(r[1], 0);
}

TEST_F(ModbusServerTest, SaveCommandWritesTheFileThatLoadsBack) {
  const fs::path path = dir_ / "gyrogate.toml";
  ASSERT_TRUE(config::save_settings_file(path, settings_));
  start(path);
  ModbusClient c = tcp_client(port());
  // unlock, save, compensation off, averaged, N 40: values first, then the save.
  write_ok(c.get(), 0, {kKey, 1, 0, 2, 40});
  const Expected<config::Settings> saved = config::load_settings_file(path);
  ASSERT_TRUE(saved) << saved.error().message();
  EXPECT_EQ(saved.value(), server_->settings());
  EXPECT_FALSE(saved.value().model.compensation);
  EXPECT_EQ(saved.value().can.mode, config::CanTxMode::kAveraged);
  EXPECT_EQ(saved.value().can.decimation, 40U);
  const ControlRequest posted = mailbox_->take();
  ASSERT_TRUE(posted.settings.has_value());
  EXPECT_EQ(*posted.settings, saved.value());
  EXPECT_EQ(read_holding(c.get(), 1, 1)[0], 0);  // the command reads 0
}

TEST_F(ModbusServerTest, SaveThatCannotBeDoneIsServerFailureAndChangesNothing) {
  start(dir_ / "missing-directory" / "gyrogate.toml");
  ModbusClient c = tcp_client(port());
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  EXPECT_EQ(write_error(c.get(), 1, {1, 0, 2, 40}), EMBXSFAIL);
  EXPECT_THAT(read_holding(c.get(), 1, 4), ElementsAre(0, 1, 0, 10));
  EXPECT_TRUE(mailbox_->take().empty());
  EXPECT_EQ(server_->settings(), settings_);
  EXPECT_FALSE(fs::exists(dir_ / "missing-directory"));
  // The failed write did not lock either (nothing changed): a plain write still works.
  write_ok(c.get(), holding_address("decimation"), {40});
  EXPECT_EQ(server_->settings().can.decimation, 40U);
}

TEST_F(ModbusServerTest, SaveWithoutAConfigurationFileIsServerFailure) {
  start();  // config_path ""
  ModbusClient c = tcp_client(port());
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  EXPECT_EQ(write_error(c.get(), protocol::kModbusHoldingCommand, {1}), EMBXSFAIL);
  EXPECT_TRUE(mailbox_->take().empty());
}

TEST_F(ModbusServerTest, ReloadAndResetCommands) {
  start();
  ModbusClient c = tcp_client(port());
  EXPECT_EQ(write_error(c.get(), protocol::kModbusHoldingCommand, {2}), EMBXILFUN);  // locked
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  write_ok(c.get(), protocol::kModbusHoldingCommand, {2});
  ControlRequest posted = mailbox_->take();
  EXPECT_TRUE(posted.reload_model);
  EXPECT_FALSE(posted.reset_counters);
  EXPECT_FALSE(posted.settings.has_value());
  EXPECT_EQ(server_->counters().exceptions, 1U);

  write_ok(c.get(), protocol::kModbusHoldingCommand, {3});
  posted = mailbox_->take();
  EXPECT_FALSE(posted.reload_model);
  EXPECT_TRUE(posted.reset_counters);
  const ModbusServerCounters after = server_->counters();
  EXPECT_EQ(after.requests, 1U);  // the reset's own answer
  EXPECT_EQ(after.exceptions, 0U);
  EXPECT_EQ(after.clients_open, 1U);
  const std::vector<std::uint16_t> r = read_input(c.get(), 34, 4);
  EXPECT_EQ(protocol::decode_modbus_uint32(r[0], r[1], ModbusWordOrder::kABCD), 1U);
  EXPECT_EQ(protocol::decode_modbus_uint32(r[2], r[3], ModbusWordOrder::kABCD), 0U);
}

// Command 6 asks the control thread to restart the CANopen node; node_id written with it
// comes as settings whose ids at the old node's defaults followed it.
TEST_F(ModbusServerTest, RestartCommandWithANewNodeId) {
  start();
  ModbusClient c = tcp_client(port());
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  write_ok(c.get(), holding_address("node_id"), {7});
  ControlRequest posted = mailbox_->take();
  ASSERT_TRUE(posted.settings.has_value());
  EXPECT_FALSE(posted.restart_node);
  EXPECT_EQ(posted.settings->can.node_id, 7);
  EXPECT_EQ(posted.settings->can.heartbeat_id, 0x707U);
  EXPECT_EQ(posted.settings->can.rate_z_id, 0x387U);
  write_ok(c.get(), protocol::kModbusHoldingCommand, {6});
  posted = mailbox_->take();
  EXPECT_TRUE(posted.restart_node);
  EXPECT_FALSE(posted.settings.has_value());
}

// ---- TCP: connections -----------------------------------------------------------------------

TEST_F(ModbusServerTest, NineClientsWhileOneHoldsAHalfSentRequest) {
  settings_.modbus.max_clients = 9;
  start();
  // Read input registers 10..13, transaction 0x0777, sent in two parts.
  const Bytes request = {0x07, 0x77, 0x00, 0x00, 0x00, 0x06, 0x01, 0x04, 0x00, 0x0A, 0x00, 0x04};
  posix::UniqueFd slow = connect_raw(port());
  send_all(slow.get(), Bytes(request.begin(), request.begin() + 3));

  std::vector<ModbusClient> clients;
  for (int i = 0; i < 8; ++i) clients.push_back(tcp_client(port()));
  for (int round = 0; round < 5; ++round) {
    for (ModbusClient& c : clients) {
      const std::vector<std::uint16_t> r = read_input(c.get(), 10, 4);
      ASSERT_EQ(r.size(), 4U);
      EXPECT_EQ(protocol::decode_modbus_float32(r[0], r[1], ModbusWordOrder::kABCD), 12.5F);
      EXPECT_EQ(protocol::decode_modbus_float32(r[2], r[3], ModbusWordOrder::kABCD), -3.25F);
    }
  }
  EXPECT_EQ(server_->counters().clients_open, 9U);

  // A tenth is one too many: accepted and closed at once.
  posix::UniqueFd tenth = connect_raw(port());
  send_all(tenth.get(), request);
  EXPECT_TRUE(closed_by_peer(tenth.get()));
  EXPECT_EQ(server_->counters().clients_refused, 1U);

  // The slow client finishes its request and gets its answer.
  send_all(slow.get(), Bytes(request.begin() + 3, request.end()));
  const Bytes answer = receive(slow.get(), 9 + 8);
  ASSERT_EQ(answer.size(), 17U);
  EXPECT_THAT(Bytes(answer.begin(), answer.begin() + 9),
              ElementsAre(0x07, 0x77, 0x00, 0x00, 0x00, 0x0B, 0x01, 0x04, 0x08));
  EXPECT_THAT(Bytes(answer.begin() + 9, answer.begin() + 13), ElementsAre(0x41, 0x48, 0x00, 0x00));

  const ModbusServerCounters counters = server_->counters();
  EXPECT_EQ(counters.clients_accepted, 9U);
  EXPECT_EQ(counters.requests, 41U);
  EXPECT_EQ(counters.exceptions, 0U);
}

TEST_F(ModbusServerTest, SixteenClientsPollingAtOnceAreAllAnsweredAndASeventeenthIsRefused) {
  start();  // the default limit: modbus.max_clients = 16
  ASSERT_EQ(settings_.modbus.max_clients, 16U);
  constexpr int kClients = 16, kReads = 50;
  std::vector<ModbusClient> clients;
  for (int i = 0; i < kClients; ++i) clients.push_back(tcp_client(port()));
  // Each client polls from a thread of its own, all at the same time.
  std::vector<int> good(kClients, 0);
  std::vector<std::thread> pollers;
  for (int i = 0; i < kClients; ++i) {
    pollers.emplace_back([&, i] {
      for (int k = 0; k < kReads; ++k) {
        const std::vector<std::uint16_t> r = read_input(clients[i].get(), 10, 4);
        good[i] += r.size() == 4U &&
                   protocol::decode_modbus_float32(r[0], r[1], ModbusWordOrder::kABCD) == 12.5F &&
                   protocol::decode_modbus_float32(r[2], r[3], ModbusWordOrder::kABCD) == -3.25F;
      }
    });
  }
  for (std::thread& t : pollers) t.join();
  for (int i = 0; i < kClients; ++i) EXPECT_EQ(good[i], kReads) << "client " << i;
  EXPECT_EQ(server_->counters().clients_open, 16U);
  posix::UniqueFd seventeenth = connect_raw(port());
  send_all(seventeenth.get(),
           {0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x01, 0x04, 0x00, 0x00, 0x00, 0x01});
  EXPECT_TRUE(closed_by_peer(seventeenth.get()));
  const ModbusServerCounters counters = server_->counters();
  EXPECT_EQ(counters.clients_refused, 1U);
  EXPECT_EQ(counters.requests, static_cast<std::uint64_t>(kClients * kReads));
  EXPECT_EQ(counters.exceptions, 0U);
}

TEST_F(ModbusServerTest, ARequestIncompleteTooLongIsClosedAndIdleClientsStay) {
  ModbusServerOptions options;
  options.incomplete_request_timeout = 300ms;
  start({}, options);
  ModbusClient idle = tcp_client(port());
  ASSERT_EQ(read_input(idle.get(), 0, 1).size(), 1U);
  posix::UniqueFd stalled = connect_raw(port());
  send_all(stalled.get(), {0x00, 0x01, 0x00});
  EXPECT_TRUE(closed_by_peer(stalled.get()));
  // The idle client (no partial request) was not closed.
  EXPECT_EQ(read_input(idle.get(), 0, 1)[0], protocol::kModbusMapVersion);
  EXPECT_EQ(server_->counters().clients_open, 1U);
}

TEST_F(ModbusServerTest, AllowListRefusesOtherPeers) {
  settings_.modbus.allow = {"127.0.0.1"};
  start();
  // From 127.0.0.2 (also loopback): refused.
  posix::UniqueFd other = connect_raw(port(), "127.0.0.2");
  send_all(other.get(), {0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x01, 0x04, 0x00, 0x00, 0x00, 0x01});
  EXPECT_TRUE(closed_by_peer(other.get()));
  EXPECT_EQ(server_->counters().clients_refused, 1U);
  EXPECT_EQ(server_->counters().clients_accepted, 0U);
  // From 127.0.0.1: served.
  ModbusClient c = tcp_client(port());
  EXPECT_EQ(read_input(c.get(), 0, 1)[0], protocol::kModbusMapVersion);
  EXPECT_EQ(server_->counters().clients_accepted, 1U);
}

TEST_F(ModbusServerTest, MalformedHeaderClosesOnlyThatConnection) {
  start();
  ModbusClient good = tcp_client(port());
  posix::UniqueFd bad = connect_raw(port());
  send_all(bad.get(), {0x00, 0x01, 0x00, 0x01, 0x00, 0x06, 0x01, 0x04, 0x00, 0x00, 0x00, 0x01});
  EXPECT_TRUE(closed_by_peer(bad.get()));
  posix::UniqueFd too_long = connect_raw(port());
  send_all(too_long.get(), {0x00, 0x01, 0x00, 0x00, 0x01, 0x00});  // length 256
  EXPECT_TRUE(closed_by_peer(too_long.get()));
  EXPECT_EQ(read_input(good.get(), 0, 1)[0], protocol::kModbusMapVersion);
}

// docs/register-map.md: "Precedence when a request breaks several rules: the count first
// (0x03), then the addresses (0x02, also while locked), then the lock (0x01), then the values
// (0x03)."
TEST_F(ModbusServerTest, ExceptionPrecedenceIsCountThenAddressThenLockThenValue) {
  start();
  posix::UniqueFd raw = connect_raw(port());
  // Locked, a write of 0 registers at a bad address: the count (03).
  send_all(raw.get(),
           {0x00, 0x01, 0x00, 0x00, 0x00, 0x07, 0x01, 0x10, 0xFF, 0xF0, 0x00, 0x00, 0x00});
  EXPECT_THAT(receive(raw.get(), 9),
              ElementsAre(0x00, 0x01, 0x00, 0x00, 0x00, 0x03, 0x01, 0x90, 0x03));
  ModbusClient c = tcp_client(port());
  // Locked, one register beyond the table: the address (02), not the lock.
  EXPECT_EQ(write_error(c.get(), protocol::kModbusHoldingRegisterCount, {0}), EMBXILADD);
  // Locked, one half of a 32-bit register: the address (02).
  EXPECT_EQ(write_error(c.get(), holding_address("rate_id"), {0x0000}), EMBXILADD);
  // Locked, a good address with a bad value: the lock (01), not the value.
  EXPECT_EQ(write_error(c.get(), holding_address("decimation"), {0}), EMBXILFUN);
  // Unlocked, the same bad value: now the value (03).
  write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
  EXPECT_EQ(write_error(c.get(), holding_address("decimation"), {0}), EMBXILVAL);
  EXPECT_TRUE(mailbox_->take().empty());
  EXPECT_EQ(server_->settings(), settings_);
}

// docs/register-map.md: "A write of more than 123 registers does not fit a Modbus frame: over
// TCP it is a malformed frame and the connection is closed ...; no exception is answered."
TEST_F(ModbusServerTest, AWriteOf124RegistersIsAMalformedFrameClosedWithoutAnAnswer) {
  start();
  ModbusClient good = tcp_client(port());
  posix::UniqueFd raw = connect_raw(port());
  // MBAP length 255: unit, function 0x10, address 0, quantity 124, byte count 248, 248 bytes.
  Bytes request = {0x00, 0x07, 0x00, 0x00, 0x00, 0xFF, 0x01, 0x10, 0x00, 0x00, 0x00, 124, 248};
  request.resize(request.size() + 248, 0x00);
  send_all(raw.get(), request);
  EXPECT_TRUE(closed_by_peer(raw.get()));  // closed, and no byte of an answer came first
  EXPECT_EQ(server_->counters().exceptions, 0U);
  EXPECT_EQ(read_input(good.get(), 0, 1)[0], protocol::kModbusMapVersion);
}

// docs/troubleshooting.md: refused writes are logged as warnings with the register and the
// reason; refused reads at level debug.
TEST_F(ModbusServerTest, ARefusedWriteIsLoggedAsAWarningWithItsReason) {
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  spdlog::set_level(spdlog::level::debug);
  start();
  {
    ModbusClient c = tcp_client(port());
    EXPECT_EQ(write_error(c.get(), holding_address("decimation"), {7}), EMBXILFUN);
    EXPECT_EQ(read_input_error(c.get(), protocol::kModbusInputRegisterCount, 1), EMBXILADD);
  }
  server_.reset();  // its thread has logged everything it will
  spdlog::set_default_logger(previous);
  bool write_warning = false, read_debug = false;
  for (const spdlog::details::log_msg_buffer& m : sink->last_raw()) {
    const std::string text(m.payload.data(), m.payload.size());
    if (m.level == spdlog::level::warn &&
        text.find("write of 1 register(s) at 4 refused (exception 1)") != std::string::npos &&
        text.find("configuration writes are locked") != std::string::npos) {
      write_warning = true;
    }
    if (m.level == spdlog::level::debug && text.find("read refused") != std::string::npos) {
      read_debug = true;
    }
  }
  EXPECT_TRUE(write_warning);
  EXPECT_TRUE(read_debug);
}

TEST_F(ModbusServerTest, RequestsLibmodbusWouldMishandleAreAnsweredByOurExceptions) {
  start();
  posix::UniqueFd raw = connect_raw(port());
  // Read device identification (0x2B / 0x0E) with a bad read code, to unit 0xFF: illegal data
  // value, unit echoed. Another MEI type (0x0D): illegal data value.
  send_all(raw.get(), {0x00, 0x09, 0x00, 0x00, 0x00, 0x05, 0xFF, 0x2B, 0x0E, 0x07, 0x00});
  EXPECT_THAT(receive(raw.get(), 9),
              ElementsAre(0x00, 0x09, 0x00, 0x00, 0x00, 0x03, 0xFF, 0xAB, 0x03));
  // Read coils: illegal function.
  send_all(raw.get(), {0x00, 0x0A, 0x00, 0x00, 0x00, 0x06, 0x01, 0x01, 0x00, 0x00, 0x00, 0x08});
  EXPECT_THAT(receive(raw.get(), 9),
              ElementsAre(0x00, 0x0A, 0x00, 0x00, 0x00, 0x03, 0x01, 0x81, 0x01));
  // Write multiple: quantity 2, byte count 2 (libmodbus 3.1.6 would read past the values).
  send_all(raw.get(), {0x00, 0x0B, 0x00, 0x00, 0x00, 0x09, 0x01, 0x10, 0x00, 0x00, 0x00, 0x02, 0x02,
                       0xC0, 0xDE});
  EXPECT_THAT(receive(raw.get(), 9),
              ElementsAre(0x00, 0x0B, 0x00, 0x00, 0x00, 0x03, 0x01, 0x90, 0x03));
  // A read PDU one byte too long, and a read of 0 registers.
  send_all(raw.get(),
           {0x00, 0x0C, 0x00, 0x00, 0x00, 0x07, 0x01, 0x04, 0x00, 0x00, 0x00, 0x01, 0x00});
  EXPECT_THAT(receive(raw.get(), 9),
              ElementsAre(0x00, 0x0C, 0x00, 0x00, 0x00, 0x03, 0x01, 0x84, 0x03));
  send_all(raw.get(), {0x00, 0x0D, 0x00, 0x00, 0x00, 0x06, 0x01, 0x03, 0x00, 0x00, 0x00, 0x00});
  EXPECT_THAT(receive(raw.get(), 9),
              ElementsAre(0x00, 0x0D, 0x00, 0x00, 0x00, 0x03, 0x01, 0x83, 0x03));
  // Two requests in one segment: both answered, in order; the connection is still good.
  send_all(raw.get(), {0x00, 0x0E, 0x00, 0x00, 0x00, 0x06, 0x00, 0x04, 0x00, 0x00, 0x00, 0x01,
                       0x00, 0x0F, 0x00, 0x00, 0x00, 0x06, 0x00, 0x03, 0x00, 0x02, 0x00, 0x01});
  EXPECT_THAT(receive(raw.get(), 22),
              ElementsAre(0x00, 0x0E, 0x00, 0x00, 0x00, 0x05, 0x00, 0x04, 0x02, 0x00, 0x04,  //
                          0x00, 0x0F, 0x00, 0x00, 0x00, 0x05, 0x00, 0x03, 0x02, 0x00, 0x01));
  EXPECT_EQ(server_->counters().exceptions, 5U);
}

// Read device identification over TCP, raw frames: the MBAP header of the request with the
// answer's length, the objects of the build's identity, the model identity as object 0x80.
TEST_F(ModbusServerTest, DeviceIdentificationOverTcp) {
  start();
  posix::UniqueFd raw = connect_raw(port());
  const protocol::DeviceIdentity id = protocol::gyrogate_identity();
  const auto objects = protocol::gyrogate_device_objects(id, "");
  std::vector<std::uint8_t> pdu = {0x2B, 0x0E, 0x01, 0x83, 0x00, 0x00, 0x03};
  for (int i = 0; i < 3; ++i) {
    pdu.push_back(objects[i].id);
    pdu.push_back(static_cast<std::uint8_t>(objects[i].value.size()));
    pdu.insert(pdu.end(), objects[i].value.begin(), objects[i].value.end());
  }
  send_all(raw.get(), {0x12, 0x34, 0x00, 0x00, 0x00, 0x05, 0x01, 0x2B, 0x0E, 0x01, 0x00});
  std::vector<std::uint8_t> want = {
      0x12, 0x34, 0x00, 0x00, 0x00, static_cast<std::uint8_t>(pdu.size() + 1), 0x01};
  want.insert(want.end(), pdu.begin(), pdu.end());
  EXPECT_THAT(receive(raw.get(), want.size()), ElementsAreArray(want));
  // Object 0x80 alone: the model identity of the snapshot (fake_snapshot()).
  send_all(raw.get(), {0x12, 0x35, 0x00, 0x00, 0x00, 0x05, 0x01, 0x2B, 0x0E, 0x04, 0x80});
  const std::string model = "elm-2024-07.json";
  std::vector<std::uint8_t> one = {0x12, 0x35,
                                   0x00, 0x00,
                                   0x00, static_cast<std::uint8_t>(10 + model.size()),
                                   0x01, 0x2B,
                                   0x0E, 0x04,
                                   0x83, 0x00,
                                   0x00, 0x01,
                                   0x80, static_cast<std::uint8_t>(model.size())};
  one.insert(one.end(), model.begin(), model.end());
  EXPECT_THAT(receive(raw.get(), one.size()), ElementsAreArray(one));
  EXPECT_EQ(server_->counters().requests, 2U);
  EXPECT_EQ(server_->counters().exceptions, 0U);
}

// The objects come from the settings' [identity] (as CANopen 0x1008 / 0x1018 do): a read of
// one object (code 4) gives its text; the version stays the build's.
TEST_F(ModbusServerTest, DeviceIdentificationFromTheSettings) {
  settings_.identity.vendor_name = "ACME";
  settings_.identity.vendor_url = "https://example.com/u";
  start();
  posix::UniqueFd raw = connect_raw(port());
  const auto one_object = [&raw](std::uint8_t object, const std::string& text) {
    send_all(raw.get(), {0x00, 0x01, 0x00, 0x00, 0x00, 0x05, 0x01, 0x2B, 0x0E, 0x04, object});
    std::vector<std::uint8_t> want = {0x00,   0x01,
                                      0x00,   0x00,
                                      0x00,   static_cast<std::uint8_t>(10 + text.size()),
                                      0x01,   0x2B,
                                      0x0E,   0x04,
                                      0x83,   0x00,
                                      0x00,   0x01,
                                      object, static_cast<std::uint8_t>(text.size())};
    want.insert(want.end(), text.begin(), text.end());
    EXPECT_THAT(receive(raw.get(), want.size()), ElementsAreArray(want));
  };
  one_object(0x00, "ACME");
  one_object(0x03, "https://example.com/u");
  one_object(0x02, protocol::gyrogate_identity().major_minor());
}

TEST_F(ModbusServerTest, StartErrors) {
  settings_.modbus.tcp_enabled = false;
  auto none = ModbusServer::start(
      settings_, {}, [] { return GatewaySnapshot{}; }, *mailbox_);
  ASSERT_FALSE(none);
  EXPECT_THAT(none.error().what, ::testing::HasSubstr("nothing to serve"));

  // A port taken by a listener of ours: bound to port 0, so that no other process (ctest runs
  // tests in parallel) can take it between a probe and this bind.
  settings_.modbus.tcp_enabled = true;
  posix::UniqueFd taken(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = 0;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(taken.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(taken.get(), 1), 0);
  socklen_t length = sizeof addr;
  ASSERT_EQ(::getsockname(taken.get(), reinterpret_cast<sockaddr*>(&addr), &length), 0);
  settings_.modbus.tcp_port = ntohs(addr.sin_port);
  auto busy = ModbusServer::start(
      settings_, {}, [] { return GatewaySnapshot{}; }, *mailbox_);
  ASSERT_FALSE(busy);
  EXPECT_THAT(busy.error().message(), ::testing::HasSubstr("bind failed"));
  EXPECT_THAT(busy.error().message(), ::testing::HasSubstr("EADDRINUSE"));

  settings_.modbus.tcp_enabled = false;
  settings_.modbus.rtu.device = (dir_ / "no-such-tty").string();
  auto no_tty = ModbusServer::start(
      settings_, {}, [] { return GatewaySnapshot{}; }, *mailbox_);
  ASSERT_FALSE(no_tty);
  EXPECT_THAT(no_tty.error().message(), ::testing::HasSubstr("no-such-tty"));
}

// ---- RTU ------------------------------------------------------------------------------------

// Copies bytes both ways between two pty masters until destroyed: the wire between the
// server's tty (the slave of one pair) and the client's (the slave of the other).
class PtyRelay {
 public:
  PtyRelay(int a, int b) : stop_(::eventfd(0, EFD_CLOEXEC)), thread_([this, a, b] { run(a, b); }) {}
  ~PtyRelay() {
    const std::uint64_t one = 1;
    (void)!::write(stop_.get(), &one, sizeof one);
    thread_.join();
  }

 private:
  void run(int a, int b) {
    for (;;) {
      std::array<pollfd, 3> p = {pollfd{a, POLLIN, 0}, pollfd{b, POLLIN, 0},
                                 pollfd{stop_.get(), POLLIN, 0}};
      if (::poll(p.data(), p.size(), -1) < 0) continue;
      if (p[2].revents != 0) return;
      bool moved = false;
      for (int i = 0; i < 2; ++i) {
        if ((p[i].revents & POLLIN) == 0) continue;
        std::array<std::uint8_t, 512> chunk{};
        const ssize_t n = ::read(p[i].fd, chunk.data(), chunk.size());
        if (n <= 0) continue;
        moved = true;
        const int to = i == 0 ? b : a;
        for (ssize_t done = 0; done < n;) {
          const ssize_t w = ::write(to, chunk.data() + done, static_cast<std::size_t>(n - done));
          if (w > 0) {
            done += w;
          } else {
            pollfd out{to, POLLOUT, 0};
            ::poll(&out, 1, 100);
          }
        }
      }
      // A master whose slave is not open polls POLLHUP: do not spin on it.
      if (!moved) std::this_thread::sleep_for(1ms);
    }
  }

  posix::UniqueFd stop_;
  std::thread thread_;
};

posix::PtyPair open_pty() {
  auto pty = posix::PtyPair::open();
  EXPECT_TRUE(pty) << pty.error().message();
  return std::move(pty).value();
}

TEST_F(ModbusServerTest, RtuWithALibmodbusClient) {
  posix::PtyPair server_side = open_pty();
  posix::PtyPair client_side = open_pty();
  settings_.modbus.tcp_enabled = false;
  settings_.modbus.rtu.device = server_side.slave_path();
  settings_.modbus.rtu.baud = 19200;
  settings_.modbus.rtu.parity = config::Parity::kEven;
  settings_.modbus.unit_id = 7;
  start();

  ModbusClient c(modbus_new_rtu(client_side.slave_path().c_str(), 19200, 'E', 8, 1));
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(modbus_set_slave(c.get(), 7), 0);
  modbus_set_response_timeout(c.get(), kIoTimeoutMs / 1000, 0);
  modbus_set_byte_timeout(c.get(), kIoTimeoutMs / 1000, 0);
  ASSERT_EQ(modbus_connect(c.get()), 0) << modbus_strerror(errno);
  {
    PtyRelay relay(server_side.master_fd(), client_side.master_fd());
    const std::vector<std::uint16_t> r = read_input(c.get(), 10, 4);
    ASSERT_EQ(r.size(), 4U);
    EXPECT_EQ(modbus_get_float_abcd(&r[0]), 12.5F);
    EXPECT_EQ(modbus_get_float_abcd(&r[2]), -3.25F);

    EXPECT_EQ(write_error(c.get(), holding_address("can_mode"), {3}), EMBXILFUN);
    write_ok(c.get(), protocol::kModbusHoldingUnlock, {kKey});
    write_ok(c.get(), holding_address("can_mode"), {3});
    const ControlRequest posted = mailbox_->take();
    ASSERT_TRUE(posted.settings.has_value());
    EXPECT_EQ(posted.settings->can.mode, config::CanTxMode::kSync);
    EXPECT_THAT(read_holding(c.get(), 3, 2), ElementsAre(3, 10));
    EXPECT_EQ(read_input_error(c.get(), protocol::kModbusInputRegisterCount, 1), EMBXILADD);
  }
  const ModbusServerCounters counters = server_->counters();
  EXPECT_EQ(counters.requests, 6U);
  EXPECT_EQ(counters.exceptions, 2U);
  EXPECT_EQ(counters.rtu_bytes_dropped, 0U);
  server_.reset();  // before its pty goes away
}

TEST_F(ModbusServerTest, RtuDeviceThatGoesAwayIsOpenedAgain) {
  const std::string link = (dir_ / "ttyRTU").string();
  auto first = posix::PtyPair::open(posix::PtyPairOptions{link});
  ASSERT_TRUE(first) << first.error().message();
  settings_.modbus.tcp_enabled = false;
  settings_.modbus.rtu.device = link;
  settings_.modbus.unit_id = 7;
  ModbusServerOptions options;
  options.rtu_reopen_delay = 20ms;
  start({}, options);

  Bytes request = {0x07, 0x04, 0x00, 0x00, 0x00, 0x01};
  const auto crc = protocol::modbus_rtu_crc_bytes(request);
  request.insert(request.end(), crc.begin(), crc.end());
  // Sends the request until an answer comes (the server may not have the port open yet: what
  // is written before it opens is discarded by the open), for at most kReopenBound: a bound
  // never reached when things work, long enough for a loaded machine and a sanitizer build.
  static constexpr auto kReopenBound = std::chrono::seconds(30);
  const auto ask = [&request](posix::PtyPair& pty) {
    const auto end = std::chrono::steady_clock::now() + kReopenBound;
    while (std::chrono::steady_clock::now() < end) {
      if (!pty.write_all(request, std::chrono::milliseconds(kIoTimeoutMs))) return false;
      pollfd p{pty.master_fd(), POLLIN, 0};
      if (::poll(&p, 1, 100) > 0) {
        std::array<std::uint8_t, 64> chunk{};
        if (pty.read(chunk).ok() && chunk[0] == 0x07 && chunk[1] == 0x04) return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(ask(first.value()));
  first.value().close();  // unplugged: the server sees a hangup
  auto second = posix::PtyPair::open(posix::PtyPairOptions{link});
  ASSERT_TRUE(second) << second.error().message();
  EXPECT_TRUE(ask(second.value()));
  server_.reset();  // before its pty goes away
}

// RTU frames straight into the server's pty, answers read from it.
class ModbusRtuRawTest : public ModbusServerTest {
 protected:
  void SetUp() override {
    ModbusServerTest::SetUp();
    pty_.emplace(open_pty());
    settings_.modbus.tcp_enabled = false;
    settings_.modbus.rtu.device = pty_->slave_path();
    settings_.modbus.unit_id = 7;
    start();
  }

  void send(const Bytes& bytes) {
    ASSERT_TRUE(pty_->write_all(bytes, std::chrono::milliseconds(kIoTimeoutMs)));
  }
  static Bytes with_crc(Bytes frame) {
    const auto crc = protocol::modbus_rtu_crc_bytes(frame);
    frame.insert(frame.end(), crc.begin(), crc.end());
    return frame;
  }
  // The next n bytes the server sends.
  Bytes answer(std::size_t n) {
    Bytes out;
    while (out.size() < n) {
      pollfd p{pty_->master_fd(), POLLIN, 0};
      if (::poll(&p, 1, kIoTimeoutMs) <= 0) break;
      std::array<std::uint8_t, 512> chunk{};
      const posix::ReadResult r = pty_->read(std::span(chunk).first(n - out.size()));
      if (r.ok()) out.insert(out.end(), chunk.begin(), chunk.begin() + r.bytes);
      if (r.hangup()) break;
    }
    return out;
  }

  std::optional<posix::PtyPair> pty_;  // closed after TearDown() stopped the server
};

TEST_F(ModbusRtuRawTest, AnswersItsUnitIdOnly) {
  send(with_crc({0x08, 0x04, 0x00, 0x00, 0x00, 0x01}));  // unit 8: not this server
  send(with_crc({0x07, 0x04, 0x00, 0x00, 0x00, 0x01}));
  EXPECT_EQ(answer(7), with_crc({0x07, 0x04, 0x02, 0x00, protocol::kModbusMapVersion}));
  EXPECT_EQ(server_->counters().requests, 1U);
}

TEST_F(ModbusRtuRawTest, BroadcastWritesApplyWithoutAnswer) {
  send(with_crc({0x00, 0x06, 0x00, 0x00, 0xC0, 0xDE}));  // unlock
  send(with_crc({0x00, 0x06, 0x00, 0x04, 0x00, 0x2A}));  // decimation 42
  send(with_crc({0x00, 0x04, 0x00, 0x00, 0x00, 0x01}));  // a broadcast read: ignored
  send(with_crc({0x07, 0x03, 0x00, 0x04, 0x00, 0x01}));
  // The first bytes back are the answer to the last request.
  EXPECT_EQ(answer(7), with_crc({0x07, 0x03, 0x02, 0x00, 0x2A}));
  const ControlRequest posted = mailbox_->take();
  ASSERT_TRUE(posted.settings.has_value());
  EXPECT_EQ(posted.settings->can.decimation, 42U);
}

TEST_F(ModbusRtuRawTest, NoiseAndBadCrcAreSkipped) {
  Bytes line = {0xFF, 0x07, 0x03};  // noise
  Bytes bad = with_crc({0x07, 0x04, 0x00, 0x00, 0x00, 0x02});
  bad.back() ^= 0x01;  // a bad CRC: never answered
  line.insert(line.end(), bad.begin(), bad.end());
  const Bytes good = with_crc({0x07, 0x04, 0x00, 0x03, 0x00, 0x01});
  line.insert(line.end(), good.begin(), good.end());
  send(line);
  EXPECT_EQ(answer(7), with_crc({0x07, 0x04, 0x02, 0x11, 0x70}));  // model_generation 4464
  EXPECT_EQ(server_->counters().rtu_bytes_dropped, 11U);
  EXPECT_EQ(server_->counters().requests, 1U);
}

TEST_F(ModbusRtuRawTest, UnsupportedFunctionIsIllegalFunction) {
  send(with_crc({0x07, 0x01, 0x00, 0x00, 0x00, 0x08}));  // read coils
  EXPECT_EQ(answer(5), with_crc({0x07, 0x81, 0x01}));
  // Write multiple with a byte count that does not match the quantity.
  send(with_crc({0x07, 0x10, 0x00, 0x00, 0x00, 0x02, 0x02, 0xC0, 0xDE}));
  EXPECT_EQ(answer(5), with_crc({0x07, 0x90, 0x03}));
  EXPECT_EQ(server_->counters().exceptions, 2U);
}

TEST_F(ModbusRtuRawTest, DeviceIdentificationOverRtu) {
  send(with_crc({0x07, 0x2B, 0x0E, 0x04, 0x00}));  // object 0x00 alone: the vendor name
  const std::string vendor = protocol::gyrogate_identity().vendor_name;
  Bytes pdu = {0x07, 0x2B, 0x0E, 0x04, 0x83,
               0x00, 0x00, 0x01, 0x00, static_cast<std::uint8_t>(vendor.size())};
  pdu.insert(pdu.end(), vendor.begin(), vendor.end());
  const Bytes want = with_crc(pdu);
  EXPECT_EQ(answer(want.size()), want);
  send(with_crc({0x07, 0x2B, 0x0E, 0x04, 0x42}));  // no object 0x42: illegal data address
  EXPECT_EQ(answer(5), with_crc({0x07, 0xAB, 0x02}));
  send(with_crc({0x00, 0x2B, 0x0E, 0x01, 0x00}));  // broadcast: no answer
  send(with_crc({0x07, 0x04, 0x00, 0x00, 0x00, 0x01}));
  EXPECT_EQ(answer(7), with_crc({0x07, 0x04, 0x02, 0x00, protocol::kModbusMapVersion}));
}

TEST_F(ModbusRtuRawTest, ANewUnitIdAppliesFromTheNextRequest) {
  send(with_crc({0x07, 0x10, 0x00, 0x00, 0x00, 0x01, 0x02, 0xC0, 0xDE}));
  EXPECT_EQ(answer(8), with_crc({0x07, 0x10, 0x00, 0x00, 0x00, 0x01}));
  const std::uint8_t unit_id = static_cast<std::uint8_t>(holding_address("unit_id"));
  send(with_crc({0x07, 0x06, 0x00, unit_id, 0x00, 0x09}));
  EXPECT_EQ(answer(8), with_crc({0x07, 0x06, 0x00, unit_id, 0x00, 0x09}));  // old id answers
  send(with_crc({0x07, 0x04, 0x00, 0x00, 0x00, 0x01}));                     // ignored now
  send(with_crc({0x09, 0x04, 0x00, 0x00, 0x00, 0x01}));
  EXPECT_EQ(answer(7), with_crc({0x09, 0x04, 0x02, 0x00, protocol::kModbusMapVersion}));
  EXPECT_EQ(server_->settings().modbus.unit_id, 9);
}

}  // namespace
}  // namespace gyrogate::gateway
