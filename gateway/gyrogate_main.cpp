// gyrogate: the gateway daemon. Reads a gyro's frames from a serial device, compensates each
// axis with the model file from gyrocal, and publishes the corrected rates on SocketCAN.
//
//   gyrogate --config /etc/gyrogate/gyrogate.toml [overrides...]
//   gyrogate --print-dbc | --print-eds | --print-register-map | --print-config | --check-config
//
// Exit codes: 0 after SIGTERM / SIGINT (clean shutdown) or a --print / --check action;
// 1 when the configuration is invalid or the daemon cannot start (the message says what and
// where); 2 for command-line usage errors.
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "config/canopen_objects.hpp"
#include "config/identity.hpp"
#include "config/settings.hpp"
#include "config/settings_file.hpp"
#include "gateway/control_mailbox.hpp"
#include "gateway/gateway.hpp"
#include "gateway/log_level.hpp"
#include "gateway/modbus_server.hpp"
#include "posix/signal_fd.hpp"
#include "posix/systemd_notify.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/canopen_object_dictionary.hpp"
#include "protocol/frame_presets.hpp"
#include "protocol/modbus_register_map.hpp"

namespace {

using namespace gyrogate;

int fail(const std::string& message) {
  std::fprintf(stderr, "gyrogate: error: %s\n", message.c_str());
  return 1;
}

constexpr std::array kModes = {config::CanTxMode::kEverySample, config::CanTxMode::kDecimated,
                               config::CanTxMode::kAveraged, config::CanTxMode::kSync};
constexpr std::array kLevels = {config::LogLevel::kTrace, config::LogLevel::kDebug,
                                config::LogLevel::kInfo,  config::LogLevel::kWarn,
                                config::LogLevel::kError, config::LogLevel::kCritical,
                                config::LogLevel::kOff};

template <typename Enum, std::size_t N>
std::vector<std::string> names(const std::array<Enum, N>& all) {
  std::vector<std::string> out;
  for (const Enum e : all) out.emplace_back(config::to_string(e));
  return out;
}

// The value called `name` (already checked to be one of names(all)).
template <typename Enum, std::size_t N>
Enum from_name(const std::array<Enum, N>& all, const std::string& name) {
  for (const Enum e : all) {
    if (config::to_string(e) == name) return e;
  }
  return all[0];
}

// The settings of --config PATH, or the defaults without one.
Expected<config::Settings> read_settings(const std::string& path) {
  if (path.empty()) return config::Settings{};
  return config::load_settings_file(path);
}

// processing_time_ns is all 0 with "measured": false unless --measure-processing-time.
nlohmann::json stats_json(const gateway::GatewaySnapshot& s,
                          const gateway::LatencyHistogram& processing, bool measured) {
  const auto& d = s.decoder;
  return {
      {"processing_time_ns",
       {{"measured", measured},
        {"reads", processing.count()},
        {"p50", processing.percentile_ns(0.5)},
        {"p99", processing.percentile_ns(0.99)},
        {"p999", processing.percentile_ns(0.999)},
        {"max", processing.max_ns()}}},
      {"decoder",
       {{"bytes_fed", d.bytes_fed},
        {"good_frames", d.good_frames},
        {"bytes_skipped", d.bytes_skipped},
        {"lost_frames", d.lost_frames},
        {"bad_checksums", d.bad_checksums},
        {"bad_trailers", d.bad_trailers},
        {"bad_values", d.bad_values},
        {"false_syncs", d.false_syncs}}},
      {"samples", s.samples},
      {"rate_frames", s.rate_frames},
      {"out_of_envelope_samples", s.out_of_envelope_samples},
      {"can_frames_sent", s.can_frames_sent},
      {"can_frames_dropped", s.can_frames_dropped},
      {"can_queue_full_drops", s.can_queue_full_drops},
      {"can_bus_load_permille", s.can_bus_load_permille},
      {"serial_opens", s.serial_opens},
      {"serial_losses", s.serial_losses},
      {"sync_frames", s.sync_frames},
      {"recorded_rows", s.recorded_rows},
      {"recording_dropped_rows", s.recording_dropped},
      {"model_generation", s.model_generation},
      {"model_rejections", s.model_rejections},
      {"model_identity", std::string(s.model_identity.data())},
      {"fault_events", s.fault_events},
      {"status_bits", s.status_bits},
      {"uptime_s", s.uptime_s},
  };
}

}  // namespace

int main(int argc, char** argv) {
  const auto program_start = std::chrono::steady_clock::now();
  CLI::App app{
      "gyrogate: reads a MEMS gyro's frames from a serial port, compensates each axis with a "
      "gyrocal model file, and publishes the corrected rates on SocketCAN.\n"
      "Signals: SIGHUP reloads the model file, SIGTERM/SIGINT stop cleanly (exit 0)."};
  std::string config_path;
  app.add_option("-c,--config", config_path,
                 "TOML settings file (config/gyrogate.toml shows "
                 "every key); without it the defaults apply")
      ->check(CLI::ExistingFile);

  // Overrides of single settings, applied after the file and validated with it.
  std::optional<std::string> device, frame_preset, model_path, can_interface, record_path;
  std::optional<std::uint32_t> baud, decimation;
  std::optional<std::string> mode, log_level;
  bool no_compensation = false, no_modbus = false;
  std::optional<std::uint16_t> modbus_port;
  std::optional<int> node_id;
  int rt_priority = 0;
  app.add_option("--device", device, "serial.device: the gyro's tty");
  app.add_option("--baud", baud, "serial.baud: bit rate");
  app.add_option("--frame-preset", frame_preset, "frame.preset: gyro datagram format")
      ->check(CLI::IsMember(std::vector<std::string>(protocol::frame_preset_names().begin(),
                                                     protocol::frame_preset_names().end())));
  app.add_option("--model", model_path, "model.path: model file from gyrocal train");
  app.add_flag("--no-compensation", no_compensation, "model.compensation = false");
  app.add_option("--can-interface", can_interface, "can.interface, e.g. can0, vcan0");
  app.add_option("--can-mode", mode, "can.mode")->check(CLI::IsMember(names(kModes)));
  app.add_option("--node-id", node_id,
                 "can.node_id: the CANopen node id (1-127); the CAN ids not set in the file "
                 "follow it (0x180 / 0x280 / 0x700 / 0x080 / 0x480 + node id)")
      ->check(CLI::Range(1, 127));
  app.add_option("--modbus-port", modbus_port, "modbus.tcp_port: Modbus TCP port");
  app.add_option("--realtime-priority", rt_priority,
                 "run the serial-to-CAN thread (it also obeys NMT and answers SYNC) with "
                 "SCHED_FIFO at this priority and the control thread (SDO, heartbeat) one below "
                 "(1-99; needs "
                 "CAP_SYS_NICE, e.g. systemd's CPUSchedulingPolicy or root); 0 = normal")
      ->check(CLI::Range(0, 99));
  app.add_flag("--no-modbus", no_modbus,
               "modbus.tcp_enabled = false and no RTU port: no Modbus server");
  app.add_option("--decimation", decimation, "can.decimation: N of decimated / averaged");
  app.add_option("--record", record_path, "record.path: write decoded raw samples to this CSV");
  app.add_option("--log-level", log_level, "log.level")->check(CLI::IsMember(names(kLevels)));

  bool print_eds = false;
  app.add_flag("--print-eds", print_eds,
               "print the CANopen EDS file of the configured node and exit (config/gyrogate.eds "
               "is the default settings')");
  bool print_dbc = false, print_config = false, check_config = false, print_map = false;
  std::string stats_path;
  app.add_flag("--print-dbc", print_dbc,
               "print the DBC file of the configured CAN layout and exit (config/gyrogate.dbc "
               "is the default layout's)");
  app.add_flag("--print-register-map", print_map,
               "print the Modbus register map (Markdown, as in docs/register-map.md) and exit");
  app.add_flag("--print-config", print_config,
               "print the effective settings (file + overrides) as TOML and exit");
  app.add_flag("--check-config", check_config, "validate the settings and exit");
  app.add_option("--stats-json", stats_path,
                 "at shutdown, write the counters (frames, CAN, faults) as JSON to this file");
  bool measure_processing = false;
  app.add_flag("--measure-processing-time", measure_processing,
               "time every serial read's processing (read returned -> last CAN send returned) "
               "for --stats-json: two clock reads per read");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  auto loaded = read_settings(config_path);
  if (!loaded) return fail(loaded.error().message());
  config::Settings settings = std::move(loaded).value();
  if (device) settings.serial.device = *device;
  if (baud) settings.serial.baud = *baud;
  if (frame_preset) {
    settings.frame.preset = *frame_preset;
    settings.frame.layout.reset();
  }
  if (model_path) settings.model.path = *model_path;
  if (no_compensation) settings.model.compensation = false;
  if (can_interface) settings.can.interface = *can_interface;
  if (node_id) config::set_node_id(settings, static_cast<std::uint8_t>(*node_id));
  if (mode) settings.can.mode = from_name(kModes, *mode);
  if (decimation) settings.can.decimation = *decimation;
  if (modbus_port) settings.modbus.tcp_port = *modbus_port;
  if (no_modbus) {
    settings.modbus.tcp_enabled = false;
    settings.modbus.rtu.device.clear();
  }
  if (record_path) settings.record.path = *record_path;
  if (log_level) settings.log.level = from_name(kLevels, *log_level);
  if (Status s = config::validate_settings(settings); !s) {
    return fail(s.error().message() + " (settings from " +
                (config_path.empty() ? std::string("the defaults") : config_path) +
                " and the command line)");
  }

  if (print_map) {
    std::cout << protocol::generate_register_map_markdown();
    return 0;
  }
  if (print_eds) {
    std::cout << protocol::generate_eds(
        protocol::make_gateway_object_dictionary(config::canopen_object_params(settings)),
        config::device_identity(settings.identity));
    return 0;
  }
  if (print_dbc) {
    std::cout << protocol::generate_dbc(config::can_layout(settings.can));
    return 0;
  }
  if (print_config) {
    std::cout << config::to_toml(settings);
    return 0;
  }
  if (check_config) {
    std::cout << "gyrogate: settings are valid\n";
    return 0;
  }

  auto logger = spdlog::stderr_color_mt("gyrogate");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");
  spdlog::set_level(gateway::spdlog_level(settings.log.level));

  // Before any thread starts: every thread inherits the blocked mask.
  auto signals = posix::SignalFd::block({SIGTERM, SIGINT, SIGHUP});
  if (!signals) return fail(signals.error().message());
  std::signal(SIGPIPE, SIG_IGN);

  // Destroyed in reverse: the Modbus server (which reads the gateway's snapshot and posts to the
  // mailbox) goes first.
  auto mailbox = gateway::ControlMailbox::create();
  if (!mailbox) return fail(mailbox.error().message());
  gateway::GatewayOptions gateway_options;
  gateway_options.measure_processing_time = measure_processing;
  gateway_options.realtime_priority = rt_priority;
  gateway_options.program_start = program_start;
  gateway_options.config_path = config_path;
  // Type=notify (config/gyrogate.service): READY=1, WATCHDOG=1 on $NOTIFY_SOCKET.
  auto notifier = posix::SystemdNotifier::from_environment();
  if (!notifier) {
    spdlog::warn("{}: no notifications to the service manager", notifier.error().message());
    notifier = posix::SystemdNotifier{};
  }
  gateway_options.notifier = &notifier.value();
  auto gw = gateway::Gateway::create(settings, std::move(signals).value(), gateway_options);
  if (!gw) return fail(gw.error().message());
  if (Status s = gw.value()->attach_control(*mailbox.value()); !s) {
    return fail(s.error().message());
  }
  std::unique_ptr<gateway::ModbusServer> modbus;
  if (settings.modbus.tcp_enabled || !settings.modbus.rtu.device.empty()) {
    // "save configuration" writes the running settings (the file's plus the command line's) back
    // to the file they came from; without --config there is no file and saving is refused.
    auto server = gateway::ModbusServer::start(
        settings, config_path, [g = gw.value().get()] { return g->snapshot(); }, *mailbox.value());
    if (!server) return fail(server.error().message());
    modbus = std::move(server).value();
  }
  spdlog::info("gyrogate started: {} on {} ({}), CAN {} mode {}",
               settings.frame.layout ? settings.frame.layout->name : settings.frame.preset,
               settings.serial.device, settings.serial.baud, settings.can.interface,
               config::to_string(settings.can.mode));
  const Status result = gw.value()->run();
  if (modbus) modbus->stop();
  if (!stats_path.empty()) {
    std::ofstream out(stats_path, std::ios::trunc);
    out << stats_json(gw.value()->snapshot(), gw.value()->processing_time(), measure_processing)
               .dump(2)
        << "\n";
    if (!out) spdlog::error("cannot write {}", stats_path);
  }
  if (!result) return fail(result.error().message());
  return 0;
}
