// The real gyrogate binary as an unprivileged user, the way config/gyrogate.service runs it: uid
// 65534 (nobody), gid dialout, no supplementary group, no capability. The gyro is a pseudo-
// terminal whose slave is root:dialout 0660, as udev makes /dev/ttyUSB0.
// - It decodes every frame (--stats-json, --record in a directory it owns); --realtime-priority
//   without CAP_SYS_NICE or RLIMIT_RTPRIO logs a clear warning and the data path runs on.
// - A device it may not open (root 0600) is named in the log with "permission denied", and is
//   opened once its mode allows it.
// - A Modbus "save" into a configuration file it may not replace is answered with exception 04
//   and leaves the file as it was.
// Needs root (to create the user's view: chown, setuid); CI runs as root. Without root the test is
// skipped, saying so.
#include <grp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>

#include "config/settings_file.hpp"
#include "protocol/frame_presets.hpp"
#include "tests/gateway/daemon_process.hpp"
#include "tests/gateway/modbus_test_client.hpp"

namespace gyrogate::testing {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

constexpr uid_t kNobodyUid = 65534;

std::vector<std::uint8_t> stim_frames(std::uint32_t n) {
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t i = 0; i < n; ++i) {
    protocol::GyroSample s;
    s.rate_x_dps = 3.0 + 0.001 * i;
    s.rate_y_dps = -2.0;
    s.counter = i;
    (void)encoder.append(s, bytes);
  }
  return bytes;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

class Unprivileged : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) {
      GTEST_SKIP() << "needs root: the test makes a pty root:dialout 0660 and starts gyrogate as "
                      "uid 65534 with gid dialout (setuid); run it as root (CI does)";
    }
    const group* dialout = ::getgrnam("dialout");
    ASSERT_NE(dialout, nullptr) << "no group dialout on this machine";
    dialout_gid_ = dialout->gr_gid;
    // The scratch directory is root's and 0700: let the user in (read only), and give it a
    // directory of its own for its output.
    ASSERT_EQ(::chmod(dir_.path().c_str(), 0755), 0);
    out_ = dir_ / "out";
    std::filesystem::create_directory(out_);
    ASSERT_EQ(::chown(out_.c_str(), kNobodyUid, dialout_gid_), 0);
    model_ = write_test_model(dir_.path());
    ASSERT_EQ(::chmod(model_.c_str(), 0644), 0);
  }

  // A pty linked at dir/name whose slave is root:dialout with `mode`.
  posix::PtyPair gyro_pty(const std::string& name, mode_t mode) {
    auto p = posix::PtyPair::open({(dir_ / name).string()});
    if (!p.ok()) throw std::runtime_error(p.error().message());
    posix::PtyPair pty = std::move(p).value();
    EXPECT_EQ(::chown(pty.slave_path().c_str(), 0, dialout_gid_), 0) << std::strerror(errno);
    EXPECT_EQ(::chmod(pty.slave_path().c_str(), mode), 0) << std::strerror(errno);
    return pty;
  }

  ScratchDir dir_;
  gid_t dialout_gid_ = 0;
  std::filesystem::path out_, model_;
};

TEST_F(Unprivileged, DecodesEveryFrameFromADialoutDevice) {
  posix::PtyPair pty = gyro_pty("gyro", 0660);
  struct stat st {};
  ASSERT_EQ(::stat(pty.slave_path().c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, 0U);
  EXPECT_EQ(st.st_gid, dialout_gid_);
  EXPECT_EQ(st.st_mode & 07777, 0660U);

  Daemon d({"--device", (dir_ / "gyro").string(), "--model", model_.string(), "--can-interface",
            "vcan9", "--no-modbus", "--realtime-priority", "10", "--record",
            (out_ / "rec.csv").string(), "--stats-json", (out_ / "stats.json").string()},
           dir_ / "log.txt", RunAs{kNobodyUid, dialout_gid_});
  ASSERT_TRUE(d.wait_for_log("serial device")) << d.log();
  // No CAP_SYS_NICE, RLIMIT_RTPRIO 0: SCHED_FIFO is refused; the daemon says so and what it
  // needs, and runs on with the normal policy.
  ASSERT_TRUE(d.wait_for_log("SCHED_FIFO refused")) << d.log();
  EXPECT_THAT(d.log(), HasSubstr("--realtime-priority 10: SCHED_FIFO refused (Operation not "
                                 "permitted); running with the normal policy. It needs "
                                 "CAP_SYS_NICE or RLIMIT_RTPRIO >= 10"));
  EXPECT_THAT(d.log(), HasSubstr("serial device " + (dir_ / "gyro").string() + " open"));

  const std::vector<std::uint8_t> bytes = stim_frames(2000);
  ASSERT_TRUE(pty.write_all(bytes, 10s).ok());
  ASSERT_TRUE(wait_until_read(pty));
  EXPECT_EQ(d.stop(), 0) << d.log();

  const nlohmann::json stats = read_json(out_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], 2000);
  EXPECT_EQ(stats["decoder"]["bytes_skipped"], 0);
  EXPECT_EQ(stats["samples"], 2000);
  EXPECT_EQ(stats["recorded_rows"], 2000);
  EXPECT_EQ(stats["model_generation"], 1);
  // The files are the user's.
  struct stat rec {};
  ASSERT_EQ(::stat((out_ / "rec.csv").c_str(), &rec), 0);
  EXPECT_EQ(rec.st_uid, kNobodyUid);
  EXPECT_EQ(rec.st_gid, dialout_gid_);
  const std::string csv = read_text(out_ / "rec.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2001);  // header + one row per frame
}

TEST_F(Unprivileged, ADeviceItMayNotOpenIsNamedWithPermissionDeniedUntilItMay) {
  posix::PtyPair pty = gyro_pty("gyro", 0600);  // root only
  const std::string device = (dir_ / "gyro").string();
  Daemon d({"--device", device, "--can-interface", "vcan9", "--no-modbus", "--stats-json",
            (out_ / "stats.json").string()},
           dir_ / "log.txt", RunAs{kNobodyUid, dialout_gid_});
  // The serial thread's message (the CAN warning about vcan9 comes from the other thread).
  ASSERT_TRUE(d.wait_for_log("needs read and write access")) << d.log();
  const std::string log = d.log();
  EXPECT_THAT(log, HasSubstr("serial port '" + device + "'"));
  EXPECT_THAT(lower(log), HasSubstr("permission denied"));
  EXPECT_THAT(log, HasSubstr("Permission denied (EACCES)"));
  EXPECT_THAT(log, HasSubstr("needs read and write access"));
  EXPECT_TRUE(d.running()) << "a device it may not open yet is retried, not fatal\n" << log;

  // The mode udev would give it: opened at the next attempt, frames decoded.
  ASSERT_EQ(::chmod(pty.slave_path().c_str(), 0660), 0);
  ASSERT_TRUE(d.wait_for_log("serial device " + device + " open")) << d.log();
  ASSERT_TRUE(pty.write_all(stim_frames(100), 10s).ok());
  ASSERT_TRUE(wait_until_read(pty));
  EXPECT_EQ(d.stop(), 0) << d.log();
  EXPECT_EQ(read_json(out_ / "stats.json")["decoder"]["good_frames"], 100);
}

TEST_F(Unprivileged, SaveIntoAFileItMayNotReplaceIsException04AndChangesNothing) {
  posix::PtyPair pty = gyro_pty("gyro", 0660);
  const std::uint16_t port = free_tcp_port();
  ASSERT_GT(port, 1024);
  // root's file in root's directory (0755, 0644): readable by the user, not replaceable.
  const auto config = dir_ / "gyrogate.toml";
  const std::string text =
      "[serial]\ndevice = \"" + (dir_ / "gyro").string() +
      "\"\n[can]\ninterface = \"vcan9\"\n[modbus]\ntcp_port = " + std::to_string(port) + "\n";
  write_text(config, text);
  ASSERT_EQ(::chmod(config.c_str(), 0644), 0);
  Daemon d({"--config", config.string()}, dir_ / "log.txt", RunAs{kNobodyUid, dialout_gid_});
  ASSERT_TRUE(d.wait_for_log("Modbus TCP server listening")) << d.log();
  ASSERT_TRUE(d.wait_for_log("serial device")) << d.log();

  ModbusClient c = tcp_client(port);
  write_ok(c.get(), holding_address("unlock"), {0xC0DE});
  // "save" (command 1) with compensation 1, can_mode 0 and decimation 7 in one request: refused
  // with 04 SERVER DEVICE FAILURE, all of it (the decimation stays 10).
  ASSERT_EQ(holding_address("command"), 1);
  ASSERT_EQ(holding_address("decimation"), 4);
  EXPECT_EQ(write_error(c.get(), holding_address("command"), {1, 1, 0, 7}), EMBXSFAIL);
  EXPECT_EQ(read_holding(c.get(), holding_address("decimation"), 1),
            std::vector<std::uint16_t>{10});
  EXPECT_EQ(read_text(config), text);
  // Nothing left behind in the directory (no temporary file: it could not even be created).
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 5U);  // gyro, out, model.json, gyrogate.toml, log.txt
  EXPECT_TRUE(d.wait_for_log("saving the configuration failed, nothing changed")) << d.log();
  EXPECT_THAT(lower(d.log()), HasSubstr("permission denied"));
  EXPECT_EQ(d.stop(), 0) << d.log();
  EXPECT_EQ(read_text(config), text);
}

}  // namespace
}  // namespace gyrogate::testing
