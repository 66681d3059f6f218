// Fault soak at 2 kHz: the real gyrogate binary on vcan0 (inside the User-Mode Linux guest that
// tests/integration/uml/run-in-uml.sh boots; ctest entry integration_soak_vcan) reads a
// pseudo-terminal that a feeder thread fills with STIM300 frames at 2 kHz, while faults are
// injected at random moments (std::mt19937, seed printed; replay with --seed N):
//
//   serial (feeder thread, between two frames): one byte of a frame corrupted, a frame
//     truncated, bytes inserted inside a frame, a burst of pure noise between frames, the gyro
//     counter jumping forward, the device unplugged (pty closed) and re-plugged (a new pty at
//     the same path), cleanly (after the gateway read everything) or hot (in the middle of a
//     burst of frames, maybe in the middle of a frame);
//   others (fault thread): vcan0 down then up, a full transmit queue (tbf qdisc), a Modbus
//     client that sends half a request and stalls, one that disconnects in the middle of a
//     request, a flood (pipelined requests on one connection, 8 clients back to back), SIGHUP
//     with a garbage model file and then with a good one.
//   All the while 3 Modbus clients poll the whole input table at 100 Hz.
//
//   ./integration_soak_test --soak SECONDS [--seed N]   (or GYROGATE_SOAK_SECONDS,
//   GYROGATE_SOAK_SEED; default 60 s; run-in-uml.sh --timeout T -- ... for long runs)
//
// The ledger (what the feeder wrote): frames written intact, frames damaged (corrupted,
// truncated, bytes inserted, cut by a hot unplug), counter values skipped, and per unplug the
// frames written in its window. The unplug window: before every unplug the feeder pauses until
// the gateway has read everything (wait_until_read); a hot unplug then writes W frames (1..50)
// back to back, maybe half a frame more, and closes the master at once. Only those W frames
// may be lost (the kernel discards what the gateway had not read when the pty hangs up); the
// test measures how many were (good_frames over Modbus while the device is absent) and checks
// 0 <= lost <= W; a clean unplug (W = 0) loses nothing.
//
// Asserted at the end (every value exact; no timing):
// - good_frames == frames written intact - frames lost in unplug windows (every other intact
//   frame was decoded), samples == rate_frames == good_frames (mode every_sample);
// - lost_frames == counter values skipped + damaged frames + frames lost in unplug windows
//   (faults are at least kMinFramesBetweenFaults apart, each gap < 256: the STIM300 counter
//   has 8 bits); also checked at every unplug, for the faults before it;
// - CAN: every frame the gateway counts as sent arrived on vcan0 (plus the reader socket's own
//   overflow drops, SO_RXQ_OVFL); every rate frame that did not arrive is counted in
//   can_frames_dropped; without a CAN fault nothing is dropped;
// - Modbus: the pollers got every answer; modbus_requests equals the answers the clients got;
//   no exception; model_generation == 1 + good reloads, model_rejections == garbage reloads;
// - the gateway is still running and exits 0 on SIGTERM;
// - VmRSS after the warm-up (one fault of every kind) and at the end differ by less than
//   kRssGrowthBoundKiB (see there).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "gateway/can_frame_bytes.hpp"
#include "gateway/can_socket.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/frame_presets.hpp"
#include "protocol/modbus_register_map.hpp"
#include "tests/gateway/daemon_process.hpp"
#include "tests/gateway/modbus_test_client.hpp"

namespace gyrogate::testing {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// ---- options (parsed by main before GoogleTest) ---------------------------------------------

double g_soak_seconds = 60.0;
std::optional<std::uint32_t> g_seed;

constexpr double kRateHz = 2000.0;
constexpr std::size_t kFrameBytes = 18;  // STIM300 rate datagram
// Serial faults: one per kMeanFramesBetweenFaults frames on average, never closer than
// kMinFramesBetweenFaults (so that each fault's gap in the gyro counter is its own).
constexpr std::uint32_t kMeanFramesBetweenFaults = 1000;
constexpr std::uint32_t kMinFramesBetweenFaults = 50;
constexpr std::uint32_t kMaxCounterJump = 100;
constexpr std::uint32_t kMaxHotUnplugWindow = 50;
constexpr std::uint32_t kTailFrames = 400;  // intact frames after the last fault
// The gateway's data path allocates nothing per frame; the Modbus thread allocates per client
// (buffer, libmodbus state) and frees at disconnect; spdlog formats into stack buffers. So the
// resident set, once every kind of fault has happened (warm-up: glibc arenas, page cache of the
// code paths, the largest Modbus buffers), should stay flat. 1 MiB is above page-granular
// noise (malloc trimming, stacks touched deeper) and catches a leak of 1 KiB per fault in the
// default 60 s run (~100+ faults per minute counting the Modbus connections) or of ~150 bytes
// per fault, 0.15 bytes per frame, in a one-hour run.
constexpr long kRssGrowthBoundKiB = 1024;
constexpr std::chrono::seconds kRssSamplePeriod{5};

const protocol::CanLayout kCan = protocol::default_can_layout();

protocol::GyroSample soak_sample(std::uint32_t i) {
  protocol::GyroSample s;
  const double t = i / kRateHz;
  s.rate_x_dps = 30.0 * std::sin(2.0 * std::numbers::pi * 0.5 * t);
  s.rate_y_dps = 20.0 * std::sin(2.0 * std::numbers::pi * 0.13 * t) - 5.0;
  s.rate_z_dps = 0.5;
  s.temp_degC = 25.0;
  s.counter = i;
  return s;
}

long vm_rss_kib(pid_t pid) {
  const std::string status = read_text("/proc/" + std::to_string(pid) + "/status");
  const auto at = status.find("VmRSS:");
  if (at == std::string::npos) return -1;
  return std::strtol(status.c_str() + at + 6, nullptr, 10);
}

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds limit,
                std::chrono::milliseconds step = 10ms) {
  const auto end = Clock::now() + limit;
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(step);
  }
  return true;
}

// Counts the occurrences of one text in a growing log file, reading only what was added since
// the last call (the log of a long soak is large). One instance per thread.
class LogCounter {
 public:
  LogCounter(std::filesystem::path path, std::string needle)
      : path_(std::move(path)), needle_(std::move(needle)) {}
  std::size_t count() {
    std::ifstream in(path_, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(offset_));
    std::string added((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    offset_ += added.size();
    const std::string text = carry_ + added;
    for (auto p = text.find(needle_); p != std::string::npos; p = text.find(needle_, p + 1)) {
      ++count_;
    }
    const std::size_t keep = std::min(text.size(), needle_.size() - 1);
    carry_ = text.substr(text.size() - keep);
    return count_;
  }
  bool wait_for(std::size_t n, std::chrono::milliseconds limit = 30s) {
    return wait_until([&] { return count() >= n; }, limit, 5ms);
  }

 private:
  std::filesystem::path path_;
  std::string needle_;
  std::size_t offset_ = 0;
  std::size_t count_ = 0;
  std::string carry_;
};

// ---- Modbus ---------------------------------------------------------------------------------

std::atomic<std::uint64_t> g_modbus_answers{0};  // answers received by all clients of the test

std::uint16_t input_address(std::string_view name) {
  const protocol::ModbusRegister* r =
      protocol::find_modbus_register(protocol::ModbusTable::kInputRegisters, name);
  EXPECT_NE(r, nullptr) << name;
  return r != nullptr ? r->address : 0;
}

// A libmodbus client that counts its answers; read_u32 and read_u16 give nullopt on failure.
class Poller {
 public:
  explicit Poller(std::uint16_t port) : ctx_(tcp_client(port)) {}
  std::optional<std::uint32_t> read_u32(std::string_view name) {
    std::array<std::uint16_t, 2> r{};
    if (!read(input_address(name), 2, r.data())) return std::nullopt;
    return (std::uint32_t{r[0]} << 16) | r[1];  // ABCD, the default word order
  }
  std::optional<std::uint16_t> read_u16(std::string_view name) {
    std::uint16_t r = 0;
    if (!read(input_address(name), 1, &r)) return std::nullopt;
    return r;
  }
  bool read(int address, int count, std::uint16_t* out) {
    if (modbus_read_input_registers(ctx_.get(), address, count, out) != count) return false;
    g_modbus_answers.fetch_add(1);
    return true;
  }
  // Reads `name` until two reads kInterval apart agree (the gateway republishes its counters at
  // least every 100 ms, the aux period).
  std::optional<std::uint32_t> read_stable_u32(std::string_view name) {
    std::optional<std::uint32_t> last;
    for (int i = 0; i < 200; ++i) {
      std::this_thread::sleep_for(150ms);
      const auto v = read_u32(name);
      if (v && last && *v == *last) return v;
      last = v;
    }
    return std::nullopt;
  }

 private:
  ModbusClient ctx_;
};

Bytes read_request(std::uint16_t transaction, std::uint16_t address, std::uint16_t count) {
  return {static_cast<std::uint8_t>(transaction >> 8),
          static_cast<std::uint8_t>(transaction),
          0x00,
          0x00,
          0x00,
          0x06,
          0x01,
          0x04,
          static_cast<std::uint8_t>(address >> 8),
          static_cast<std::uint8_t>(address),
          static_cast<std::uint8_t>(count >> 8),
          static_cast<std::uint8_t>(count)};
}

// ---- CAN ------------------------------------------------------------------------------------

// Counts the gateway's frames on vcan0 (rate, aux, heartbeat, error) in a thread of its own.
// Stores no frame: a one-hour soak is 7.2 million rate frames.
class CanCounter {
 public:
  CanCounter() {
    gateway::CanSocketOptions o;
    std::vector<gateway::CanFilter> filters;
    for (const auto* f : kCan.frames()) {
      filters.push_back({f->id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    }
    o.filters = filters;
    o.report_drops = true;
    o.receive_buffer_bytes = 8 << 20;
    auto s = gateway::CanSocket::open("vcan0", o);
    if (!s.ok()) throw std::runtime_error(s.error().message() + " (run inside run-in-uml.sh)");
    socket_.emplace(std::move(s).value());
    thread_ = std::thread([this] { loop(); });
  }
  ~CanCounter() {
    stop_ = true;
    thread_.join();
  }
  CanCounter(const CanCounter&) = delete;
  CanCounter& operator=(const CanCounter&) = delete;
  std::uint64_t total() const { return total_; }
  std::uint64_t rate() const { return rate_; }
  std::uint32_t reader_drops() const { return drops_; }
  // Waits until no frame arrived for `quiet` (after the gateway exited: everything it sent is
  // queued on this socket already).
  void wait_quiet(std::chrono::milliseconds quiet = 500ms) {
    std::uint64_t before = total_;
    for (int i = 0; i < 100; ++i) {
      std::this_thread::sleep_for(quiet);
      if (total_ == before) return;
      before = total_;
    }
  }

 private:
  void loop() {
    while (!stop_) {
      pollfd p{socket_->fd(), POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      for (;;) {
        can_frame f{};
        const auto r = socket_->receive(f);
        if (!r.ok()) break;  // would block, or ENETDOWN once when vcan0 goes down
        if (r.dropped_frames_total) drops_ = *r.dropped_frames_total;
        ++total_;
        if ((f.can_id & CAN_SFF_MASK) == kCan.rate.id) ++rate_;
      }
    }
  }
  std::optional<gateway::CanSocket> socket_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> total_{0}, rate_{0};
  std::atomic<std::uint32_t> drops_{0};
};

// Writes gyro frames into a pty at kRateHz on an absolute schedule: slot k is due at
// start + k / kRateHz. On time, each slot is one write() (true 2 kHz pacing); behind schedule
// (the User-Mode Linux guest is slow and descheduled: a few syscalls per frame cost more than
// 500 us there), the due slots are gathered into one write() of at most kMaxBatch slots, so
// that the average rate stays 2 kHz, as a UART's would.
class SlotPacer {
 public:
  static constexpr std::size_t kMaxBatch = 64;
  SlotPacer() { restart(); }
  void restart() {
    start_ = Clock::now();
    slots_ = 0;
  }
  // Queues the bytes of one slot; writes when the next slot is not due yet or the batch is full.
  ::testing::AssertionResult emit(posix::PtyPair& pty, std::span<const std::uint8_t> bytes) {
    pending_.insert(pending_.end(), bytes.begin(), bytes.end());
    ++batched_;
    ++slots_;
    const auto next_due = start_ + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(slots_ / kRateHz));
    if (Clock::now() < next_due || batched_ >= kMaxBatch) {
      auto r = flush(pty);
      if (!r) return r;
      std::this_thread::sleep_until(next_due);
    }
    return ::testing::AssertionSuccess();
  }
  ::testing::AssertionResult flush(posix::PtyPair& pty) {
    batched_ = 0;
    if (pending_.empty()) return ::testing::AssertionSuccess();
    const Status s = pty.write_all(pending_, std::chrono::seconds(5));
    pending_.clear();
    if (!s) return ::testing::AssertionFailure() << s.error().message();
    return ::testing::AssertionSuccess();
  }

 private:
  Clock::time_point start_;
  std::uint64_t slots_ = 0;
  std::size_t batched_ = 0;
  std::vector<std::uint8_t> pending_;
};

// ---- the ledger -----------------------------------------------------------------------------

enum class SerialFault : std::uint8_t {
  kCorrupt,
  kTruncate,
  kInsert,
  kNoise,
  kCounterJump,
  kUnplugClean,
  kUnplugHot,
  kCount
};
constexpr std::array<const char*, 7> kSerialFaultNames = {
    "corrupted byte", "truncated frame", "inserted bytes", "noise burst",
    "counter jump",   "clean unplug",    "hot unplug"};
constexpr std::array<int, 7> kSerialFaultWeights = {4, 2, 2, 2, 2, 1, 1};

enum class OtherFault : std::uint8_t {
  kCanDown,
  kCanQueueFull,
  kModbusStall,
  kModbusDisconnect,
  kModbusPipelineFlood,
  kModbusClientFlood,
  kSighup,
  kCount
};
constexpr std::array<const char*, 7> kOtherFaultNames = {
    "CAN down/up",       "CAN queue full (tbf)",   "Modbus half request + stall",
    "Modbus disconnect", "Modbus pipelined flood", "Modbus 8-client flood",
    "SIGHUP bad+good"};

struct SerialEvent {
  std::uint64_t frame = 0;  // frames written before it (intact or not)
  SerialFault kind{};
  std::uint32_t value = 0;  // byte, length, jump, window
  std::uint32_t lost = 0;   // unplugs: frames of the window the gateway did not decode
};

struct Ledger {
  std::uint64_t frames_written = 0;  // intact + damaged
  std::uint64_t intact = 0;          // written whole and unmodified while the device was open
  std::uint64_t damaged = 0;         // corrupted, truncated, bytes inserted, cut by an unplug
  std::uint64_t skipped = 0;         // counter values the feeder jumped over
  std::uint64_t window_frames = 0;   // intact frames written in hot-unplug windows
  std::uint64_t window_lost = 0;     // of those, not decoded (measured)
  std::uint64_t noise_bytes = 0;
  std::uint64_t bytes_written = 0;
  std::array<std::uint64_t, 7> serial_counts{};
  std::vector<SerialEvent> events;
  [[nodiscard]] std::uint64_t expected_lost() const { return skipped + damaged + window_lost; }
};

std::string describe(const SerialEvent& e) {
  return std::string(kSerialFaultNames[static_cast<std::size_t>(e.kind)]) + " at frame " +
         std::to_string(e.frame) + " (value " + std::to_string(e.value) + ", lost " +
         std::to_string(e.lost) + ")";
}

std::string last_events(const Ledger& l, std::size_t n = 12) {
  std::string out;
  const std::size_t from = l.events.size() > n ? l.events.size() - n : 0;
  for (std::size_t i = from; i < l.events.size(); ++i) out += "\n  " + describe(l.events[i]);
  return out;
}

// ---- the test -------------------------------------------------------------------------------

class SoakOnVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    seed_ = g_seed ? *g_seed : std::random_device{}();
    std::printf("soak: seed %" PRIu32 " (replay: --seed %" PRIu32 "), %.0f s\n", seed_, seed_,
                g_soak_seconds);
    std::fflush(stdout);
    RecordProperty("seed", std::to_string(seed_));
    model_ = write_test_model(dir_.path());
    good_model_text_ = read_text(model_);
    link_ = dir_ / "gyro";
    log_ = dir_ / "log.txt";
    port_ = free_tcp_port();
  }
  void TearDown() override {
    // Whatever happened: vcan0 up and without the tbf qdisc, for the tests that follow.
    (void)std::system("tc qdisc del dev vcan0 root 2>/dev/null");
    (void)std::system("ip link set vcan0 up");
  }

  // Replaces the model file atomically (the gateway never reads half a file).
  void replace_model(const std::string& text) {
    const auto tmp = dir_ / "model.json.tmp";
    write_text(tmp, text);
    std::filesystem::rename(tmp, model_);
  }

  void feeder(Ledger& l);
  void other_faults(Daemon& d, Poller& control);

  std::uint32_t seed_ = 0;
  ScratchDir dir_;
  std::filesystem::path model_, link_, log_;
  std::string good_model_text_;
  std::uint16_t port_ = 0;
  std::optional<posix::PtyPair> pty_;
  std::atomic<bool> stop_faults_{false};  // the soak time is over
  std::atomic<bool> feeder_warm_{false};  // the feeder injected one fault of every kind
  std::atomic<bool> others_warm_{false};  // the fault thread did one of every kind
  std::array<std::uint64_t, 7> other_counts_{};
  int can_faults_ = 0, bad_reloads_ = 0, good_reloads_ = 0;
  std::uint64_t stalled_polls_ = 0;  // poller answers seen while a client held half a request
  std::atomic<std::uint64_t> poll_answers_{0};
};

// The feeder thread: frames at 2 kHz with a continuous gyro counter, serial faults between
// them. Owns pty_ (the unplug closes and recreates it).
void SoakOnVcan::feeder(Ledger& l) {
  std::mt19937 rng(seed_ ^ 0x5eedU);
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  ASSERT_EQ(encoder.encoded_size(), kFrameBytes);
  Poller modbus(port_);
  LogCounter losses(log_, " lost (");
  LogCounter opens(log_, " bit/s");
  std::discrete_distribution<int> pick(kSerialFaultWeights.begin(), kSerialFaultWeights.end());

  std::uint32_t counter = 0;  // the gyro's own counter (its low 8 bits go into the frame)
  std::uint64_t unplugs = 0;
  std::uint32_t since_fault = 0;
  std::size_t scripted = 0;  // warm-up: one fault of every kind first, in order
  SlotPacer w;

  const auto frame_bytes = [&](std::uint32_t c) {
    std::vector<std::uint8_t> f(kFrameBytes);
    const auto r = encoder.encode(soak_sample(c), f);
    EXPECT_FALSE(r.saturated());
    return f;
  };
  const auto write_paced = [&](std::span<const std::uint8_t> bytes) {
    const auto r = w.emit(*pty_, bytes);
    EXPECT_TRUE(r) << "frame " << l.frames_written;
    l.bytes_written += bytes.size();
    return static_cast<bool>(r);
  };
  const auto write_intact = [&]() {
    const auto f = frame_bytes(counter++);
    ++l.frames_written;
    ++l.intact;
    return write_paced(f);
  };
  const auto write_damaged = [&](std::vector<std::uint8_t> f) {
    ++counter;
    ++l.frames_written;
    ++l.damaged;
    return write_paced(f);
  };
  const auto random_bytes = [&](std::size_t n) {
    std::vector<std::uint8_t> b(n);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng());
    return b;
  };

  const auto unplug = [&](bool hot, SerialEvent& e) {
    // The gateway has read everything written so far; from here on only the window may be lost.
    EXPECT_TRUE(w.flush(*pty_));
    EXPECT_TRUE(wait_until_read(*pty_)) << "before unplug " << unplugs + 1;
    ++unplugs;
    // Faults before this unplug are all followed by decoded frames: their gaps are counted.
    if (const auto lost = modbus.read_stable_u32("lost_frames")) {
      EXPECT_EQ(*lost, static_cast<std::uint32_t>(l.expected_lost()))
          << "lost_frames before unplug " << unplugs << ", seed " << seed_ << last_events(l);
    } else {
      ADD_FAILURE() << "Modbus read of lost_frames failed before unplug " << unplugs;
    }
    const std::uint64_t intact_before = l.intact;
    std::uint32_t window = 0;
    if (hot) {
      window = 1 + rng() % kMaxHotUnplugWindow;
      std::vector<std::uint8_t> burst;
      for (std::uint32_t i = 0; i < window; ++i) {
        const auto f = frame_bytes(counter++);
        burst.insert(burst.end(), f.begin(), f.end());
      }
      l.frames_written += window;
      l.intact += window;
      l.window_frames += window;
      if (rng() % 2 == 0) {  // and the unplug cuts a frame in half
        const auto f = frame_bytes(counter++);
        burst.insert(burst.end(), f.begin(), f.begin() + 1 + rng() % (kFrameBytes - 1));
        ++l.frames_written;
        ++l.damaged;
      }
      EXPECT_TRUE(pty_->write_all(burst, 5s));
      l.bytes_written += burst.size();
    }
    pty_.reset();  // the master closes: the slave hangs up, unread bytes are discarded
    EXPECT_TRUE(losses.wait_for(unplugs)) << "the gateway did not see unplug " << unplugs;
    // Decoded before the hangup: good_frames while the device is absent.
    const auto good = modbus.read_stable_u32("good_frames");
    EXPECT_TRUE(good) << "Modbus read of good_frames failed at unplug " << unplugs;
    if (good) {
      const std::uint32_t expected_good = static_cast<std::uint32_t>(intact_before - l.window_lost);
      const std::uint32_t decoded = *good - expected_good;  // of the window, mod 2^32
      EXPECT_LE(decoded, window) << "unplug " << unplugs << ": good_frames " << *good
                                 << ", frames intact before the window " << expected_good;
      const std::uint32_t lost = decoded <= window ? window - decoded : 0;
      e.value = window;
      e.lost = lost;
      l.window_lost += lost;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 300));  // absent
    auto p = posix::PtyPair::open({link_.string()});
    EXPECT_TRUE(p.ok()) << p.error().message();
    pty_.emplace(std::move(p).value());
    EXPECT_TRUE(opens.wait_for(unplugs + 1))
        << "the gateway did not reopen after unplug " << unplugs;
    w.restart();  // a real gyro does not catch up after a pause
  };

  while (!stop_faults_ || scripted < static_cast<std::size_t>(SerialFault::kCount)) {
    if (::testing::Test::HasFatalFailure()) return;
    ++since_fault;
    if (since_fault < kMinFramesBetweenFaults || rng() % kMeanFramesBetweenFaults != 0) {
      if (!write_intact()) return;
      continue;
    }
    since_fault = 0;
    const auto kind = scripted < static_cast<std::size_t>(SerialFault::kCount)
                          ? static_cast<SerialFault>(scripted++)
                          : static_cast<SerialFault>(pick(rng));
    if (scripted == static_cast<std::size_t>(SerialFault::kCount)) feeder_warm_ = true;
    SerialEvent e{l.frames_written, kind, 0, 0};
    switch (kind) {
      case SerialFault::kCorrupt: {
        auto f = frame_bytes(counter);
        const std::size_t at = rng() % kFrameBytes;  // the sync byte included
        f[at] ^= static_cast<std::uint8_t>(1 + rng() % 255);
        e.value = static_cast<std::uint32_t>(at);
        write_damaged(f);
        break;
      }
      case SerialFault::kTruncate: {
        auto f = frame_bytes(counter);
        f.resize(1 + rng() % (kFrameBytes - 1));
        e.value = static_cast<std::uint32_t>(f.size());
        write_damaged(f);
        break;
      }
      case SerialFault::kInsert: {  // inside the frame: after its first byte, before its last
        auto f = frame_bytes(counter);
        const auto extra = random_bytes(1 + rng() % 8);
        f.insert(f.begin() + 1 + static_cast<std::ptrdiff_t>(rng() % (kFrameBytes - 1)),
                 extra.begin(), extra.end());
        e.value = static_cast<std::uint32_t>(extra.size());
        write_damaged(f);
        break;
      }
      case SerialFault::kNoise: {  // between two frames: costs no frame
        const auto noise = random_bytes(kFrameBytes + rng() % 600);
        e.value = static_cast<std::uint32_t>(noise.size());
        l.noise_bytes += noise.size();
        write_paced(noise);
        break;
      }
      case SerialFault::kCounterJump: {
        const std::uint32_t jump = 1 + rng() % kMaxCounterJump;
        counter += jump;
        l.skipped += jump;
        e.value = jump;
        break;
      }
      case SerialFault::kUnplugClean:
      case SerialFault::kUnplugHot:
        unplug(kind == SerialFault::kUnplugHot, e);
        break;
      case SerialFault::kCount:
        break;
    }
    ++l.serial_counts[static_cast<std::size_t>(kind)];
    l.events.push_back(e);
  }
  for (std::uint32_t i = 0; i < kTailFrames; ++i) {
    if (!write_intact()) return;
  }
  EXPECT_TRUE(w.flush(*pty_));
  EXPECT_TRUE(wait_until_read(*pty_));
}

// The fault thread: CAN, Modbus and SIGHUP faults one after the other at random moments.
void SoakOnVcan::other_faults(Daemon& d, Poller& control) {
  std::mt19937 rng(seed_);
  LogCounter refused(log_, "model file refused");
  std::size_t scripted = 0;
  const auto hold = [&](int min_ms, int max_ms) {
    std::this_thread::sleep_for(
        std::chrono::milliseconds(min_ms + static_cast<int>(rng() % (max_ms - min_ms + 1))));
  };
  while (!stop_faults_ || scripted < static_cast<std::size_t>(OtherFault::kCount)) {
    if (::testing::Test::HasFatalFailure()) return;
    hold(100, 1500);
    const auto kind = scripted < static_cast<std::size_t>(OtherFault::kCount)
                          ? static_cast<OtherFault>(scripted++)
                          : static_cast<OtherFault>(rng() % static_cast<int>(OtherFault::kCount));
    switch (kind) {
      case OtherFault::kCanDown:
        EXPECT_EQ(std::system("ip link set vcan0 down"), 0);
        hold(50, 500);
        EXPECT_EQ(std::system("ip link set vcan0 up"), 0);
        ++can_faults_;
        break;
      case OtherFault::kCanQueueFull:  // about 40 frames/s pass: the 2 kHz output overflows it
        EXPECT_EQ(std::system("tc qdisc add dev vcan0 root tbf rate 8kbit burst 200 limit 200"), 0);
        hold(200, 1000);
        EXPECT_EQ(std::system("tc qdisc del dev vcan0 root"), 0);
        ++can_faults_;
        break;
      case OtherFault::kModbusStall: {
        posix::UniqueFd half = connect_raw(port_);
        const Bytes request = read_request(1, 0, 2);
        send_all(half.get(), Bytes(request.begin(), request.begin() + 1 + rng() % 10));
        const std::uint64_t before = poll_answers_;
        hold(300, 3000);
        stalled_polls_ += poll_answers_ - before;
        break;
      }
      case OtherFault::kModbusDisconnect: {
        posix::UniqueFd fd = connect_raw(port_);
        const Bytes request = read_request(2, 0, 2);
        send_all(fd.get(), Bytes(request.begin(), request.begin() + 1 + rng() % 10));
        if (rng() % 2 == 0) {  // a reset instead of an orderly close
          linger l{1, 0};
          ::setsockopt(fd.get(), SOL_SOCKET, SO_LINGER, &l, sizeof l);
        }
        break;  // closed here
      }
      case OtherFault::kModbusPipelineFlood: {
        posix::UniqueFd fd = connect_raw(port_);
        const int n = 200;
        Bytes all;
        for (int i = 0; i < n; ++i) {
          const Bytes r = read_request(static_cast<std::uint16_t>(i), 0, 40);
          all.insert(all.end(), r.begin(), r.end());
        }
        send_all(fd.get(), all);
        const std::size_t answer_bytes = 9 + 2 * 40;
        const Bytes got = receive(fd.get(), n * answer_bytes);
        EXPECT_EQ(got.size(), n * answer_bytes) << "pipelined flood";
        g_modbus_answers += got.size() / answer_bytes;
        break;
      }
      case OtherFault::kModbusClientFlood: {
        std::vector<std::thread> clients;
        std::atomic<int> failures{0};
        for (int c = 0; c < 8; ++c) {
          clients.emplace_back([&] {
            Poller p(port_);
            std::array<std::uint16_t, 56> r{};
            for (int i = 0; i < 100; ++i) failures += !p.read(0, 56, r.data());
          });
        }
        for (auto& t : clients) t.join();
        EXPECT_EQ(failures.load(), 0) << "client flood";
        break;
      }
      case OtherFault::kSighup: {
        // Garbage of three sorts: bytes, a cut good file, valid JSON of the wrong shape.
        std::string bad;
        switch (rng() % 3) {
          case 0:
            for (int i = 0; i < 300; ++i) bad += static_cast<char>(rng());
            break;
          case 1:
            bad = good_model_text_.substr(0, rng() % good_model_text_.size());
            break;
          default:
            bad = "{\"axes\": 3}";
        }
        replace_model(bad);
        d.signal(SIGHUP);
        ++bad_reloads_;
        EXPECT_TRUE(refused.wait_for(bad_reloads_)) << "garbage model " << bad_reloads_;
        EXPECT_TRUE(wait_until(
            [&] {
              const auto s = control.read_u16("status");
              return s && (*s & protocol::kCanStatusModelRejected) != 0;
            },
            20s));
        replace_model(good_model_text_);
        d.signal(SIGHUP);
        ++good_reloads_;
        EXPECT_TRUE(wait_until(
            [&] {
              const auto g = control.read_u16("model_generation");
              const auto s = control.read_u16("status");
              return g && s && *g == 1 + good_reloads_ &&
                     (*s & protocol::kCanStatusModelRejected) == 0;
            },
            20s))
            << "good model " << good_reloads_;
        break;
      }
      case OtherFault::kCount:
        break;
    }
    ++other_counts_[static_cast<std::size_t>(kind)];
    if (scripted == static_cast<std::size_t>(OtherFault::kCount)) others_warm_ = true;
  }
}

TEST_F(SoakOnVcan, TwoKilohertzUnderRandomFaultsLosesOnlyWhatWasDamaged) {
  {
    auto p = posix::PtyPair::open({link_.string()});
    ASSERT_TRUE(p.ok()) << p.error().message();
    pty_.emplace(std::move(p).value());
  }
  CanCounter can;
  Daemon d({"--device", link_.string(), "--model", model_.string(), "--can-interface", "vcan0",
            "--modbus-port", std::to_string(port_), "--stats-json", (dir_ / "stats.json").string()},
           log_);
  ASSERT_TRUE(d.wait_for_log("serial device")) << d.log();
  ASSERT_TRUE(d.wait_for_log("CAN interface vcan0 open")) << d.log();
  ASSERT_TRUE(d.wait_for_log("Modbus TCP")) << d.log();
  const auto started = Clock::now();

  // 3 pollers at 100 Hz over the whole input table, for the whole run.
  std::atomic<bool> stop_polling{false};
  std::array<std::atomic<std::uint64_t>, 3> poll_failures{};
  std::vector<std::thread> pollers;
  for (std::size_t c = 0; c < poll_failures.size(); ++c) {
    pollers.emplace_back([&, c] {
      Poller p(port_);
      std::array<std::uint16_t, 56> r{};
      while (!stop_polling) {
        if (p.read(0, 56, r.data())) {
          ++poll_answers_;
        } else {
          ++poll_failures[c];
        }
        std::this_thread::sleep_for(10ms);
      }
    });
  }
  Poller control(port_);

  Ledger ledger;
  std::thread feed([&] { feeder(ledger); });
  std::thread others([&] { other_faults(d, control); });

  // Warm-up: one fault of every kind, then the resident set is the baseline.
  EXPECT_TRUE(wait_until(
      [&] { return (feeder_warm_ && others_warm_) || !d.running(); },
      std::chrono::seconds(120) + std::chrono::seconds(static_cast<long>(g_soak_seconds))));
  const long rss_warm_kib = vm_rss_kib(d.pid());
  const auto warm_at = Clock::now();
  std::printf("soak: warm-up done after %.1f s, VmRSS %ld KiB\n",
              std::chrono::duration<double>(warm_at - started).count(), rss_warm_kib);
  std::fflush(stdout);
  const auto end = started + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(g_soak_seconds));
  std::vector<long> rss_series_kib;  // every kRssSamplePeriod, printed: a leak shows as a slope
  auto next_rss = Clock::now();
  while (Clock::now() < end && d.running() && !HasFatalFailure()) {
    if (Clock::now() >= next_rss) {
      rss_series_kib.push_back(vm_rss_kib(d.pid()));
      next_rss += kRssSamplePeriod;
    }
    std::this_thread::sleep_for(100ms);
  }
  stop_faults_ = true;
  others.join();
  feed.join();

  // Still alive and answering after everything.
  ASSERT_TRUE(d.running()) << d.log();
  stop_polling = true;
  for (auto& t : pollers) t.join();
  // Every answer a client got so far; the gateway's count must be that, or one more when it
  // counts the read of modbus_requests itself before answering it.
  const std::uint64_t answers = g_modbus_answers;
  const auto modbus_requests = control.read_u32("modbus_requests");
  const auto modbus_exceptions = control.read_u32("modbus_exceptions");
  EXPECT_TRUE(modbus_requests && modbus_exceptions) << "the gateway no longer answers Modbus";
  const long rss_end_kib = vm_rss_kib(d.pid());
  EXPECT_EQ(d.stop(), 0) << d.log().substr(0, 4000);
  can.wait_quiet();
  const auto total_s = std::chrono::duration<double>(Clock::now() - started).count();

  const auto stats = read_json(dir_ / "stats.json");
  const auto& dec = stats["decoder"];
  const auto u64 = [](const nlohmann::json& j) { return j.get<std::uint64_t>(); };

  // The summary first: a failure below then has the figures beside it.
  std::printf(
      "soak: seed %" PRIu32 ", %.1f s, %" PRIu64 " frames written (%" PRIu64 " bytes), %" PRIu64
      " intact, %" PRIu64 " damaged, %" PRIu64 " counter values skipped, %" PRIu64
      " noise bytes, %" PRIu64 " intact frames in hot-unplug windows of which %" PRIu64 " lost\n",
      seed_, total_s, ledger.frames_written, ledger.bytes_written, ledger.intact, ledger.damaged,
      ledger.skipped, ledger.noise_bytes, ledger.window_frames, ledger.window_lost);
  std::printf("soak: serial faults:");
  for (std::size_t k = 0; k < ledger.serial_counts.size(); ++k) {
    std::printf(" %s %" PRIu64 ";", kSerialFaultNames[k], ledger.serial_counts[k]);
  }
  std::printf("\nsoak: other faults:");
  for (std::size_t k = 0; k < other_counts_.size(); ++k) {
    std::printf(" %s %" PRIu64 ";", kOtherFaultNames[k], other_counts_[k]);
  }
  std::printf("\nsoak: gateway: %s\n", stats.dump().c_str());
  std::printf("soak: CAN arrived %" PRIu64 " (rate %" PRIu64 "), reader drops %" PRIu32
              "; Modbus answers %" PRIu64 " (poller answers %" PRIu64 ", %" PRIu64
              " of them while a client stalled), gateway says %s requests, %s exceptions\n",
              can.total(), can.rate(), can.reader_drops(), answers, poll_answers_.load(),
              stalled_polls_, modbus_requests ? std::to_string(*modbus_requests).c_str() : "?",
              modbus_exceptions ? std::to_string(*modbus_exceptions).c_str() : "?");
  std::printf("soak: VmRSS every %lld s after warm-up (KiB):",
              static_cast<long long>(kRssSamplePeriod.count()));
  for (long v : rss_series_kib) std::printf(" %ld", v);
  std::printf("\n");
  std::printf("soak: VmRSS %ld KiB after warm-up, %ld KiB at the end (%+ld KiB over %.0f s)\n",
              rss_warm_kib, rss_end_kib, rss_end_kib - rss_warm_kib,
              std::chrono::duration<double>(Clock::now() - warm_at).count());
  std::fflush(stdout);

  // Serial: every intact frame outside the unplug windows decoded; the losses are exactly the
  // injected ones.
  EXPECT_EQ(u64(dec["good_frames"]), ledger.intact - ledger.window_lost) << "seed " << seed_;
  EXPECT_EQ(u64(dec["lost_frames"]), ledger.expected_lost())
      << "seed " << seed_ << last_events(ledger);
  EXPECT_EQ(u64(stats["samples"]), u64(dec["good_frames"]));
  EXPECT_EQ(u64(stats["rate_frames"]), u64(dec["good_frames"]));
  EXPECT_EQ(u64(stats["serial_opens"]), 1 + ledger.serial_counts[5] + ledger.serial_counts[6]);
  EXPECT_EQ(u64(stats["serial_losses"]), ledger.serial_counts[5] + ledger.serial_counts[6]);

  // CAN: nothing the gateway counts as sent vanished; every rate frame that did not arrive was
  // counted as dropped; drops only with CAN faults.
  const std::uint64_t sent = u64(stats["can_frames_sent"]);
  const std::uint64_t dropped = u64(stats["can_frames_dropped"]);
  EXPECT_EQ(can.total() + can.reader_drops(), sent);
  EXPECT_LE(can.rate(), u64(stats["rate_frames"]));
  EXPECT_LE(u64(stats["rate_frames"]) - std::min(can.rate(), u64(stats["rate_frames"])),
            dropped + can.reader_drops());
  if (can_faults_ == 0) {
    EXPECT_EQ(dropped, 0U);
  }

  // Modbus: every poll answered; the gateway's count is the answers the clients got (the read
  // of modbus_requests itself may or may not be in it).
  for (std::size_t c = 0; c < poll_failures.size(); ++c) {
    EXPECT_EQ(poll_failures[c].load(), 0U) << "poller " << c;
  }
  if (modbus_requests) {
    const auto low = static_cast<std::uint32_t>(answers);
    EXPECT_TRUE(*modbus_requests == low || *modbus_requests == low + 1)
        << *modbus_requests << " vs " << answers;
  }
  if (modbus_exceptions) {
    EXPECT_EQ(*modbus_exceptions, 0U);
  }
  EXPECT_EQ(u64(stats["model_generation"]), 1U + static_cast<unsigned>(good_reloads_));
  EXPECT_EQ(u64(stats["model_rejections"]), static_cast<std::uint64_t>(bad_reloads_));

  // Memory.
  ASSERT_GT(rss_warm_kib, 0);
  ASSERT_GT(rss_end_kib, 0);
  EXPECT_LT(rss_end_kib - rss_warm_kib, kRssGrowthBoundKiB);
}

}  // namespace
}  // namespace gyrogate::testing

// --soak SECONDS and --seed N (or GYROGATE_SOAK_SECONDS, GYROGATE_SOAK_SEED) are taken out of
// the arguments before GoogleTest sees them.
int main(int argc, char** argv) {
  using gyrogate::testing::g_seed;
  using gyrogate::testing::g_soak_seconds;
  const auto parse_seconds = [](const char* text) {
    char* end = nullptr;
    const double s = std::strtod(text, &end);
    if (end == text || *end != '\0' || !(s > 0.0)) {
      std::fprintf(stderr, "soak: '%s' is not a positive number of seconds\n", text);
      std::exit(2);
    }
    return s;
  };
  const auto parse_seed = [](const char* text) {
    char* end = nullptr;
    const unsigned long v = std::strtoul(text, &end, 10);
    if (end == text || *end != '\0' || v > 0xFFFFFFFFUL) {
      std::fprintf(stderr, "soak: '%s' is not a seed (0..4294967295)\n", text);
      std::exit(2);
    }
    return static_cast<std::uint32_t>(v);
  };
  if (const char* s = std::getenv("GYROGATE_SOAK_SECONDS"); s && *s)
    g_soak_seconds = parse_seconds(s);
  if (const char* s = std::getenv("GYROGATE_SOAK_SEED"); s && *s) g_seed = parse_seed(s);
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--soak" || a == "--seed") && i + 1 >= argc) {
      std::fprintf(stderr, "soak: %s needs a value\n", a.c_str());
      return 2;
    }
    if (a == "--soak") {
      g_soak_seconds = parse_seconds(argv[++i]);
    } else if (a == "--seed") {
      g_seed = parse_seed(argv[++i]);
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
