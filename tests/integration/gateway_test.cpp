// End to end on SocketCAN: simulated gyro frames -> pseudo-terminal -> the real gyrogate binary
// -> vcan0 -> a reader socket of this test. Runs inside the User-Mode Linux guest that
// tests/integration/uml/run-in-uml.sh boots (ctest entry integration_gateway_vcan).
//
// Every rate frame is compared bit for bit with what it must carry: the model's output for its
// sample (computed here with the same model file and model::AxisCompensator), quantised by the
// frame's encoder, with a continuous counter. Timing enters only where the issue demands a
// behaviour in time (output back within 1 s of a re-plug); the gyro is paced at 2 kHz.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <numbers>
#include <random>
#include <set>
#include <thread>

#include "gateway/can_frame_bytes.hpp"
#include "gateway/can_socket.hpp"
#include "model/axis_compensator.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/canopen_nmt.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_presets.hpp"
#include "tests/gateway/daemon_process.hpp"
#include "tests/gateway/modbus_test_client.hpp"

namespace gyrogate::testing {
namespace {

using namespace std::chrono_literals;
using protocol::CanFrameBytes;
using protocol::GyroSample;

constexpr double kRateHz = 2000.0;
const protocol::CanLayout kCan = protocol::default_can_layout();
constexpr std::uint8_t kOn = protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn;

// Collects the frames of the given ids from vcan0 in a thread of its own, with the time each
// arrived (steady clock of this process).
class CanReader {
 public:
  explicit CanReader(std::vector<canid_t> ids, const std::string& ifname = "vcan0") {
    gateway::CanSocketOptions o;
    std::vector<gateway::CanFilter> filters;
    for (canid_t id : ids) filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    o.filters = filters;
    o.report_drops = true;
    // Room for every frame of a test (the default holds about 280): after a re-plug the gateway
    // sends the frames the pty kept meanwhile in one burst, while this thread may be descheduled
    // on the guest's one CPU; a reader that dropped them would fail the test, not the gateway.
    o.receive_buffer_bytes = 32 << 20;
    auto s = gateway::CanSocket::open(ifname, o);
    if (!s.ok()) throw std::runtime_error(s.error().message() + " (run inside run-in-uml.sh)");
    socket_.emplace(std::move(s).value());
    thread_ = std::thread([this] { loop(); });
  }
  ~CanReader() {
    stop_ = true;
    thread_.join();
  }
  struct Received {
    CanFrameBytes frame;
    std::chrono::steady_clock::time_point at;
  };
  std::vector<Received> frames() {
    std::lock_guard lock(mutex_);
    return frames_;
  }
  std::size_t count(std::uint32_t id) {
    std::lock_guard lock(mutex_);
    std::size_t n = 0;
    for (const auto& r : frames_) n += r.frame.id == id;
    return n;
  }
  // Waits until `n` frames of `id` arrived or `limit` passed.
  bool wait_for(std::uint32_t id, std::size_t n, std::chrono::milliseconds limit = 30s) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (count(id) < n) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(2ms);
    }
    return true;
  }
  std::uint32_t reader_drops() const { return drops_; }

 private:
  void loop() {
    while (!stop_) {
      pollfd p{socket_->fd(), POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      for (;;) {
        can_frame f{};
        const auto r = socket_->receive(f);
        if (!r.ok()) break;
        if (r.dropped_frames_total) drops_ = *r.dropped_frames_total;
        std::lock_guard lock(mutex_);
        frames_.push_back({gateway::from_can_frame(f), std::chrono::steady_clock::now()});
      }
    }
  }
  std::optional<gateway::CanSocket> socket_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint32_t> drops_{0};
  std::mutex mutex_;
  std::vector<Received> frames_;
};

// In mode sync the gateway answers a SYNC only once it has a sample: SYNCs until the first frame
// set comes back, then a pause for any late answer. Returns the SYNCs sent and, in `first`, the
// number of frames `reader` holds after them (the frames of the test proper follow).
struct SyncProbe {
  std::size_t syncs = 0;
  std::size_t first = 0;
  std::size_t rate_frames = 0;  // rate frames among those
};
SyncProbe sync_until_answered(gateway::CanSocket& sender, CanReader& reader,
                              std::uint32_t rate_id) {
  using namespace std::chrono_literals;
  SyncProbe p;
  do {
    can_frame sync{};
    sync.can_id = protocol::kCanSyncId;
    sync.len = 0;
    if (!sender.send(sync).ok()) break;
    ++p.syncs;
  } while (!reader.wait_for(rate_id, 1, 1s) && p.syncs < 30);
  std::this_thread::sleep_for(300ms);
  p.first = reader.frames().size();
  p.rate_frames = reader.count(rate_id);
  return p;
}

std::vector<CanFrameBytes> of_id(const std::vector<CanReader::Received>& all, std::uint32_t id) {
  std::vector<CanFrameBytes> out;
  for (const auto& r : all) {
    if (r.frame.id == id) out.push_back(r.frame);
  }
  return out;
}

GyroSample gyro_sample(std::uint32_t i) {
  GyroSample s;
  const double t = i / kRateHz;
  s.rate_x_dps = 30.0 * std::sin(2.0 * std::numbers::pi * 0.5 * t);
  s.rate_y_dps = -20.0 + 8.0 * t;
  s.rate_z_dps = 12.0 * std::cos(2.0 * std::numbers::pi * 0.3 * t);
  s.counter = i;
  return s;
}

// The rate and z frames gyrogate must send for `stream` with the three-axis test model.
struct FrameSets {
  std::vector<CanFrameBytes> rate, rate_z;
};
FrameSets expected_frame_sets_xyz(const std::vector<std::uint8_t>& stream) {
  auto file = std::make_shared<model::AxisModelFile>(test_model_file_xyz());
  std::array<model::AxisCompensator, 3> c;
  for (std::size_t a = 0; a < 3; ++a) {
    c[a] =
        model::AxisCompensator(std::shared_ptr<const model::ElmModel>(file, &*file->axes[a].elm));
  }
  protocol::FrameDecoder decoder(protocol::stim300_rate_layout());
  FrameSets out;
  std::uint8_t counter = 0;
  GyroSample s;
  std::span<const std::uint8_t> rest(stream);
  while (!rest.empty()) {
    const auto r = decoder.feed(rest, std::span<GyroSample>(&s, 1));
    rest = rest.subspan(r.bytes_consumed);
    if (r.samples == 0) continue;
    const double x = c[0].correct(s.rate_x_dps), y = c[1].correct(s.rate_y_dps);
    const double z = c[2].correct(s.rate_z_dps);
    out.rate.push_back(protocol::encode_rate_frame(kCan, x, y, counter, kOn));
    out.rate_z.push_back(protocol::encode_rate_z_frame(kCan, z, s.rate_z_dps, counter, kOn));
    ++counter;
  }
  return out;
}

// The rate frames gyrogate must send for the bytes `stream` (decoded here as it decodes them).
std::vector<CanFrameBytes> expected_rate_frames(const std::vector<std::uint8_t>& stream,
                                                std::uint8_t first_counter = 0) {
  auto file = std::make_shared<model::AxisModelFile>(test_model_file());
  model::AxisCompensator cx(std::shared_ptr<const model::ElmModel>(file, &*file->axes[0].elm));
  model::AxisCompensator cy(std::shared_ptr<const model::ElmModel>(file, &*file->axes[1].elm));
  protocol::FrameDecoder decoder(protocol::stim300_rate_layout());
  std::vector<CanFrameBytes> out;
  std::uint64_t errors_before = 0;
  std::uint8_t counter = first_counter;
  GyroSample s;
  std::span<const std::uint8_t> rest(stream);
  while (!rest.empty()) {
    const auto r = decoder.feed(rest, std::span<GyroSample>(&s, 1));
    rest = rest.subspan(r.bytes_consumed);
    if (r.samples == 0) continue;
    const auto& c = decoder.counters();
    const std::uint64_t errors = c.lost_frames + c.damaged_frames();
    std::uint8_t status = kOn;
    if (errors != errors_before) status |= protocol::kCanStatusAfterGap;
    errors_before = errors;
    out.push_back(protocol::encode_rate_frame(kCan, cx.correct(s.rate_x_dps),
                                              cy.correct(s.rate_y_dps), counter++, status));
  }
  return out;
}

class GatewayOnVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = write_test_model(dir_.path());
    link_ = dir_ / "gyro";
    auto p = posix::PtyPair::open({link_.string()});
    ASSERT_TRUE(p.ok()) << p.error().message();
    pty_.emplace(std::move(p).value());
  }
  std::unique_ptr<Daemon> start(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {
        "--device",        link_.string(), "--model",      model_.string(),
        "--can-interface", "vcan0",        "--stats-json", (dir_ / "stats.json").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    auto d = std::make_unique<Daemon>(args, dir_ / "log.txt");
    EXPECT_TRUE(d->wait_for_log("serial device")) << d->log();
    EXPECT_TRUE(d->wait_for_log("CAN interface vcan0 open")) << d->log();
    return d;
  }
  // Writes the frames of `stream` (frame_bytes each) at 2 kHz.
  void stream_paced(const std::vector<std::uint8_t>& stream, std::size_t frame_bytes) {
    PacedWriter w(kRateHz);
    for (std::size_t i = 0; i < stream.size(); i += frame_bytes) {
      const std::size_t n = std::min(frame_bytes, stream.size() - i);
      ASSERT_TRUE(w.write(*pty_, std::span(stream).subspan(i, n)));
    }
  }

  ScratchDir dir_;
  std::filesystem::path model_, link_;
  std::optional<posix::PtyPair> pty_;
};

std::vector<std::uint8_t> encode(std::uint32_t first, std::uint32_t n) {
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t i = first; i < first + n; ++i) (void)encoder.append(gyro_sample(i), bytes);
  return bytes;
}

// Three axes: every rate frame and every z frame bit-identical to the three-axis model's output
// computed here, both with the same continuous counter, each z frame right after its rate frame.
TEST_F(GatewayOnVcan, TenThousandFramesAt2kHzGiveTenThousandExactFrameSetsOfThreeAxes) {
  CanReader reader({kCan.rate.id, kCan.rate_z.id, kCan.error.id});
  model_ = write_test_model_xyz(dir_.path());
  auto d = start();
  const auto stream = encode(0, 10'000);
  stream_paced(stream, 18);
  ASSERT_TRUE(reader.wait_for(kCan.rate_z.id, 10'000))
      << reader.count(kCan.rate.id) << " rate frames, " << reader.count(kCan.rate_z.id)
      << " z frames, reader drops " << reader.reader_drops();
  EXPECT_EQ(d->stop(), 0) << d->log();
  const auto all = reader.frames();
  const auto got = of_id(all, kCan.rate.id);
  const auto got_z = of_id(all, kCan.rate_z.id);
  // A fault the gateway raised meanwhile (on a loaded host: the paced writer held up for more
  // than 200 ms is a gyro timeout) rightly sets the fault bit of the frames while it is active;
  // it comes with its EMCY frame. Only then may a frame differ from the expected one, and only
  // by that bit.
  std::size_t faults_raised = 0;
  for (const CanFrameBytes& e : of_id(all, kCan.error.id)) {
    const auto v = protocol::decode_error_frame(kCan, e);
    ASSERT_TRUE(v);
    if (v->fault_code != protocol::CanFaultCode::kNone) ++faults_raised;
  }
  const FrameSets want = expected_frame_sets_xyz(stream);
  ASSERT_EQ(want.rate.size(), 10'000U);
  ASSERT_EQ(got.size(), want.rate.size());
  ASSERT_EQ(got_z.size(), want.rate_z.size());
  EXPECT_EQ(reader.reader_drops(), 0U);
  const auto with_fault = [](CanFrameBytes f) {
    f.data[7] |= protocol::kCanStatusFault;  // the status byte of both frames
    return f;
  };
  std::size_t fault_marked = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i] != want.rate[i] && faults_raised > 0 && got[i] == with_fault(want.rate[i])) {
      ++fault_marked;
      ASSERT_EQ(got_z[i], with_fault(want.rate_z[i])) << "z frame " << i;
      continue;
    }
    ASSERT_EQ(got[i], want.rate[i])
        << "rate frame " << i << " (" << faults_raised << " faults raised)\n"
        << d->log();
    ASSERT_EQ(got_z[i], want.rate_z[i]) << "z frame " << i;
  }
  if (fault_marked > 0) {
    std::printf("%zu frame sets carried the fault bit of %zu faults the gateway raised\n",
                fault_marked, faults_raised);
  }
  // Order on the bus: rate, z, rate, z, ...
  std::vector<std::uint32_t> order;
  for (const auto& r : all) {
    if (r.frame.id != kCan.error.id) order.push_back(r.frame.id);
  }
  for (std::size_t i = 0; i + 1 < order.size(); i += 2) {
    ASSERT_EQ(order[i], kCan.rate.id) << i;
    ASSERT_EQ(order[i + 1], kCan.rate_z.id) << i;
  }
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], 10'000);
  EXPECT_EQ(stats["can_frames_dropped"], 0);
}

TEST_F(GatewayOnVcan, ByteCorruptionLosesOnlyTheFramesItTouched) {
  CanReader reader({kCan.rate.id});
  auto d = start();
  const std::uint32_t n = 6000;
  auto stream = encode(0, n);
  std::mt19937 rng(4242);
  std::set<std::size_t> touched;
  for (std::size_t i = 0; i < stream.size(); ++i) {
    if (rng() % 1000 == 0) {
      stream[i] ^= static_cast<std::uint8_t>(1 + rng() % 255);
      touched.insert(i / 18);
    }
  }
  ASSERT_GT(touched.size(), 50U);
  stream_paced(stream, 18);
  const auto want = expected_rate_frames(stream);
  ASSERT_EQ(want.size(), n - touched.size());  // the decoder here loses exactly those
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, want.size())) << reader.count(kCan.rate.id);
  EXPECT_EQ(d->stop(), 0) << d->log();
  const auto got = of_id(reader.frames(), kCan.rate.id);
  ASSERT_EQ(got.size(), want.size());
  // The frames are exact except for the fault bit, which the gateway sets while frame errors
  // are recent (kGyroFrameErrors, held for a second): the model here does not track time.
  for (std::size_t i = 0; i < got.size(); ++i) {
    CanFrameBytes g = got[i];
    const bool fault = (g.data[7] & protocol::kCanStatusFault) != 0;
    g.data[7] &= static_cast<std::uint8_t>(~protocol::kCanStatusFault);
    ASSERT_EQ(g, want[i]) << "rate frame " << i;
    if ((want[i].data[7] & protocol::kCanStatusAfterGap) != 0) {
      EXPECT_TRUE(fault) << i;
    }
  }
  // The gateway's counters agree with what was injected.
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], n - touched.size());
  // Lost frames are gaps in the gyro counter between good frames: a touched frame before the
  // first or after the last good one is not "between".
  std::size_t first_good = 0, last_good = n - 1;
  while (touched.count(first_good)) ++first_good;
  while (touched.count(last_good)) --last_good;
  std::size_t between = 0;
  for (std::size_t f : touched) between += f > first_good && f < last_good;
  EXPECT_EQ(stats["decoder"]["lost_frames"], between);
  EXPECT_EQ(stats["decoder"]["bytes_fed"], stream.size());
}

TEST_F(GatewayOnVcan, UnpluggedDeviceResumesOutputWithinOneSecond) {
  CanReader reader({kCan.rate.id});
  auto d = start();
  stream_paced(encode(0, 1000), 18);
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, 1000));
  pty_.reset();  // unplug
  ASSERT_TRUE(d->wait_for_log(" lost (")) << d->log();
  std::this_thread::sleep_for(300ms);
  auto p = posix::PtyPair::open({link_.string()});
  ASSERT_TRUE(p.ok());
  pty_.emplace(std::move(p).value());
  const auto plugged = std::chrono::steady_clock::now();
  stream_paced(encode(1600, 2000), 18);  // 1 s of frames
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, 1001, 10s));
  const auto frames = reader.frames();
  const auto first_after =
      std::find_if(frames.begin(), frames.end(), [&](const auto& r) { return r.at > plugged; });
  ASSERT_NE(first_after, frames.end());
  const auto delay = first_after->at - plugged;
  EXPECT_LT(delay, 1s) << std::chrono::duration<double>(delay).count() << " s";
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, 3000))
      << reader.count(kCan.rate.id) << " rate frames, reader drops " << reader.reader_drops()
      << "\n"
      << d->log();
  EXPECT_EQ(d->stop(), 0) << d->log();
  const auto got = of_id(reader.frames(), kCan.rate.id);
  // The CAN counter runs on across the unplug; the first frame after it says "after gap".
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto v = protocol::decode_rate_frame(kCan, got[i]);
    ASSERT_TRUE(v);
    ASSERT_EQ(v->counter, static_cast<std::uint8_t>(i)) << i;
    EXPECT_EQ((v->status & protocol::kCanStatusAfterGap) != 0, i == 1000) << i;
  }
  const auto stats = read_json(dir_ / "stats.json");
  // Frames 1000..1599 never came; the STIM300 counter is 8 bits wide, so the gap the gateway
  // can see is (1600 - 999) mod 256 - 1 frames.
  EXPECT_EQ(stats["decoder"]["lost_frames"], (1600 - 999) % 256 - 1);
  EXPECT_EQ(stats["serial_opens"], 2);
}

TEST_F(GatewayOnVcan, SyncModeAnswersEachSyncWithExactlyOneFrameSet) {
  CanReader reader({kCan.rate.id, kCan.aux.id, protocol::kCanSyncId});
  auto d = start({"--can-mode", "sync"});
  auto sender = gateway::CanSocket::open("vcan0");
  ASSERT_TRUE(sender.ok());
  std::atomic<bool> done{false};
  std::thread gyro([&] {
    stream_paced(encode(0, 4000), 18);
    done = true;
  });
  // SYNC at 100 Hz while the gyro runs at 2 kHz, once the gateway has a sample (a loaded box
  // may take longer than the gyro's first frame period to produce it).
  const SyncProbe probe = sync_until_answered(sender.value(), reader, kCan.rate.id);
  ASSERT_GE(probe.rate_frames, 1U) << d->log();
  const std::size_t syncs = 150;
  for (std::size_t i = 0; i < syncs; ++i) {
    can_frame sync{};
    sync.can_id = protocol::kCanSyncId;
    sync.len = 0;
    ASSERT_TRUE(sender.value().send(sync).ok());
    ASSERT_TRUE(reader.wait_for(kCan.rate.id, probe.rate_frames + i + 1, 5s))
        << "no rate frame for SYNC " << i;
    ASSERT_TRUE(reader.wait_for(kCan.aux.id, probe.rate_frames + i + 1, 5s))
        << "no aux frame for SYNC " << i;
    std::this_thread::sleep_for(10ms);  // a later extra answer would show up in the count
  }
  gyro.join();
  EXPECT_EQ(d->stop(), 0) << d->log();
  // On the bus after the probe: SYNC, rate, aux, SYNC, rate, aux, ... and nothing else, the
  // rate frames numbered on from the probe's.
  const auto all = reader.frames();
  ASSERT_EQ(all.size(), probe.first + 3U * syncs);
  for (std::size_t i = 0; i < 3U * syncs; ++i) {
    const std::uint32_t want = i % 3 == 0   ? protocol::kCanSyncId
                               : i % 3 == 1 ? kCan.rate.id
                                            : kCan.aux.id;
    const CanFrameBytes& f = all[probe.first + i].frame;
    ASSERT_EQ(f.id, want) << "frame " << i;
    if (want == kCan.rate.id) {
      EXPECT_EQ(protocol::decode_rate_frame(kCan, f)->counter,
                static_cast<std::uint8_t>(probe.rate_frames + i / 3));
    }
  }
  EXPECT_EQ(read_json(dir_ / "stats.json")["sync_frames"], probe.syncs + syncs);
}

TEST_F(GatewayOnVcan, AFullQueueOrADownInterfaceDropsAndCountsWithoutStallingTheSerialPath) {
  // vcan1 with a tbf qdisc that lets about 40 frames/s through: the gateway's 2 kHz output
  // overflows it (ENOBUFS). Then the interface goes down and up again.
  ASSERT_EQ(std::system("tc qdisc add dev vcan1 root tbf rate 8kbit burst 200 limit 200"), 0);
  CanReader reader({kCan.rate.id}, "vcan1");
  std::vector<std::string> args = {
      "--device",        link_.string(), "--model",      model_.string(),
      "--can-interface", "vcan1",        "--stats-json", (dir_ / "stats.json").string()};
  Daemon d(args, dir_ / "log.txt");
  ASSERT_TRUE(d.wait_for_log("CAN interface vcan1 open")) << d.log();
  ASSERT_TRUE(d.wait_for_log("serial device")) << d.log();
  const auto first = encode(0, 2000);
  stream_paced(first, 18);
  ASSERT_EQ(std::system("ip link set vcan1 down"), 0);
  const auto second = encode(2000, 1000);
  stream_paced(second, 18);
  ASSERT_EQ(std::system("ip link set vcan1 up"), 0);
  ASSERT_EQ(std::system("tc qdisc del dev vcan1 root"), 0);
  const auto third = encode(3000, 1000);
  stream_paced(third, 18);
  ASSERT_TRUE(wait_until_read(*pty_));
  EXPECT_EQ(d.stop(), 0) << d.log();
  const auto stats = read_json(dir_ / "stats.json");
  // Every gyro frame was decoded and compensated: the serial path never waited for CAN.
  EXPECT_EQ(stats["decoder"]["good_frames"], 4000);
  EXPECT_EQ(stats["decoder"]["lost_frames"], 0);
  EXPECT_EQ(stats["rate_frames"], 4000);
  const auto dropped = stats["can_frames_dropped"].get<std::uint64_t>();
  const auto sent = stats["can_frames_sent"].get<std::uint64_t>();
  EXPECT_GT(dropped, 1000U);  // the queue overflowed and the interface was down
  EXPECT_GT(sent, 1000U);
  // The drops on the full queue are counted apart and logged (rate-limited).
  const auto queue_full = stats["can_queue_full_drops"].get<std::uint64_t>();
  EXPECT_GT(queue_full, 0U);
  EXPECT_LE(queue_full, dropped);
  EXPECT_THAT(d.log(), ::testing::HasSubstr("CAN transmit queue of vcan1 full: "));
  // A vcan has no bit rate: the budget is logged, not judged.
  EXPECT_THAT(d.log(), ::testing::HasSubstr("CAN bus budget on vcan1: 4012 frames/s"));
  EXPECT_THAT(d.log(), ::testing::HasSubstr("the bit rate is unknown"));
  // Output resumed when the bus was back: the last rate frame (gyro frame 3999) arrived.
  const auto end = std::chrono::steady_clock::now() + 5s;
  std::vector<CanFrameBytes> got;
  do {
    std::this_thread::sleep_for(10ms);
    got = of_id(reader.frames(), kCan.rate.id);
  } while ((got.empty() || protocol::decode_rate_frame(kCan, got.back())->counter !=
                               static_cast<std::uint8_t>(3999)) &&
           std::chrono::steady_clock::now() < end);
  ASSERT_GE(got.size(), 1000U);
  const auto last = protocol::decode_rate_frame(kCan, got.back());
  ASSERT_TRUE(last);
  EXPECT_EQ(last->counter, static_cast<std::uint8_t>(3999));
  EXPECT_THAT(d.log(), ::testing::HasSubstr("CAN interface vcan1 is down"));
  EXPECT_THAT(d.log(), ::testing::HasSubstr("CAN output on vcan1 resumed"));
}

// Issue 17: the CAN interface going down after it was open is a fault at once, seen by a
// Modbus supervisor (fault_code 0x8140, status bits 4 "fault" and 10 "CAN down") while no CAN
// frame can go out; its EMCY goes out when the interface is back, followed by its clearing.
TEST_F(GatewayOnVcan, AnInterfaceGoingDownIsAFaultAtOnceAndItsEmcyFollowsWhenItIsBack) {
  CanReader reader({kCan.rate.id, kCan.error.id}, "vcan1");
  const std::uint16_t port = free_tcp_port();
  std::vector<std::string> args = {"--device",      link_.string(),      "--model",
                                   model_.string(), "--can-interface",   "vcan1",
                                   "--modbus-port", std::to_string(port)};
  Daemon d(args, dir_ / "log.txt");
  ASSERT_TRUE(d.wait_for_log("CAN interface vcan1 open")) << d.log();
  ASSERT_TRUE(d.wait_for_log("Modbus TCP")) << d.log();
  ModbusClient client = tcp_client(port);
  std::uint32_t next = 0;
  const auto feed = [&](std::uint32_t n) {
    stream_paced(encode(next, n), 18);
    next += n;
  };
  feed(400);
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, 400)) << d.log();
  constexpr std::uint16_t kFaultBit = 1U << 4, kCanDownBit = 1U << 10;
  EXPECT_EQ(read_input(client.get(), 1, 1)[0] & (kFaultBit | kCanDownBit), 0);

  ASSERT_EQ(std::system("ip link set vcan1 down"), 0);
  bool raised = false;
  std::vector<std::uint16_t> r;
  for (int i = 0; i < 600 && !raised; ++i) {  // up to 600 x 100 frames (30 s at 2 kHz)
    feed(100);
    r = read_input(client.get(), 1, 2);
    raised = (r[0] & kFaultBit) != 0 && (r[0] & kCanDownBit) != 0 && r[1] == 0x8140;
  }
  EXPECT_TRUE(raised) << "status " << r[0] << " fault_code " << r[1] << "\n" << d.log();

  ASSERT_EQ(std::system("ip link set vcan1 up"), 0);
  // Back: the EMCY of 0x8140 arrives, and the fault clears (status bit 10 first; bit 4 once the
  // drop event of the down time has passed its one-second hold).
  bool emcy_seen = false, cleared = false;
  for (int i = 0; i < 600 && !(emcy_seen && cleared); ++i) {
    feed(100);
    for (const CanFrameBytes& f : of_id(reader.frames(), kCan.error.id)) {
      const auto v = protocol::decode_error_frame(kCan, f);
      ASSERT_TRUE(v);
      if (v->fault_code == protocol::CanFaultCode::kCanRecoveredBusOff) emcy_seen = true;
    }
    r = read_input(client.get(), 1, 2);
    cleared = (r[0] & kCanDownBit) == 0 && r[1] != 0x8140;
  }
  EXPECT_TRUE(emcy_seen) << d.log();
  EXPECT_TRUE(cleared) << "status " << r[0] << " fault_code " << r[1] << "\n" << d.log();
  EXPECT_THAT(d.log(), ::testing::HasSubstr("CAN interface vcan1 is down"));
  EXPECT_THAT(d.log(), ::testing::HasSubstr("CAN output on vcan1 resumed"));
  EXPECT_EQ(d.stop(), 0) << d.log();
}

// Issue 17, CiA 301: a stopped node sends no EMCY. A fault that appears while stopped (a model
// reload refused: 0x6300, caused here at a known moment) is on Modbus at once; its EMCY goes
// out after NMT "start". The gyro streams all along; EMCY frames are told apart by their code.
TEST_F(GatewayOnVcan, AStoppedNodeHoldsItsEmcyUntilItIsStarted) {
  CanReader reader({kCan.rate.id, kCan.error.id});
  const std::uint16_t port = free_tcp_port();
  auto d = start({"--modbus-port", std::to_string(port)});
  ModbusClient client = tcp_client(port);
  std::atomic<bool> streaming{true};
  std::thread gyro([&] {
    const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
    PacedWriter w(kRateHz);
    for (std::uint32_t i = 0; streaming; ++i) {
      std::vector<std::uint8_t> bytes;
      (void)encoder.append(gyro_sample(i), bytes);
      if (!w.write(*pty_, bytes)) return;
    }
  });
  struct StopOnExit {
    std::atomic<bool>& streaming;
    std::thread& gyro;
    ~StopOnExit() {
      streaming = false;
      gyro.join();
    }
  } guard{streaming, gyro};
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, 400)) << d->log();
  const auto rejected_emcy = [&] {
    std::size_t n = 0;
    for (const CanFrameBytes& f : of_id(reader.frames(), kCan.error.id)) {
      const auto v = protocol::decode_error_frame(kCan, f);
      n += v && v->fault_code == protocol::CanFaultCode::kModelRejected ? 1 : 0;
    }
    return n;
  };

  gateway::CanSocketOptions o;
  auto master = gateway::CanSocket::open("vcan0", o);
  ASSERT_TRUE(master.ok()) << master.error().message();
  const auto nmt = [&](std::uint8_t command) {
    can_frame f{};
    f.can_id = 0x000;
    f.len = 2;
    f.data[0] = command;
    f.data[1] = 1;  // node 1
    ASSERT_TRUE(master.value().send(f).ok());
  };
  nmt(0x02);  // stop
  ASSERT_TRUE(d->wait_for_log("CANopen NMT: state 4")) << d->log();
  // A model reload that is refused, while stopped.
  {
    std::ofstream garbage(model_, std::ios::trunc);
    garbage << "{ not a model";
  }
  d->signal(SIGHUP);
  bool raised = false;
  for (int i = 0; i < 2000 && !raised; ++i) {
    raised = read_input(client.get(), 2, 1)[0] ==
             static_cast<std::uint16_t>(protocol::CanFaultCode::kModelRejected);
    if (!raised) std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(raised) << d->log();
  std::this_thread::sleep_for(1s);  // what the gateway would have sent has arrived by now
  EXPECT_EQ(rejected_emcy(), 0U) << "an EMCY while stopped";

  nmt(0x01);  // start
  bool sent = false;
  for (int i = 0; i < 2000 && !sent; ++i) {
    sent = rejected_emcy() == 1;
    if (!sent) std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(sent) << d->log();
  EXPECT_EQ(d->stop(), 0) << d->log();
}

// Issue 24: NMT on time, under the shipped unit's priorities (serial thread SCHED_FIFO 50, which
// obeys NMT itself; the control thread 49). Behaviour, not durations: the frames the gyro sent
// before the stop are all published, none of those it sent after the stop was obeyed (the log
// line comes after the serial thread obeyed it), and publishing resumes with the first frame after
// NMT start.
TEST_F(GatewayOnVcan, AfterAnNmtStopNoRateFrameCarriesALaterSample) {
  auto d = start({"--realtime-priority", "50"});
  ASSERT_TRUE(
      d->wait_for_log("control thread (SDO, heartbeat, NMT bookkeeping, timers) runs with "
                      "SCHED_FIFO priority 49"))
      << d->log();
  gateway::CanSocketOptions o;
  auto master = gateway::CanSocket::open("vcan0", o);
  ASSERT_TRUE(master.ok()) << master.error().message();
  const auto nmt = [&](std::uint8_t command) {
    can_frame f{};
    f.can_id = 0x000;
    f.len = 2;
    f.data[0] = command;
    f.data[1] = 0;  // every node
    ASSERT_TRUE(master.value().send(f).ok());
  };
  stream_paced(encode(0, 400), 18);
  ASSERT_TRUE(wait_until_read(*pty_));
  nmt(0x02);  // stop
  ASSERT_TRUE(d->wait_for_log("CANopen NMT: state 4")) << d->log();
  stream_paced(encode(400, 400), 18);
  ASSERT_TRUE(wait_until_read(*pty_));
  nmt(0x01);  // start
  ASSERT_TRUE(d->wait_for_log("CANopen NMT: state 5")) << d->log();
  stream_paced(encode(800, 400), 18);
  ASSERT_TRUE(wait_until_read(*pty_));
  EXPECT_EQ(d->stop(), 0) << d->log();
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], 1200);
  EXPECT_EQ(stats["decoder"]["lost_frames"], 0);
  // 400 before the stop and 400 after the start; none of the 400 while stopped.
  EXPECT_EQ(stats["rate_frames"], 800);
}

// Holds the gateway's control thread up: the model file becomes a FIFO, and SIGHUP's reload
// blocks in open() until release() (or the destructor) writes the model into it.
class HeldControlThread {
 public:
  HeldControlThread(std::filesystem::path model, Daemon& d) : model_(std::move(model)) {
    text_ = read_text(model_);
    std::filesystem::remove(model_);
    if (::mkfifo(model_.c_str(), 0600) != 0) throw std::runtime_error("mkfifo failed");
    d.signal(SIGHUP);
    if (!d.wait_for_log("SIGHUP: reloading the model file")) {
      throw std::runtime_error("no reload: " + d.log());
    }
  }
  HeldControlThread(const HeldControlThread&) = delete;
  HeldControlThread& operator=(const HeldControlThread&) = delete;
  ~HeldControlThread() { release(); }
  void release() {
    if (released_) return;
    released_ = true;
    const int fd = ::open(model_.c_str(), O_WRONLY | O_CLOEXEC);  // the reader is waiting
    if (fd < 0) return;
    (void)!::write(fd, text_.data(), text_.size());
    ::close(fd);
  }

 private:
  std::filesystem::path model_;
  std::string text_;
  bool released_ = false;
};

// Issue 24, the serial thread obeys NMT by itself: while the control thread (the CanopenNode's
// thread) is held up in a model reload, an NMT stop stops the rate frames at once and a start
// resumes them; the control thread takes both commands for its state when it is free again.
TEST_F(GatewayOnVcan, NmtIsObeyedWhileTheControlThreadIsHeldUp) {
  CanReader reader({kCan.rate.id, protocol::kCanNmtCommandId});
  auto d = start();
  gateway::CanSocketOptions o;
  auto master = gateway::CanSocket::open("vcan0", o);
  ASSERT_TRUE(master.ok()) << master.error().message();
  std::size_t nmt_sent = 0;
  const auto nmt = [&](std::uint8_t command) {
    can_frame f{};
    f.can_id = 0x000;
    f.len = 2;
    f.data[0] = command;
    f.data[1] = 1;  // node 1
    ASSERT_TRUE(master.value().send(f).ok());
    // Queued on every socket of the bus (the gateway's too) once this reader has it.
    ASSERT_TRUE(reader.wait_for(protocol::kCanNmtCommandId, ++nmt_sent));
  };
  stream_paced(encode(0, 400), 18);
  ASSERT_TRUE(wait_until_read(*pty_));
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, 400)) << d->log();
  HeldControlThread held(model_, *d);
  nmt(0x02);  // stop
  stream_paced(encode(400, 400), 18);
  ASSERT_TRUE(wait_until_read(*pty_));
  nmt(0x01);  // start
  stream_paced(encode(800, 400), 18);
  ASSERT_TRUE(wait_until_read(*pty_));
  ASSERT_TRUE(reader.wait_for(kCan.rate.id, 800)) << d->log();
  // The control thread had not taken the stop: it did not log it.
  EXPECT_THAT(d->log(), ::testing::Not(::testing::HasSubstr("CANopen NMT: state 4")));
  held.release();
  ASSERT_TRUE(d->wait_for_log("CANopen NMT: state 5")) << d->log();
  EXPECT_THAT(d->log(), ::testing::HasSubstr("CANopen NMT: state 4"));
  EXPECT_EQ(d->stop(), 0) << d->log();
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], 1200);
  // 400 before the stop and 400 after the start; none of the 400 while stopped.
  EXPECT_EQ(stats["rate_frames"], 800);
  EXPECT_EQ(reader.count(kCan.rate.id), 800U);
}

// Issue 24, the serial thread answers SYNC by itself: while the control thread is held up, each
// SYNC is answered with exactly one frame set (rate, aux) from the latest sample.
TEST_F(GatewayOnVcan, SyncIsAnsweredWhileTheControlThreadIsHeldUp) {
  CanReader reader({kCan.rate.id, kCan.aux.id, protocol::kCanSyncId});
  auto d = start({"--can-mode", "sync"});
  auto sender = gateway::CanSocket::open("vcan0");
  ASSERT_TRUE(sender.ok());
  std::atomic<bool> streaming{true};
  std::thread gyro([&] {
    const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
    PacedWriter w(kRateHz);
    for (std::uint32_t i = 0; streaming; ++i) {
      std::vector<std::uint8_t> bytes;
      (void)encoder.append(gyro_sample(i), bytes);
      if (!w.write(*pty_, bytes)) return;
    }
  });
  struct StopOnExit {
    std::atomic<bool>& streaming;
    std::thread& gyro;
    ~StopOnExit() {
      streaming = false;
      gyro.join();
    }
  } guard{streaming, gyro};
  const SyncProbe probe = sync_until_answered(sender.value(), reader, kCan.rate.id);
  ASSERT_GE(probe.rate_frames, 1U) << d->log();
  HeldControlThread held(model_, *d);
  const std::size_t syncs = 40;
  for (std::size_t i = 0; i < syncs; ++i) {
    can_frame sync{};
    sync.can_id = protocol::kCanSyncId;
    sync.len = 0;
    ASSERT_TRUE(sender.value().send(sync).ok());
    ASSERT_TRUE(reader.wait_for(kCan.rate.id, probe.rate_frames + i + 1))
        << "no rate frame for SYNC " << i;
    ASSERT_TRUE(reader.wait_for(kCan.aux.id, probe.rate_frames + i + 1))
        << "no aux frame for SYNC " << i;
  }
  // The answers came from the serial thread: the control thread is still held in the reload.
  EXPECT_THAT(d->log(), ::testing::Not(::testing::HasSubstr("(generation 2)")));
  held.release();
  // Every answer is in by now: each was waited for before the next SYNC.
  std::this_thread::sleep_for(200ms);
  streaming = false;
  EXPECT_EQ(d->stop(), 0) << d->log();
  const auto all = reader.frames();
  ASSERT_EQ(all.size(), probe.first + 3U * syncs);
  for (std::size_t i = 0; i < 3U * syncs; ++i) {
    const std::uint32_t want = i % 3 == 0   ? protocol::kCanSyncId
                               : i % 3 == 1 ? kCan.rate.id
                                            : kCan.aux.id;
    ASSERT_EQ(all[probe.first + i].frame.id, want) << "frame " << i;
  }
  EXPECT_EQ(read_json(dir_ / "stats.json")["sync_frames"], probe.syncs + syncs);
}

// Isolation of the real-time path from the Modbus side: 8 clients poll at 100 Hz while a 9th
// holds a half-sent request for 5 s. Asserted: every gyro frame comes out on CAN in order, and
// every poller keeps getting answers while the 9th stalls (the server never waits for it).
// Printed, not asserted: the largest gap the gateway added to the CAN output (kernel receive
// time of each rate frame minus the time its gyro frame was written, frame to frame). Inside
// User-Mode Linux on a shared host that figure is dominated by the host descheduling the whole
// guest (tens of ms with or without Modbus load, with the loop at SCHED_FIFO), so a bound of
// two sample periods here would test the host, not the gateway; bench/ measures the gap
// distribution with and without Modbus load side by side, as a ratio.
TEST_F(GatewayOnVcan, ModbusLoadAndAStalledClientAddNoGapToTheCanOutput) {
  gateway::CanSocketOptions o;
  o.filters = std::vector<gateway::CanFilter>{{kCan.rate.id, CAN_SFF_MASK | CAN_EFF_FLAG}};
  o.receive_timestamps = true;
  o.receive_buffer_bytes = 8 << 20;
  auto reader = gateway::CanSocket::open("vcan0", o);
  ASSERT_TRUE(reader.ok()) << reader.error().message();
  auto d = start({"--modbus-port", "1502", "--realtime-priority", "50"});
  ASSERT_TRUE(d->wait_for_log("Modbus TCP")) << d->log();
  ASSERT_TRUE(d->wait_for_log("SCHED_FIFO priority 50")) << d->log();

  std::atomic<bool> stop{false};
  std::atomic<int> answers_during_stall[8] = {};
  std::atomic<bool> stalled{false};
  std::vector<std::thread> pollers;
  const int clients = 8;
  for (int c = 0; c < clients; ++c) {
    pollers.emplace_back([&, c] {
      ModbusClient client = tcp_client(1502);
      while (!stop) {
        std::uint16_t regs[2];
        if (modbus_read_input_registers(client.get(), 10, 2, regs) == 2 && stalled) {
          ++answers_during_stall[c];
        }
        std::this_thread::sleep_for(10ms);
      }
    });
  }
  posix::UniqueFd half = connect_raw(1502);
  send_all(half.get(), {0x00, 0x01, 0x00});  // 3 bytes of a 7-byte MBAP header, then silence
  stalled = true;

  const std::uint32_t n = 10'000;  // 5 s at 2 kHz
  const auto stream = encode(0, n);
  std::vector<std::chrono::system_clock::time_point> written(n);
  {
    PacedWriter w(kRateHz);
    for (std::uint32_t i = 0; i < n; ++i) {
      ASSERT_TRUE(w.write(*pty_, std::span(stream).subspan(i * 18, 18)));
      written[i] = std::chrono::system_clock::now();
    }
  }
  stalled = false;
  std::vector<std::chrono::system_clock::time_point> received;
  while (received.size() < n) {
    pollfd p{reader.value().fd(), POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) break;
    can_frame f{};
    const auto r = reader.value().receive(f);
    if (!r.ok() || !r.receive_time) continue;
    const auto v = protocol::decode_rate_frame(kCan, gateway::from_can_frame(f));
    ASSERT_TRUE(v);
    ASSERT_EQ(v->counter, static_cast<std::uint8_t>(received.size())) << "frame lost or reordered";
    received.push_back(*r.receive_time);
  }
  stop = true;
  for (auto& t : pollers) t.join();
  EXPECT_EQ(d->stop(), 0) << d->log();
  ASSERT_EQ(received.size(), n);
  const auto stats = read_json(dir_ / "stats.json");
  EXPECT_EQ(stats["decoder"]["good_frames"], n);
  EXPECT_EQ(stats["can_frames_dropped"], 0);
  for (int c = 0; c < clients; ++c) EXPECT_GT(answers_during_stall[c], 50) << "client " << c;
  // The gap the gateway added between consecutive rate frames.
  const auto period = std::chrono::microseconds(500);
  std::chrono::nanoseconds worst{0};
  std::size_t worst_at = 0;
  for (std::size_t i = 1; i < n; ++i) {
    const auto added = (received[i] - received[i - 1]) - (written[i] - written[i - 1]);
    if (added > worst) {
      worst = added;
      worst_at = i;
    }
  }
  std::printf(
      "isolation: worst gap added to the CAN output %.3f ms (frame %zu, %.1f sample "
      "periods)\n",
      std::chrono::duration<double, std::milli>(worst).count(), worst_at,
      std::chrono::duration<double>(worst) / std::chrono::duration<double>(period));
}

// CAN FD frames and 29-bit ids, configured in the TOML file.
TEST_F(GatewayOnVcan, FdFramesWithExtendedIdsWhenConfigured) {
  const auto cfg = dir_ / "fd.toml";
  write_text(cfg,
             "[can]\ninterface = \"vcan0\"\nfd = true\nextended_ids = true\n"
             "rate_id = 0x18FF0001\naux_id = 0x18FF0002\nheartbeat_id = 0x18FF0003\n"
             "error_id = 0x18FF0004\n");
  gateway::CanSocketOptions o;
  o.can_fd = true;
  o.filters =
      std::vector<gateway::CanFilter>{{0x18FF0001U | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG}};
  auto reader = gateway::CanSocket::open("vcan0", o);
  ASSERT_TRUE(reader.ok()) << reader.error().message();
  auto d = start({"--config", cfg.string()});
  const auto stream = encode(0, 50);
  stream_paced(stream, 18);
  protocol::CanLayoutParams params;
  params.ids = {.rate = 0x18FF0001,
                .rate_z = 0x381,
                .aux = 0x18FF0002,
                .heartbeat = 0x18FF0003,
                .error = 0x18FF0004,
                .extended = true};
  const protocol::CanLayout layout = protocol::make_can_layout(params);
  auto want = expected_rate_frames(stream);
  for (auto& w : want) {  // the same payload under the extended id
    w.id = 0x18FF0001;
    w.extended = true;
  }
  std::vector<CanFrameBytes> got;
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (got.size() < want.size() && std::chrono::steady_clock::now() < end) {
    pollfd p{reader.value().fd(), POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    canfd_frame f{};
    const auto r = reader.value().receive(f);
    if (!r.ok()) continue;
    EXPECT_TRUE(r.fd_frame);
    got.push_back(gateway::from_canfd_frame(f));
  }
  EXPECT_EQ(d->stop(), 0) << d->log();
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i], want[i]) << i;
    ASSERT_TRUE(protocol::decode_rate_frame(layout, got[i]));
  }
}

}  // namespace
}  // namespace gyrogate::testing
