// The real gyrogate binary on this host, fed through a pseudo-terminal. The host has no CAN, so
// the daemon's CAN output is absent here (frames are dropped and counted, as the daemon does
// whenever its interface is missing); what it carries is checked on vcan in
// tests/integration/gateway_test.cpp. Here: command line, configuration errors, the record
// mode, SIGHUP model reloads, SIGTERM, and reconnecting after an unplug.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <sstream>
#include <thread>

#include "config/settings.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_presets.hpp"
#include "protocol/recording_csv.hpp"
#include "tests/gateway/daemon_process.hpp"

namespace gyrogate::testing {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

std::vector<std::uint8_t> stim_frames(std::uint32_t first, std::size_t n,
                                      std::vector<protocol::GyroSample>* sent = nullptr) {
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < n; ++i) {
    protocol::GyroSample s;
    const double t = static_cast<double>(first + i);
    s.rate_x_dps = 10.0 * std::sin(t * 0.01);
    s.rate_y_dps = -5.0 + 0.001 * t;
    s.rate_z_dps = 3.0 * std::cos(t * 0.02);
    s.counter = first + static_cast<std::uint32_t>(i);
    (void)encoder.append(s, bytes);
    if (sent) sent->push_back(s);
  }
  return bytes;
}

posix::PtyPair open_pty(const std::filesystem::path& link) {
  auto p = posix::PtyPair::open({link.string()});
  if (!p.ok()) throw std::runtime_error(p.error().message());
  return std::move(p).value();
}

class GyrogateCli : public ::testing::Test {
 protected:
  ScratchDir dir_;
};

TEST_F(GyrogateCli, PrintDbcIsTheCommittedFile) {
  const RunResult r = run_gyrogate({"--print-dbc"}, dir_.path());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output,
            read_text(std::filesystem::path(GYROGATE_SOURCE_DIR) / "config" / "gyrogate.dbc"));
}

TEST_F(GyrogateCli, PrintEdsIsTheCommittedFile) {
  const RunResult r = run_gyrogate({"--print-eds"}, dir_.path());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output,
            read_text(std::filesystem::path(GYROGATE_SOURCE_DIR) / "config" / "gyrogate.eds"));
}

// --node-id moves the ids that follow the node id, and the EDS says the node's COB-IDs.
TEST_F(GyrogateCli, NodeIdOptionMovesTheDefaultIds) {
  const RunResult r = run_gyrogate({"--node-id", "5", "--print-config"}, dir_.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("node_id = 5\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rate_id = 0x185\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("heartbeat_id = 0x705\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("diagnostic_id = 0x485\n"), std::string::npos) << r.output;
  EXPECT_EQ(run_gyrogate({"--node-id", "128", "--print-config"}, dir_.path()).exit_code, 2);
}

// docs/register-map.md's copy of the register map is the one the code prints (between the
// markers).
TEST_F(GyrogateCli, RegisterMapDocIsThePrintedOne) {
  const RunResult r = run_gyrogate({"--print-register-map"}, dir_.path());
  ASSERT_EQ(r.exit_code, 0);
  const std::string doc =
      read_text(std::filesystem::path(GYROGATE_SOURCE_DIR) / "docs" / "register-map.md");
  const std::string begin = "<!-- register map: begin (gyrogate --print-register-map) -->\n";
  const std::string end = "<!-- register map: end -->";
  const auto b = doc.find(begin);
  const auto e = doc.find(end);
  ASSERT_NE(b, std::string::npos) << "docs/register-map.md has no register map begin marker";
  ASSERT_NE(e, std::string::npos) << "docs/register-map.md has no register map end marker";
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), r.output)
      << "regenerate docs/register-map.md from gyrogate --print-register-map (see its top)";
}

TEST_F(GyrogateCli, AnInvalidSettingNamesFileKeyValueAndRange) {
  const auto cfg = dir_ / "bad.toml";
  write_text(cfg, "[serial]\ndevice = \"/dev/ttyUSB0\"\nbaud = 0\n");
  const RunResult r = run_gyrogate({"--config", cfg.string()}, dir_.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(cfg.string() + ":3: serial.baud"));
  EXPECT_THAT(r.output, HasSubstr("0 is out of range [1, 4000000]"));
}

TEST_F(GyrogateCli, AnInvalidOverrideIsNamedToo) {
  const RunResult r = run_gyrogate({"--decimation", "0", "--check-config"}, dir_.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("can.decimation"));
  EXPECT_THAT(r.output, HasSubstr("the command line"));
  const RunResult usage = run_gyrogate({"--can-mode", "often"}, dir_.path());
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_THAT(usage.output, HasSubstr("every_sample"));
}

// The bus budget: the default output (every sample of a three-axis gyro at 2 kHz: 4000 rate
// frames a second) is refused on a 500 kbit/s bus and accepted, with a warning, on 1 Mbit/s. The
// interface does not exist here: the kernel has no bit rate, can.bitrate_bps stands in.
TEST_F(GyrogateCli, TheBusBudgetRefusesTheDefaultOn500kAndAcceptsItOn1M) {
  const auto slow = dir_ / "slow.toml";
  write_text(slow, "[serial]\ndevice = \"" + (dir_ / "no-gyro").string() +
                       "\"\n[can]\ninterface = \"gyrogate-none\"\nbitrate_bps = 500000\n"
                       "[modbus]\ntcp_enabled = false\n");
  const RunResult refused = run_gyrogate({"--config", slow.string()}, dir_.path());
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_THAT(refused.output, HasSubstr("CAN bus budget on gyrogate-none: 4012 frames/s"));
  EXPECT_THAT(refused.output, HasSubstr("of 500000 bit/s (can.bitrate_bps); above 90 %: refused"));

  const auto fast = dir_ / "fast.toml";
  write_text(fast, "[serial]\ndevice = \"" + (dir_ / "no-gyro").string() +
                       "\"\n[can]\ninterface = \"gyrogate-none\"\nbitrate_bps = 1000000\n"
                       "[modbus]\ntcp_enabled = false\n");
  Daemon d({"--config", fast.string()}, dir_ / "fast.log");
  ASSERT_TRUE(d.wait_for_log("at most 54.2 % of 1000000 bit/s (can.bitrate_bps); above 50 %"))
      << d.log();
  EXPECT_EQ(d.stop(), 0) << d.log();

  // Forced: started, with the warning.
  const auto forced_cfg = dir_ / "forced.toml";
  write_text(forced_cfg,
             "[serial]\ndevice = \"" + (dir_ / "no-gyro").string() +
                 "\"\n[can]\ninterface = \"gyrogate-none\"\nbitrate_bps = 500000\n"
                 "allow_bus_load_over_90_percent = true\n[modbus]\ntcp_enabled = false\n");
  Daemon forced({"--config", forced_cfg.string()}, dir_ / "forced.log");
  ASSERT_TRUE(forced.wait_for_log("above 90 %, allowed by can.allow_bus_load_over_90_percent"))
      << forced.log();
  EXPECT_EQ(forced.stop(), 0) << forced.log();
}

TEST_F(GyrogateCli, PrintConfigLoadsBackAsTheSameSettings) {
  const RunResult r =
      run_gyrogate({"--print-config", "--baud", "460800", "--can-mode", "sync"}, dir_.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto s = config::load_settings(r.output, "printed");
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(s.value().serial.baud, 460800U);
  EXPECT_EQ(s.value().can.mode, config::CanTxMode::kSync);
}

// Record mode writes every decoded raw sample; SIGTERM processes what was sent and exits 0.
TEST_F(GyrogateCli, RecordModeWritesEveryDecodedSampleAndSigtermExitsCleanly) {
  const auto link = dir_ / "gyro";
  posix::PtyPair pty = open_pty(link);
  const auto model = write_test_model(dir_.path());
  Daemon d({"--device", link.string(), "--model", model.string(), "--can-interface", "vcan9",
            "--no-modbus", "--record", (dir_ / "rec.csv").string(), "--stats-json",
            (dir_ / "stats.json").string()},
           dir_ / "log.txt");
  ASSERT_TRUE(d.wait_for_log("serial device")) << d.log();
  std::vector<protocol::GyroSample> sent;
  const auto bytes = stim_frames(0, 3000, &sent);
  ASSERT_TRUE(pty.write_all(bytes, 10s).ok());
  EXPECT_EQ(d.stop(), 0) << d.log();

  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], 3000);
  EXPECT_EQ(stats["decoder"]["bytes_skipped"], 0);
  EXPECT_EQ(stats["samples"], 3000);
  EXPECT_EQ(stats["recorded_rows"], 3000);
  EXPECT_EQ(stats["model_generation"], 1);
  EXPECT_EQ(stats["rate_frames"], 3000);
  // No CAN here: every frame was dropped and counted, none was lost silently.
  EXPECT_EQ(stats["can_frames_sent"], 0);
  EXPECT_GE(stats["can_frames_dropped"].get<std::uint64_t>(), 3000U);

  std::ifstream in(dir_ / "rec.csv");
  const auto rec = protocol::read_recording(in, "rec.csv");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  ASSERT_EQ(rec.value().size(), 3000U);
  ASSERT_TRUE(rec.value().has_z);  // the STIM300's frame has z: the three-axis header
  protocol::FrameDecoder decoder(protocol::stim300_rate_layout());
  std::vector<protocol::GyroSample> decoded;
  decoder.feed(bytes, [&](const protocol::GyroSample& s) { decoded.push_back(s); });
  for (std::size_t i = 0; i < decoded.size(); ++i) {
    ASSERT_EQ(rec.value().raw_x_dps[i], decoded[i].rate_x_dps) << i;
    ASSERT_EQ(rec.value().raw_y_dps[i], decoded[i].rate_y_dps) << i;
    ASSERT_EQ(rec.value().raw_z_dps[i], decoded[i].rate_z_dps) << i;
  }
  EXPECT_THAT(d.log(), HasSubstr("SIGTERM: shutting down"));
}

// SIGTERM while the gyro goes on sending at 2 kHz: the gateway processes what it has and stops
// (it must not wait for the stream to end, which a gyro's never does), exit 0.
TEST_F(GyrogateCli, SigtermStopsWhileTheGyroKeepsSending) {
  const auto link = dir_ / "gyro";
  posix::PtyPair pty = open_pty(link);
  Daemon d({"--device", link.string(), "--can-interface", "vcan9", "--no-modbus", "--stats-json",
            (dir_ / "stats.json").string()},
           dir_ / "log.txt");
  ASSERT_TRUE(d.wait_for_log("serial device")) << d.log();
  constexpr std::size_t kFrames = 20000;  // 10 s at 2 kHz: far longer than the test needs
  const auto bytes = stim_frames(0, kFrames);
  const std::size_t frame_bytes = bytes.size() / kFrames;
  std::atomic<bool> streaming{true};
  std::atomic<std::size_t> written{0};
  std::thread gyro([&] {
    PacedWriter pace(2000.0);
    for (std::size_t i = 0; i < kFrames && streaming.load(); ++i) {
      if (!pace.write(pty, std::span(bytes).subspan(i * frame_bytes, frame_bytes))) break;
      written.store(i + 1);
    }
  });
  // Stop once the stream is well under way (a bound, not a measure: it never waits that long).
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (written.load() < 400 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(5ms);
  }
  const int code = d.stop();
  const std::size_t written_at_exit = written.load();
  streaming.store(false);
  gyro.join();
  EXPECT_EQ(code, 0) << "still running 20 s after SIGTERM, or failed\n" << d.log();
  EXPECT_LT(written_at_exit, kFrames) << "the gateway stopped only when the stream ended";
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_GE(stats["decoder"]["good_frames"].get<std::uint64_t>(), 400U);
  EXPECT_EQ(stats["decoder"]["bad_checksums"], 0);
}

TEST_F(GyrogateCli, SighupRefusesAGarbageModelKeepsTheOldOneAndLoadsAGoodOne) {
  const auto link = dir_ / "gyro";
  posix::PtyPair pty = open_pty(link);
  const auto model = write_test_model(dir_.path());
  Daemon d({"--device", link.string(), "--model", model.string(), "--can-interface", "vcan9",
            "--no-modbus", "--stats-json", (dir_ / "stats.json").string()},
           dir_ / "log.txt");
  ASSERT_TRUE(d.wait_for_log("model loaded")) << d.log();
  write_text(model, "{\"schema\": 1, \"axes\": [");  // truncated
  d.signal(SIGHUP);
  ASSERT_TRUE(d.wait_for_log("model file refused, previous model kept")) << d.log();
  write_text(model, model::to_json(test_model_file()));
  d.signal(SIGHUP);
  ASSERT_TRUE(d.wait_for_log("(generation 2)")) << d.log();
  EXPECT_EQ(d.stop(), 0) << d.log();
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["model_generation"], 2);
  EXPECT_EQ(stats["model_rejections"], 1);
  EXPECT_EQ(stats["status_bits"].get<int>() & protocol::kCanStatusModelRejected, 0);
}

TEST_F(GyrogateCli, AMissingModelAtStartIsRefusedAndRatesPassThrough) {
  const auto link = dir_ / "gyro";
  posix::PtyPair pty = open_pty(link);
  Daemon d({"--device", link.string(), "--model", (dir_ / "none.json").string(), "--can-interface",
            "vcan9", "--no-modbus", "--stats-json", (dir_ / "stats.json").string()},
           dir_ / "log.txt");
  ASSERT_TRUE(d.wait_for_log("model file refused, rates pass through")) << d.log();
  EXPECT_THAT(d.log(), HasSubstr("none.json"));
  EXPECT_EQ(d.stop(), 0) << d.log();
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_NE(stats["status_bits"].get<int>() & protocol::kCanStatusModelRejected, 0);
}

// Unplug: the pty disappears and comes back under the same link; the daemon reopens it by
// itself and decodes the new stream; the frames missed meanwhile count as lost.
TEST_F(GyrogateCli, ResumesAfterTheDeviceIsUnpluggedAndPluggedBack) {
  const auto link = dir_ / "gyro";
  std::optional<posix::PtyPair> pty = open_pty(link);
  Daemon d({"--device", link.string(), "--can-interface", "vcan9", "--no-modbus", "--stats-json",
            (dir_ / "stats.json").string()},
           dir_ / "log.txt");
  ASSERT_TRUE(d.wait_for_log("serial device")) << d.log();
  ASSERT_TRUE(pty->write_all(stim_frames(0, 100), 10s).ok());
  ASSERT_TRUE(wait_until_read(*pty));
  pty.reset();  // unplug
  ASSERT_TRUE(d.wait_for_log(" lost (")) << d.log();
  pty = open_pty(link);  // plug back
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(pty->write_all(stim_frames(150, 100), 10s).ok());
  while (d.count_in_log("open (") < 2 && std::chrono::steady_clock::now() - t0 < 10s) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(d.count_in_log("open ("), 2U) << d.log();
  EXPECT_EQ(d.stop(), 0) << d.log();
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], 200);
  EXPECT_EQ(stats["decoder"]["lost_frames"], 50);
  EXPECT_EQ(stats["serial_losses"], 1);
  EXPECT_EQ(stats["serial_opens"], 2);
}

}  // namespace
}  // namespace gyrogate::testing
