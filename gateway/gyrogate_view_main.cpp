// gyrogate-view: a live view of what the gateway publishes, read back the way a servo controller
// reads it: rate, z rate, aux, heartbeat and error frames from a CAN interface and, optionally, the
// input registers over Modbus TCP. Prints one line per interval and a summary at the end.
//
//   gyrogate-view --can-interface vcan0 [--config gyrogate.toml] [--modbus 127.0.0.1:1502]
//                 [--seconds 10] [--interval-ms 500]
//
// Exit code 0 when compensated rate frames arrived on CAN (and, with --modbus, at least one
// Modbus read returned compensated values); 1 otherwise or on an error (the message says which);
// 2 for usage. The last line is the verdict ("verdict: compensated rates arrived on ...").
#include <modbus/modbus.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "config/settings.hpp"
#include "config/settings_file.hpp"
#include "gateway/can_frame_bytes.hpp"
#include "gateway/can_monitor.hpp"
#include "gateway/can_socket.hpp"
#include "posix/descriptor_io.hpp"
#include "protocol/modbus_register_map.hpp"
#include "protocol/modbus_word_order.hpp"

namespace {

using namespace gyrogate;
using Clock = std::chrono::steady_clock;

int fail(const std::string& message) {
  std::fprintf(stderr, "gyrogate-view: error: %s\n", message.c_str());
  return 1;
}

// The published and raw rates as the Modbus input registers hold them.
struct ModbusRates {
  double rate_x_dps = NAN, rate_y_dps = NAN, raw_x_dps = NAN, raw_y_dps = NAN;
  double rate_z_dps = NAN, raw_z_dps = NAN;  // NaN when the gyro sends no z
  std::uint16_t status = 0;
  std::uint16_t compensated_axes = 0;
};

// A libmodbus TCP client (owns the modbus_t; closed and freed once).
class ModbusReader {
 public:
  static std::optional<ModbusReader> connect(const std::string& host, int port,
                                             protocol::ModbusWordOrder order, std::string* error) {
    modbus_t* ctx = modbus_new_tcp(host.c_str(), port);
    if (ctx == nullptr) {
      *error = "modbus_new_tcp(" + host + ":" + std::to_string(port) + ") failed";
      return std::nullopt;
    }
    modbus_set_response_timeout(ctx, 0, 200'000);
    if (modbus_connect(ctx) != 0) {
      *error = "Modbus TCP " + host + ":" + std::to_string(port) + ": " + modbus_strerror(errno);
      modbus_free(ctx);
      return std::nullopt;
    }
    return ModbusReader(ctx, order);
  }
  ModbusReader(ModbusReader&& o) noexcept
      : ctx_(std::exchange(o.ctx_, nullptr)), order_(o.order_) {}
  ModbusReader& operator=(ModbusReader&& o) noexcept {
    std::swap(ctx_, o.ctx_);
    order_ = o.order_;
    return *this;
  }
  ~ModbusReader() {
    if (ctx_ != nullptr) {
      modbus_close(ctx_);
      modbus_free(ctx_);
    }
  }

  std::optional<ModbusRates> read() {
    using protocol::ModbusTable;
    const auto* first = protocol::find_modbus_register(ModbusTable::kInputRegisters, "rate_x_dps");
    const auto* status = protocol::find_modbus_register(ModbusTable::kInputRegisters, "status");
    const auto* z = protocol::find_modbus_register(ModbusTable::kInputRegisters, "rate_z_dps");
    if (first == nullptr || status == nullptr || z == nullptr) return std::nullopt;
    std::uint16_t regs[8] = {};
    std::uint16_t st = 0;
    std::uint16_t zr[6] = {};  // rate_z, raw_rate_z, rate_axes, compensated_axes
    if (modbus_read_input_registers(ctx_, first->address, 8, regs) != 8) return std::nullopt;
    if (modbus_read_input_registers(ctx_, status->address, 1, &st) != 1) return std::nullopt;
    if (modbus_read_input_registers(ctx_, z->address, 6, zr) != 6) return std::nullopt;
    ModbusRates r;
    r.rate_x_dps = protocol::decode_modbus_float32(regs[0], regs[1], order_);
    r.rate_y_dps = protocol::decode_modbus_float32(regs[2], regs[3], order_);
    r.raw_x_dps = protocol::decode_modbus_float32(regs[4], regs[5], order_);
    r.raw_y_dps = protocol::decode_modbus_float32(regs[6], regs[7], order_);
    r.rate_z_dps = protocol::decode_modbus_float32(zr[0], zr[1], order_);
    r.raw_z_dps = protocol::decode_modbus_float32(zr[2], zr[3], order_);
    r.compensated_axes = zr[5];
    r.status = st;
    return r;
  }

 private:
  ModbusReader(modbus_t* ctx, protocol::ModbusWordOrder order) : ctx_(ctx), order_(order) {}
  modbus_t* ctx_;
  protocol::ModbusWordOrder order_;
};

// The settings of --config PATH, or the defaults without one.
Expected<config::Settings> read_settings(const std::string& path) {
  if (path.empty()) return config::Settings{};
  return config::load_settings_file(path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gyrogate-view: live view of the gateway's CAN (and Modbus) output"};
  std::string interface, config_path, modbus;
  double seconds = 10.0;
  int interval_ms = 500;
  app.add_option("--can-interface", interface,
                 "CAN interface to listen on (default: the config's can.interface, else can0)");
  app.add_option("-c,--config", config_path, "the gateway's settings (CAN ids, word order)")
      ->check(CLI::ExistingFile);
  app.add_option("--modbus", modbus, "also read the input registers from HOST:PORT (TCP)");
  app.add_option("--seconds", seconds, "how long to watch")->check(CLI::Range(0.1, 86400.0));
  app.add_option("--interval-ms", interval_ms, "time between lines")->check(CLI::Range(50, 60000));
  CLI11_PARSE(app, argc, argv);

  auto settings = read_settings(config_path);
  if (!settings) return fail(settings.error().message());
  const protocol::CanLayout layout = config::can_layout(settings.value().can);
  if (interface.empty()) interface = settings.value().can.interface;

  gateway::CanSocketOptions options;
  options.can_fd = settings.value().can.fd;
  options.receive_buffer_bytes = 8 << 20;  // a descheduled viewer loses no frame
  options.report_drops = true;
  auto socket = gateway::CanSocket::open(interface, options);
  if (!socket) return fail(socket.error().message());

  std::optional<ModbusReader> reader;
  if (!modbus.empty()) {
    const auto colon = modbus.rfind(':');
    if (colon == std::string::npos)
      return fail("--modbus: expected HOST:PORT, got '" + modbus + "'");
    std::string error;
    const int port = std::atoi(modbus.c_str() + colon + 1);
    // The gateway may still be starting: retry for a few seconds.
    for (int attempt = 0; attempt < 50 && !reader; ++attempt) {
      reader = ModbusReader::connect(modbus.substr(0, colon), port,
                                     settings.value().modbus.word_order, &error);
      if (!reader) posix::pause_for(std::chrono::milliseconds(100));
    }
    if (!reader) return fail(error);
  }

  gateway::CanMonitor monitor(layout);
  std::uint64_t modbus_reads = 0, modbus_compensated = 0, modbus_failures = 0;
  std::uint64_t modbus_compensated_z = 0;  // reads whose z was a model's output
  std::uint32_t viewer_drops = 0;          // frames this viewer's own socket dropped
  std::optional<ModbusRates> last_modbus;
  std::printf("%7s  %11s %11s  %11s %11s  %11s %11s  %11s %11s  %6s %4s %6s\n", "t [s]", "raw x",
              "CAN x", "raw y", "CAN y", "raw z", "CAN z", "Modbus x", "Modbus z", "fr/s", "cnt",
              "status");
  const auto start = Clock::now();
  const auto end =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  auto next_line = start + std::chrono::milliseconds(interval_ms);
  std::uint64_t frames_at_last_line = 0;
  while (Clock::now() < end) {
    const auto now = Clock::now();
    const int wait_ms = static_cast<int>(std::max<long long>(
        0, std::chrono::duration_cast<std::chrono::milliseconds>(next_line - now).count()));
    if (posix::poll_one(socket.value().fd(), POLLIN, std::chrono::milliseconds(wait_ms)).ready >
        0) {
      for (int i = 0; i < 256; ++i) {
        canfd_frame f{};
        const auto r = socket.value().receive(f);
        if (!r.ok()) break;
        if (r.dropped_frames_total) viewer_drops = *r.dropped_frames_total;
        monitor.on_frame(gateway::from_canfd_frame(f));
      }
    }
    if (Clock::now() < next_line) continue;
    next_line += std::chrono::milliseconds(interval_ms);
    if (reader) {
      if (auto r = reader->read()) {
        last_modbus = r;
        ++modbus_reads;
        constexpr std::uint16_t kOn =
            protocol::kCanStatusModelLoaded | protocol::kCanStatusCompensationOn;
        if ((r->status & kOn) == kOn) ++modbus_compensated;
        if ((r->compensated_axes & 4U) != 0) ++modbus_compensated_z;
      } else {
        ++modbus_failures;
      }
    }
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    const double rate_hz =
        static_cast<double>(monitor.rate_frames() - frames_at_last_line) * 1000.0 / interval_ms;
    frames_at_last_line = monitor.rate_frames();
    const auto& r = monitor.rate();
    const auto& a = monitor.aux();
    const auto& z = monitor.rate_z();
    std::printf(
        "%7.2f  %11.5f %11.5f  %11.5f %11.5f  %11.5f %11.5f  %11.5f %11.5f  %6.0f %4d   0x%02X\n",
        t, a ? a->raw_rate_x_dps : NAN, r ? r->rate_x_dps : NAN, a ? a->raw_rate_y_dps : NAN,
        r ? r->rate_y_dps : NAN, z ? z->raw_rate_z_dps : NAN, z ? z->rate_z_dps : NAN,
        last_modbus ? last_modbus->rate_x_dps : NAN, last_modbus ? last_modbus->rate_z_dps : NAN,
        rate_hz, r ? r->counter : -1, r ? r->status : 0);
    std::fflush(stdout);
  }

  std::printf(
      "\nCAN %s: %llu rate frames (%llu compensated, %llu missing by the counter, %u dropped "
      "by this viewer), %llu aux, %llu heartbeats, %llu error frames\n",
      interface.c_str(), static_cast<unsigned long long>(monitor.rate_frames()),
      static_cast<unsigned long long>(monitor.compensated_frames()),
      static_cast<unsigned long long>(monitor.counter_gaps()), viewer_drops,
      static_cast<unsigned long long>(monitor.aux_frames()),
      static_cast<unsigned long long>(monitor.heartbeats()),
      static_cast<unsigned long long>(monitor.error_frames()));
  if (monitor.rate_z_frames() > 0) {
    std::printf("CAN %s: %llu z frames (%llu compensated, %llu not paired with their rate frame)\n",
                interface.c_str(), static_cast<unsigned long long>(monitor.rate_z_frames()),
                static_cast<unsigned long long>(monitor.compensated_z_frames()),
                static_cast<unsigned long long>(monitor.unpaired_z_frames()));
  }
  if (reader) {
    std::printf(
        "Modbus %s: %llu reads (%llu compensated, %llu with z compensated), %llu failed%s\n",
        modbus.c_str(), static_cast<unsigned long long>(modbus_reads),
        static_cast<unsigned long long>(modbus_compensated),
        static_cast<unsigned long long>(modbus_compensated_z),
        static_cast<unsigned long long>(modbus_failures), last_modbus ? "" : " (no value read)");
  }
  // The verdict, one line (./run demo's summary and CI's newcomer check read it).
  const bool can_ok = monitor.compensated_frames() > 0;
  const bool modbus_ok = !reader || modbus_compensated > 0;
  if (can_ok && modbus_ok) {
    std::printf("verdict: compensated rates arrived on CAN (%llu frames)%s\n",
                static_cast<unsigned long long>(monitor.compensated_frames()),
                reader
                    ? (" and on Modbus (" + std::to_string(modbus_compensated) + " reads)").c_str()
                    : "");
  } else {
    std::printf("verdict: FAILED:%s%s\n",
                can_ok ? "" : (" no compensated rate frame arrived on " + interface).c_str(),
                modbus_ok ? "" : " no compensated value was read over Modbus");
  }
  return can_ok && modbus_ok ? 0 : 1;
}
