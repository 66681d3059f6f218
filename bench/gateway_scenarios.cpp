#include "bench/gateway_scenarios.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "bench/can_arrivals.hpp"
#include "bench/clock_ns.hpp"
#include "bench/distribution.hpp"
#include "bench/gyro_feeder.hpp"
#include "bench/modbus_load.hpp"
#include "bench/proc_usage.hpp"
#include "config/settings.hpp"
#include "model/elm.hpp"
#include "model/model_file.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"
#include "posix/logged_child.hpp"
#include "posix/pty_pair.hpp"
#include "posix/unique_fd.hpp"
#include "protocol/can_layout.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::bench {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Input registers read by the Modbus client: rate_x_dps, float32 (protocol/modbus_register_map).
constexpr int kModbusAddress = 10;
constexpr int kModbusCount = 2;
constexpr std::size_t kFlatOutChunkFrames = 256;

double round_to(double v, int decimals) {
  const double f = std::pow(10.0, decimals);
  return std::round(v * f) / f;
}

std::string log_tail(const std::string& log, std::size_t lines = 12) {
  std::size_t at = log.size();
  for (std::size_t n = 0; n <= lines && at > 0; ++n) {
    at = log.rfind('\n', at - 1);
    if (at == std::string::npos) return log;
  }
  return log.substr(at + 1);
}

Error program_error(const std::string& what, const posix::LoggedChild& p) {
  return Error{what, "log tail:\n" + log_tail(p.log())};
}

std::uint16_t free_tcp_port() {
  posix::UniqueFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return 1502;
  socklen_t length = sizeof addr;
  if (::getsockname(fd.get(), reinterpret_cast<sockaddr*>(&addr), &length) != 0) return 1502;
  return ntohs(addr.sin_port);
}

Expected<posix::PtyPair> open_pty(const fs::path& link) {
  posix::PtyPairOptions o;
  o.link_path = link.string();
  return posix::PtyPair::open(o);
}

// Waits until the reader of the pty's slave has read every byte written so far: the slave's
// input queue (FIONREAD on a descriptor of our own) stays empty for 50 ms.
Status wait_drained(const posix::PtyPair& pty, std::chrono::milliseconds limit) {
  posix::UniqueFd fd(
      ::open(pty.slave_path().c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid()) return Error{pty.slave_path(), "cannot be opened to watch its input queue"};
  const auto end = std::chrono::steady_clock::now() + limit;
  int empty_polls = 0;
  while (empty_polls < 10) {
    if (std::chrono::steady_clock::now() > end) {
      return Error{pty.slave_path(), "the gateway did not read everything within the limit"};
    }
    int pending = 0;
    ::ioctl(fd.get(), FIONREAD, &pending);
    empty_polls = pending == 0 ? empty_polls + 1 : 0;
    std::this_thread::sleep_for(5ms);
  }
  return Done{};
}

json read_json_file(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return json::parse(s.str(), nullptr, /*allow_exceptions=*/false);
}

std::string kernel_release() {
  utsname u{};
  ::uname(&u);
  return u.release;
}

double thread_cpu_s() {
  rusage u{};
  ::getrusage(RUSAGE_THREAD, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// A started gyrogate and the file its --stats-json goes to. With `measure_processing_time` it
// times its own processing (--measure-processing-time: two clock reads per serial read, each a
// ~65-us system call inside User-Mode Linux): not in the latency runs, which measure the gateway
// as deployed.
struct Gateway {
  posix::LoggedChild process;
  fs::path stats;
  bool can_open = false;
};

Expected<Gateway> start_gateway(const BenchEnv& env, const fs::path& link, const std::string& tag,
                                std::uint16_t modbus_port, bool measure_processing_time,
                                const std::vector<std::string>& extra_args = {}) {
  const fs::path stats = env.work_dir / (tag + "-stats.json");
  const fs::path log = env.work_dir / (tag + ".log");
  std::error_code ec;
  fs::remove(stats, ec);
  fs::remove(log, ec);
  std::vector<std::string> argv = {
      env.gyrogate.string(),       "--device",        link.string(),     "--model",
      env.model.string(),          "--can-interface", env.can_interface, "--modbus-port",
      std::to_string(modbus_port), "--stats-json",    stats.string()};
  if (measure_processing_time) argv.push_back("--measure-processing-time");
  argv.insert(argv.end(), extra_args.begin(), extra_args.end());
  auto p = posix::LoggedChild::start(argv, log, {}, posix::LogMode::kAppend);
  if (!p) return p.error();
  Gateway g{std::move(p).value(), stats};
  if (!g.process.wait_for_log("serial device", env.start_limit)) {
    return program_error("gyrogate (" + tag + ") did not open the pty", g.process);
  }
  if (!g.process.wait_for_log("model loaded", 1s)) {
    return program_error("gyrogate (" + tag + ") did not load the model", g.process);
  }
  g.can_open = interface_exists(env.can_interface);
  if (g.can_open &&
      !g.process.wait_for_log("CAN interface " + env.can_interface + " open", env.start_limit)) {
    return program_error("gyrogate (" + tag + ") did not open " + env.can_interface, g.process);
  }
  return g;
}

// SIGTERM, exit code 0 and the --stats-json file, parsed.
Expected<json> stop_gateway(Gateway& g, const std::string& tag) {
  const auto code = g.process.stop(30s);
  if (!code || *code != 0)
    return program_error("gyrogate (" + tag + ") did not exit with 0", g.process);
  json stats = read_json_file(g.stats);
  if (stats.is_discarded()) return Error{g.stats.string(), "missing or not JSON"};
  return stats;
}

json processing_json(const json& stats) {
  const json& p = stats["processing_time_ns"];
  const auto us = [&](const char* key) { return p[key].get<double>() / 1000.0; };
  return {{"reads", p["reads"]},
          {"p50_us", us("p50")},
          {"p99_us", us("p99")},
          {"p999_us", us("p999")},
          {"max_us", us("max")},
          {"note",
           "gyrogate --stats-json: serial read() returned -> last CAN send of that read returned "
           "(steady clock), one value per read that produced samples; log-histogram bucket "
           "edges (<= 1.6 % high)"}};
}

std::uint64_t lost_total(const json& stats) {
  const json& d = stats["decoder"];
  return d["lost_frames"].get<std::uint64_t>() + d["bad_checksums"].get<std::uint64_t>() +
         d["bad_trailers"].get<std::uint64_t>() + d["bad_values"].get<std::uint64_t>();
}

json counters_json(const json& stats) {
  const json& d = stats["decoder"];
  return {{"good_frames", d["good_frames"]},
          {"lost_frames", d["lost_frames"]},
          {"bad_checksums", d["bad_checksums"]},
          {"bytes_skipped", d["bytes_skipped"]},
          {"rate_frames", stats["rate_frames"]},
          {"can_frames_sent", stats["can_frames_sent"]},
          {"can_frames_dropped", stats["can_frames_dropped"]}};
}

json modbus_json(const ModbusLoadResult& r) {
  json j = {{"reads", r.reads},
            {"errors", r.errors},
            {"elapsed_s", round_to(r.elapsed_s, 3)},
            {"reads_per_s", r.elapsed_s > 0 ? std::round(r.reads / r.elapsed_s) : 0.0},
            {"registers",
             "input 10..11 (rate_x_dps, float32), function 04, one libmodbus TCP "
             "client on 127.0.0.1, back to back"}};
  j["response"] = to_json(Distribution::from_histogram(r.response_ns));
  return j;
}

// ---- latency --------------------------------------------------------------------------------

// kGatewayModbusLoadFifo: the loaded gateway with --realtime-priority 50 (SCHED_FIFO for its
// serial thread only), the deployment answer to a busy Modbus side on one CPU.
enum class LatencyKind {
  kRelay,
  kRelayGatewayCalls,
  kGateway,
  kGatewayModbusLoad,
  kGatewayModbusLoadFifo
};

constexpr const char* kFifoPriority = "50";

bool modbus_loaded(LatencyKind kind) {
  return kind == LatencyKind::kGatewayModbusLoad || kind == LatencyKind::kGatewayModbusLoadFifo;
}

LatencyKind latency_kind(const std::string& name) {
  return name == "relay"                      ? LatencyKind::kRelay
         : name == "relay_gateway_calls"      ? LatencyKind::kRelayGatewayCalls
         : name == "gateway"                  ? LatencyKind::kGateway
         : name == "gateway_modbus_load_fifo" ? LatencyKind::kGatewayModbusLoadFifo
                                              : LatencyKind::kGatewayModbusLoad;
}

// One run of one program over one stream, before merging with the other rounds.
struct RunOutcome {
  LatencyMatch match;
  std::uint64_t frames_written = 0;
  std::uint32_t reader_drops = 0;
  gateway::LatencyHistogram feeder_late_ns;
  bool feeder_fifo = true;
  std::optional<json> stats;  // the gateway's --stats-json
  std::optional<ModbusLoadResult> modbus;
};

const char* run_name(LatencyKind kind) {
  return kind == LatencyKind::kRelay                   ? "relay"
         : kind == LatencyKind::kRelayGatewayCalls     ? "relay_gateway_calls"
         : kind == LatencyKind::kGateway               ? "gateway"
         : kind == LatencyKind::kGatewayModbusLoadFifo ? "gateway_modbus_load_fifo"
                                                       : "gateway_modbus_load";
}

Expected<RunOutcome> latency_run(const BenchEnv& env, LatencyKind kind,
                                 std::span<const std::uint8_t> stream,
                                 const LatencyOptions& options, double rate_hz) {
  const std::string tag = run_name(kind);
  const std::size_t frames = stream.size() / kStim300FrameBytes;
  const fs::path link = env.work_dir / ("gyro-" + tag);
  auto pty = open_pty(link);
  if (!pty) return pty.error();
  auto arrivals =
      CanArrivals::start(env.can_interface, protocol::kCanDefaultRateId, frames + 1024,
                         options.kernel_stamps ? ArrivalStamp::kKernel : ArrivalStamp::kUser);
  if (!arrivals) return arrivals.error();

  std::optional<posix::LoggedChild> relay;
  std::optional<Gateway> gw;
  const std::uint16_t port = free_tcp_port();
  if (kind == LatencyKind::kRelay || kind == LatencyKind::kRelayGatewayCalls) {
    std::vector<std::string> argv = {env.relay.string(), link.string(), env.can_interface};
    if (kind == LatencyKind::kRelayGatewayCalls) argv.insert(argv.begin() + 1, "--gateway-calls");
    auto p =
        posix::LoggedChild::start(argv, env.work_dir / (tag + ".log"), {}, posix::LogMode::kAppend);
    if (!p) return p.error();
    relay.emplace(std::move(p).value());
    if (!relay->wait_for_log("minimal_relay: ready", env.start_limit)) {
      return program_error("minimal_relay did not start", *relay);
    }
  } else {
    std::vector<std::string> extra;
    if (kind == LatencyKind::kGatewayModbusLoadFifo) extra = {"--realtime-priority", kFifoPriority};
    auto g = start_gateway(env, link, tag, port, /*measure_processing_time=*/false, extra);
    if (!g) return g.error();
    gw.emplace(std::move(g).value());
  }
  std::unique_ptr<ModbusLoad> modbus;
  if (modbus_loaded(kind)) {
    auto m = ModbusLoad::start(port, kModbusAddress, kModbusCount, options.modbus_client_nice);
    if (!m) return m.error();
    modbus = std::move(m).value();
    std::this_thread::sleep_for(200ms);  // the load is running before the first frame
  }

  std::atomic<bool> stop{false};
  PacedFeed feed;
  const clockid_t clock = options.kernel_stamps ? CLOCK_REALTIME : CLOCK_MONOTONIC;
  std::thread feeder([&] { feed = feed_paced(pty.value(), stream, rate_hz, clock, true, stop); });
  feeder.join();
  if (!feed.status) return feed.status.error();
  // The last frames' way through: wait while frames still arrive.
  std::uint64_t seen = arrivals.value()->received();
  for (auto quiet = 0ms; seen < feed.written_ns.size() && quiet < 3000ms;) {
    std::this_thread::sleep_for(50ms);
    const std::uint64_t now = arrivals.value()->received();
    quiet = now == seen ? quiet + 50ms : 0ms;
    seen = now;
  }
  if (modbus) modbus->stop();
  arrivals.value()->stop();

  RunOutcome out;
  if (relay) {
    const auto code = relay->stop(30s);
    if (!code || *code != 0) return program_error("minimal_relay did not exit with 0", *relay);
  } else {
    auto stats = stop_gateway(*gw, tag);
    if (!stats) return stats.error();
    out.stats = std::move(stats).value();
  }
  out.match = match_arrivals(feed.written_ns, arrivals.value()->arrivals());
  out.frames_written = feed.written_ns.size();
  out.reader_drops = arrivals.value()->reader_drops();
  out.feeder_late_ns = feed.late_ns;
  out.feeder_fifo = feed.realtime;
  if (modbus) out.modbus = modbus->result();
  return out;
}

// The rounds of one program, merged: latencies pooled, counts summed; the gateway's own
// processing time per round (its percentiles cannot be pooled) with the worst p99.
json merge_rounds(LatencyKind kind, const std::vector<RunOutcome>& rounds) {
  std::vector<std::int64_t> latencies;
  std::uint64_t written = 0, matched = 0, missing = 0, unexpected = 0, negative = 0, drops = 0;
  gateway::LatencyHistogram late;
  bool fifo = true;
  ModbusLoadResult modbus;
  json processing = json::array();
  json counters;
  double worst_p99 = 0, worst_p999 = 0, worst_max = 0;
  std::uint64_t reads = 0;
  std::vector<double> p50s;
  json round_p99 = json::array();
  std::vector<double> p99s;
  for (const RunOutcome& r : rounds) {
    const double p99 = to_json(Distribution::from_samples(r.match.latencies_ns))["p99_us"];
    round_p99.push_back(p99);
    p99s.push_back(p99);
    latencies.insert(latencies.end(), r.match.latencies_ns.begin(), r.match.latencies_ns.end());
    written += r.frames_written;
    matched += r.match.matched;
    missing += r.match.missing;
    unexpected += r.match.unexpected;
    negative += r.match.negative;
    drops += r.reader_drops;
    late.merge(r.feeder_late_ns);
    fifo = fifo && r.feeder_fifo;
    if (r.modbus) {
      modbus.reads += r.modbus->reads;
      modbus.errors += r.modbus->errors;
      modbus.elapsed_s += r.modbus->elapsed_s;
      modbus.response_ns.merge(r.modbus->response_ns);
    }
    if (r.stats && (*r.stats)["processing_time_ns"].value("measured", false)) {
      const json p = processing_json(*r.stats);
      worst_p99 = std::max(worst_p99, p["p99_us"].get<double>());
      worst_p999 = std::max(worst_p999, p["p999_us"].get<double>());
      worst_max = std::max(worst_max, p["max_us"].get<double>());
      reads += p["reads"].get<std::uint64_t>();
      p50s.push_back(p["p50_us"].get<double>());
      processing.push_back(
          {{"reads", p["reads"]}, {"p50_us", p["p50_us"]}, {"p99_us", p["p99_us"]}});
    }
    if (r.stats) {
      const json c = counters_json(*r.stats);
      if (counters.is_null()) {
        counters = c;
      } else {
        for (auto& [k, v] : counters.items())
          v = v.get<std::uint64_t>() + c[k].get<std::uint64_t>();
      }
    }
  }
  json out = {
      {"program", kind == LatencyKind::kRelay ? "minimal_relay (blocking read, one write(2) per "
                                                "18-byte chunk)"
                  : kind == LatencyKind::kRelayGatewayCalls
                      ? "minimal_relay --gateway-calls (epoll_wait, non-blocking read, clock, "
                        "write, clock: the system calls of gyrogate's former one-thread loop, "
                        "nothing else)"
                  : kind == LatencyKind::kGatewayModbusLoadFifo
                      ? "gyrogate --realtime-priority 50 (SCHED_FIFO serial thread)"
                      : "gyrogate"},
      {"latency", to_json(Distribution::from_samples(std::move(latencies)))},
      {"rounds", rounds.size()},
      {"frames_written", written},
      {"frames_matched", matched},
      {"frames_missing", missing},
      {"arrivals_unexpected", unexpected},
      {"arrivals_before_write_stamp", negative},
      {"reader_drops", drops},
      {"feeder_late", to_json(Distribution::from_histogram(late))},
      {"feeder_sched_fifo", fifo}};
  std::sort(p99s.begin(), p99s.end());
  out["latency"]["p99_us_per_round"] = round_p99;
  out["latency"]["p99_us_median_of_rounds"] = p99s[p99s.size() / 2];
  if (!counters.is_null()) out["counters"] = counters;
  if (!processing.empty()) {
    std::sort(p50s.begin(), p50s.end());
    out["processing"] = {{"reads", reads},
                         {"p50_us", p50s[p50s.size() / 2]},
                         {"p99_us", worst_p99},
                         {"p999_us", worst_p999},
                         {"max_us", worst_max},
                         {"per_round", processing},
                         {"note",
                          "gyrogate --stats-json per round; p50: the median round's; p99, "
                          "p99.9, max: the worst round's"}};
  }
  if (modbus_loaded(kind)) out["modbus"] = modbus_json(modbus);
  return out;
}

// The paper's improved activation (a = 2, b = 0.5, c = 1) on `data`.
Expected<model::ElmModel> train_improved_elm(const model::training::Dataset& data, int delay_taps,
                                             int hidden, double ridge, std::uint64_t seed) {
  model::InputLayout layout;
  layout.delay_taps = delay_taps;
  model::training::ElmSpec spec;
  spec.hidden_neurons = hidden;
  spec.activation = model::Activation::improved(2.0, 0.5, 1.0);
  spec.ridge = ridge;
  spec.seed = seed;
  return model::training::train_elm(data, layout, spec);
}

// Writes a model file of the axes x and y, each from train_axis(scale, bias_dps) for a synthetic
// gyro with that scale error and bias (x: 0.985 and +0.004 deg/s, y: 1.012 and -0.02 deg/s).
template <typename TrainAxis>
// A model file of the axes x, y (and z when `with_z`), each trained by train_axis on its own
// scale and bias.
Status write_axes_model(const fs::path& path, const TrainAxis& train_axis,
                        const std::string& method, bool with_z = false) {
  model::AxisModelFile file;
  std::vector<std::tuple<const char*, double, double>> axes = {{"x", 0.985, 0.004},
                                                               {"y", 1.012, -0.02}};
  if (with_z) axes.emplace_back("z", 0.993, 0.011);
  for (const auto& [name, scale, bias] : axes) {
    auto elm = train_axis(scale, bias);
    if (!elm) return elm.error();
    model::AxisModel a;
    a.axis = name;
    a.elm = std::move(elm).value();
    a.training.method = method;
    file.axes.push_back(std::move(a));
  }
  std::ofstream out(path, std::ios::trunc);
  out << model::to_json(file);
  if (!out) return Error{path.string(), "cannot be written"};
  return Done{};
}

}  // namespace

Status write_bench_model(const fs::path& path, bool with_z) {
  // The paper's shape: constant-rate runs, a gyro with scale error, bias and a small
  // non-linearity; one tap, 20 hidden neurons, the improved activation.
  const auto axis = [](double scale, double bias_dps) -> Expected<model::ElmModel> {
    const int n = 600;
    model::training::Dataset data;
    data.inputs.resize(n, 1);
    data.targets.resize(n);
    for (int i = 0; i < n; ++i) {
      const double reference = -60.0 + 120.0 * i / (n - 1);
      data.inputs(i, 0) = scale * reference + bias_dps + 0.0004 * reference * reference;
      data.targets(i) = reference;
    }
    return train_improved_elm(data, /*delay_taps=*/1, /*hidden=*/20, /*ridge=*/1e-8, /*seed=*/11);
  };
  return write_axes_model(path, axis, "gateway_bench: ELM L=20 k=1, synthetic", with_z);
}

bool interface_exists(const std::string& name) { return ::if_nametoindex(name.c_str()) != 0; }

Expected<json> run_latency(const BenchEnv& env, const LatencyOptions& options) {
  if (!interface_exists(env.can_interface)) {
    return Error{env.can_interface, "no such interface: the latency scenario needs CAN"};
  }
  json out = {
      {"environment", "CAN interface " + env.can_interface + ", kernel " + kernel_release()},
      {"stamps", options.kernel_stamps ? "kernel" : "user"},
      {"modbus_client_nice",
       options.modbus_client_nice ? json(*options.modbus_client_nice) : json(nullptr)},
      {"definition",
       options.kernel_stamps
           ? "CLOCK_REALTIME right after the write() of a frame's 18 bytes into the pty master "
             "returned (feeder thread under SCHED_FIFO) -> the kernel's receive time of its CAN "
             "frame at a separate CAN_RAW reader socket (SO_TIMESTAMPNS, CLOCK_REALTIME; 8 MiB "
             "receive buffer, drained every 10 ms); matched by the 8-bit counter in data byte 6"
           : "CLOCK_MONOTONIC right after the write() of a frame's 18 bytes into the pty master "
             "returned (feeder thread under SCHED_FIFO) -> CLOCK_MONOTONIC right after "
             "recvmsg() of its CAN frame returned in a dedicated reader thread (own CAN_RAW "
             "socket, 8 MiB receive buffer); matched by the 8-bit counter in data byte 6"}};
  for (const double rate_hz : options.rates_hz) {
    // The same duration at every rate: frames at the first rate, scaled for the others.
    const auto frames = static_cast<std::uint32_t>(
        std::llround(options.frames * rate_hz / options.rates_hz.front()));
    const std::uint32_t rounds =
        std::max<std::uint32_t>(1, std::min(options.rounds, frames / 1000));
    const std::vector<std::uint8_t> stream = stim300_stream(0, frames / rounds);
    std::map<std::string, std::vector<RunOutcome>> outcomes;
    // Round by round, each program in turn: slow drifts of the host's load hit all alike.
    for (std::uint32_t round = 0; round < rounds; ++round) {
      for (const std::string& name : options.runs) {
        const LatencyKind kind = latency_kind(name);
        std::fprintf(stderr, "gateway_bench: latency at %.0f Hz, round %u/%u, %s, %u frames...\n",
                     rate_hz, round + 1, rounds, name.c_str(), frames / rounds);
        auto r = latency_run(env, kind, stream, options, rate_hz);
        if (!r) return Error{"latency run '" + name + "'", r.error().message()};
        outcomes[name].push_back(std::move(r).value());
      }
    }
    json at = {{"rate_hz", rate_hz}, {"frames", (frames / rounds) * rounds}, {"rounds", rounds}};
    for (const std::string& name : options.runs) {
      const LatencyKind kind = latency_kind(name);
      at["runs"][name] = merge_rounds(kind, outcomes[name]);
    }
    const auto has = [&](const char* a, const char* b) {
      return at["runs"].contains(a) && at["runs"].contains(b);
    };
    const auto pct = [&](const char* run, const char* key) {
      return at["runs"][run]["latency"][key].get<double>();
    };
    const std::pair<const char*, const char*> pairs[] = {{"gateway", "relay"},
                                                         {"gateway_modbus_load", "relay"},
                                                         {"gateway_modbus_load", "gateway"},
                                                         {"gateway_modbus_load_fifo", "relay"},
                                                         {"gateway_modbus_load_fifo", "gateway"},
                                                         {"relay_gateway_calls", "relay"},
                                                         {"gateway", "relay_gateway_calls"}};
    for (const auto& [a, b] : pairs) {
      if (!has(a, b)) continue;
      at["ratios"][std::string(a) + "_p99_over_" + b + "_p99"] =
          round_to(pct(a, "p99_us") / pct(b, "p99_us"), 3);
      at["ratios"][std::string(a) + "_p50_over_" + b + "_p50"] =
          round_to(pct(a, "p50_us") / pct(b, "p50_us"), 3);
      at["ratios"][std::string(a) + "_p99_over_" + b + "_p99_median_of_rounds"] =
          round_to(pct(a, "p99_us_median_of_rounds") / pct(b, "p99_us_median_of_rounds"), 3);
    }
    char key[32];
    std::snprintf(key, sizeof key, "%.0f_hz", rate_hz);
    out["rates"][key] = std::move(at);
  }
  return out;
}

Expected<json> run_throughput(const BenchEnv& env, double seconds) {
  const fs::path link = env.work_dir / "gyro-throughput";
  auto pty = open_pty(link);
  if (!pty) return pty.error();
  auto g = start_gateway(env, link, "throughput", free_tcp_port(),
                         /*measure_processing_time=*/true);
  if (!g) return g.error();
  const auto usage0 = read_proc_usage(g.value().process.pid());
  std::atomic<bool> stop{false};
  const double feeder_cpu0 = thread_cpu_s();
  const FlatOutFeed feed = feed_flat_out(pty.value(), seconds, kFlatOutChunkFrames, stop);
  const double feeder_cpu_s = thread_cpu_s() - feeder_cpu0;
  if (!feed.status) return feed.status.error();
  const std::int64_t drain0 = monotonic_ns();
  if (Status s = wait_drained(pty.value(), 60s); !s) return s.error();
  const double drain_s = static_cast<double>(monotonic_ns() - drain0) * 1e-9 - 0.05;
  const auto usage1 = read_proc_usage(g.value().process.pid());
  auto stats = stop_gateway(g.value(), "throughput");
  if (!stats) return stats.error();
  const json& st = stats.value();
  const auto good = st["decoder"]["good_frames"].get<std::uint64_t>();
  json out = {{"environment", g.value().can_open ? "CAN interface " + env.can_interface
                                                 : "no CAN interface (" + env.can_interface +
                                                       " absent: every CAN frame dropped and "
                                                       "counted, no send system call)"},
              {"kernel", kernel_release()},
              {"seconds", round_to(feed.elapsed_s, 3)},
              {"frames_written", feed.frames},
              {"frames_decoded", good},
              {"frames_lost", lost_total(st)},
              {"all_decoded_none_lost", good == feed.frames && lost_total(st) == 0},
              {"frames_per_s", std::round(static_cast<double>(feed.frames) / feed.elapsed_s)},
              {"write_chunk_frames", kFlatOutChunkFrames},
              {"drain_after_feed_s", round_to(std::max(drain_s, 0.0), 3)},
              {"feeder_cpu_percent", round_to(100.0 * feeder_cpu_s / feed.elapsed_s, 1)},
              {"counters", counters_json(st)},
              {"processing_per_read", processing_json(st)}};
  if (usage0 && usage1) {
    out["gateway_cpu_percent"] =
        round_to(100.0 * (usage1.value().cpu_s - usage0.value().cpu_s) / feed.elapsed_s, 1);
  }
  return out;
}

Expected<json> run_steady(const BenchEnv& env, double seconds, double rate_hz, bool modbus_load,
                          bool read_only_baseline) {
  const std::string tag = modbus_load ? "steady_modbus" : "steady";
  const fs::path link = env.work_dir / ("gyro-" + tag);
  auto pty = open_pty(link);
  if (!pty) return pty.error();
  const std::uint16_t port = free_tcp_port();
  auto g = start_gateway(env, link, tag, port, /*measure_processing_time=*/true);
  if (!g) return g.error();
  const pid_t pid = g.value().process.pid();
  std::unique_ptr<ModbusLoad> modbus;
  if (modbus_load) {
    auto m = ModbusLoad::start(port, kModbusAddress, kModbusCount);
    if (!m) return m.error();
    modbus = std::move(m).value();
  }
  const auto frames = static_cast<std::uint32_t>(std::llround(seconds * rate_hz));
  const std::vector<std::uint8_t> stream = stim300_stream(0, frames);

  // The baseline reads a stream of its own at the same time, so that both see the same machine.
  std::optional<posix::PtyPair> baseline_pty;
  std::optional<posix::LoggedChild> baseline;
  if (read_only_baseline) {
    const fs::path baseline_link = env.work_dir / ("gyro-" + tag + "-read-only");
    auto bp = open_pty(baseline_link);
    if (!bp) return bp.error();
    baseline_pty.emplace(std::move(bp).value());
    auto p = posix::LoggedChild::start({env.relay.string(), baseline_link.string(), "-"},
                                       env.work_dir / (tag + "-read-only.log"), {},
                                       posix::LogMode::kAppend);
    if (!p) return p.error();
    baseline.emplace(std::move(p).value());
    if (!baseline->wait_for_log("minimal_relay: ready", env.start_limit)) {
      return program_error("minimal_relay (read only) did not start", *baseline);
    }
  }

  const auto usage0 = read_proc_usage(pid);
  if (!usage0) return usage0.error();
  const auto baseline0 =
      baseline ? read_proc_usage(baseline->pid()) : Expected<ProcUsage>(ProcUsage{});
  const std::int64_t t0 = monotonic_ns();
  std::atomic<bool> stop{false}, done{false};
  PacedFeed feed, baseline_feed;
  std::thread baseline_feeder;
  if (baseline) {
    baseline_feeder = std::thread([&] {
      baseline_feed = feed_paced(*baseline_pty, stream, rate_hz, CLOCK_MONOTONIC, false, stop);
    });
  }
  std::thread feeder([&] {
    feed = feed_paced(pty.value(), stream, rate_hz, CLOCK_MONOTONIC, false, stop);
    done = true;
  });
  // One sample per second on an absolute schedule: [t_s, cpu_percent in that second, rss_kb].
  json samples = json::array();
  ProcUsage previous = usage0.value();
  std::int64_t previous_t = t0;
  for (int i = 1; !done; ++i) {
    const std::int64_t due = t0 + static_cast<std::int64_t>(i) * 1'000'000'000;
    while (!done && monotonic_ns() < due) std::this_thread::sleep_for(10ms);
    if (done) break;
    const auto u = read_proc_usage(pid);
    const std::int64_t now = monotonic_ns();
    if (!u) break;
    const double dt = static_cast<double>(now - previous_t) * 1e-9;
    samples.push_back({round_to(static_cast<double>(now - t0) * 1e-9, 3),
                       round_to(100.0 * (u.value().cpu_s - previous.cpu_s) / dt, 2),
                       u.value().rss_kb});
    previous = u.value();
    previous_t = now;
  }
  feeder.join();
  if (baseline_feeder.joinable()) baseline_feeder.join();
  const auto usage1 = read_proc_usage(pid);
  const auto baseline1 =
      baseline ? read_proc_usage(baseline->pid()) : Expected<ProcUsage>(ProcUsage{});
  const std::int64_t t1 = monotonic_ns();
  if (modbus) modbus->stop();
  if (!feed.status) return feed.status.error();
  if (Status s = wait_drained(pty.value(), 10s); !s) return s.error();
  auto stats = stop_gateway(g.value(), tag);
  if (!stats) return stats.error();
  if (!usage1) return usage1.error();

  const double wall_s = static_cast<double>(t1 - t0) * 1e-9;
  json out = {{"environment", g.value().can_open ? "CAN interface " + env.can_interface
                                                 : "no CAN interface (" + env.can_interface +
                                                       " absent: every CAN frame dropped and "
                                                       "counted, no send system call)"},
              {"kernel", kernel_release()},
              {"rate_hz", rate_hz},
              {"seconds", round_to(wall_s, 3)},
              {"frames_written", feed.written_ns.size()},
              {"frames_lost", lost_total(stats.value())},
              {"counters", counters_json(stats.value())},
              {"processing", processing_json(stats.value())},
              {"feeder_late", to_json(Distribution::from_histogram(feed.late_ns))},
              {"feeder_sched_fifo", feed.realtime}};
  out["cpu_percent"] = round_to(100.0 * (usage1.value().cpu_s - usage0.value().cpu_s) / wall_s, 3);
  out["cpu_s"] = round_to(usage1.value().cpu_s - usage0.value().cpu_s, 2);
  out["schedstat_cpu_percent"] = round_to(
      100.0 * (usage1.value().schedstat_cpu_s - usage0.value().schedstat_cpu_s) / wall_s, 3);
  if (baseline) {
    const auto code = baseline->stop(10s);
    if (!baseline_feed.status) return baseline_feed.status.error();
    if (!code || *code != 0 || !baseline0 || !baseline1) {
      return program_error("minimal_relay (read only) did not run to its end", *baseline);
    }
    out["read_only_baseline"] = {
        {"program",
         "minimal_relay DEVICE - (blocking read of the pty, nothing else), fed the "
         "same stream at the same time from a pty of its own"},
        {"cpu_percent",
         round_to(100.0 * (baseline1.value().cpu_s - baseline0.value().cpu_s) / wall_s, 3)},
        {"schedstat_cpu_percent",
         round_to(100.0 * (baseline1.value().schedstat_cpu_s - baseline0.value().schedstat_cpu_s) /
                      wall_s,
                  3)},
        {"rss_kb", baseline1.value().rss_kb}};
  }
  // RSS: at the start of the feed, after the first 10 s (or the first sample), at the end, the
  // highest; growth = end - after 10 s; slope by least squares over the samples after 10 s.
  std::uint64_t rss_10s = usage0.value().rss_kb, rss_max = usage0.value().rss_kb;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const json& s : samples) {
    const double t = s[0].get<double>();
    const auto rss = s[2].get<std::uint64_t>();
    rss_max = std::max(rss_max, rss);
    if (t <= 10.5) rss_10s = rss;
    if (t < 10.0) continue;
    sx += t;
    sy += static_cast<double>(rss);
    sxx += t * t;
    sxy += t * static_cast<double>(rss);
    ++n;
  }
  const double slope_kb_per_s = n > 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : 0.0;
  out["rss_kb"] = {{"start", usage0.value().rss_kb},
                   {"after_10s", rss_10s},
                   {"end", usage1.value().rss_kb},
                   {"max", rss_max},
                   {"growth_after_10s", static_cast<std::int64_t>(usage1.value().rss_kb) -
                                            static_cast<std::int64_t>(rss_10s)},
                   {"slope_kb_per_min", round_to(slope_kb_per_s * 60.0, 3)}};
  out["samples_t_s_cpu_percent_rss_kb"] = std::move(samples);
  if (modbus) out["modbus"] = modbus_json(modbus->result());
  return out;
}

Status write_large_model(const fs::path& path) {
  constexpr int kTaps = 16;
  const auto axis = [](double scale, double bias_dps) -> Expected<model::ElmModel> {
    const int n = 2000;
    model::training::Dataset data;
    data.inputs.resize(n, kTaps);
    data.targets.resize(n);
    for (int i = 0; i < n; ++i) {
      const double reference = -60.0 + 120.0 * std::sin(0.003 * i);
      for (int k = 0; k < kTaps; ++k) {
        const double r = -60.0 + 120.0 * std::sin(0.003 * (i - k));
        data.inputs(i, k) = scale * r + bias_dps + 0.0004 * r * r;
      }
      data.targets(i) = reference;
    }
    return train_improved_elm(data, kTaps, /*hidden=*/64, /*ridge=*/1e-6, /*seed=*/13);
  };
  return write_axes_model(path, axis, "gateway_bench: ELM L=64 k=16, synthetic");
}

Expected<json> run_reload(const BenchEnv& env, double seconds, double rate_hz, double reloads_hz,
                          std::uint32_t rounds) {
  BenchEnv large = env;
  large.model = env.work_dir / "large-model.json";
  if (Status s = write_large_model(large.model); !s) return s.error();
  const auto frames = static_cast<std::uint32_t>(std::llround(seconds * rate_hz));
  const std::vector<std::uint8_t> stream = stim300_stream(0, frames);
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / reloads_hz));
  std::vector<double> p99_none, p99_reload;
  json per_round = json::array();
  for (std::uint32_t round = 0; round < 2 * rounds; ++round) {
    const bool reloading = round % 2 == 1;
    const std::string tag =
        std::string(reloading ? "reload" : "no_reload") + "-" + std::to_string(round / 2);
    const fs::path link = env.work_dir / ("gyro-" + tag);
    auto pty = open_pty(link);
    if (!pty) return pty.error();
    // As deployed (config/gyrogate.service): the serial thread under SCHED_FIFO, in both runs.
    auto g = start_gateway(large, link, tag, free_tcp_port(), /*measure_processing_time=*/true,
                           {"--no-modbus", "--realtime-priority", "50"});
    if (!g) return g.error();
    std::atomic<bool> stop{false}, done{false};
    PacedFeed feed;
    std::thread feeder([&] {
      feed = feed_paced(pty.value(), stream, rate_hz, CLOCK_MONOTONIC, false, stop);
      done = true;
    });
    std::uint32_t sighups = 0;
    auto next = std::chrono::steady_clock::now() + period;
    while (!done) {
      std::this_thread::sleep_until(next);
      next += period;
      if (reloading && !done) {
        g.value().process.signal(SIGHUP);
        ++sighups;
      }
    }
    feeder.join();
    if (!feed.status) return feed.status.error();
    if (Status s = wait_drained(pty.value(), 10s); !s) return s.error();
    auto stats = stop_gateway(g.value(), tag);
    if (!stats) return stats.error();
    const json p = processing_json(stats.value());
    const double p99 = p.value("p99_us", 0.0);
    (reloading ? p99_reload : p99_none).push_back(p99);
    per_round.push_back({{"run", tag},
                         {"sighups", sighups},
                         {"model_generation", stats.value()["model_generation"]},
                         {"frames_lost", lost_total(stats.value())},
                         {"processing", p}});
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  const double none = median(p99_none), reload = median(p99_reload);
  return json{{"model", "ELM L=64 hidden neurons, k=16 delay taps per axis, 2 axes"},
              {"model_bytes", fs::file_size(large.model)},
              {"rate_hz", rate_hz},
              {"reloads_hz", reloads_hz},
              {"seconds_per_run", seconds},
              {"rounds", rounds},
              {"median_p99_us_no_reload", none},
              {"median_p99_us_reload", reload},
              {"p99_ratio", none > 0 ? round_to(reload / none, 3) : 0.0},
              {"per_round", per_round}};
}

namespace {

// Pins every thread of process `pid` to CPU `cpu` (sched_setaffinity of each /proc task).
Status pin_process(pid_t pid, int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  std::error_code ec;
  const fs::path tasks = fs::path("/proc") / std::to_string(pid) / "task";
  for (const auto& t : fs::directory_iterator(tasks, ec)) {
    const pid_t tid = static_cast<pid_t>(std::stol(t.path().filename().string()));
    if (::sched_setaffinity(tid, sizeof set, &set) != 0) {
      return Error{
          "sched_setaffinity(" + std::to_string(tid) + ", cpu " + std::to_string(cpu) + ")",
          std::strerror(errno)};
    }
  }
  if (ec) return Error{tasks.string(), ec.message()};
  return Done{};
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : (v[m - 1] + v[m]) / 2.0;
}

}  // namespace

Expected<json> run_axes(const BenchEnv& env, const AxesOptions& options) {
  // The two-axis configuration: the STIM300 datagram read without its z field (a declarative
  // layout), the x-y bench model. The three-axis one: the STIM300 preset, the x-y-z model, the z
  // frame after each rate frame. Both gateways run side by side on the same stream, so that
  // they see the same machine; their feeds are half a period apart (neither gateway's serial
  // thread wakes while the other's works), and each round swaps which one is fed first and, when
  // pinned, which CPU each one gets.
  BenchEnv two = env, three = env;
  two.model = env.work_dir / "axes-model-xy.json";
  three.model = env.work_dir / "axes-model-xyz.json";
  if (Status s = write_bench_model(two.model, false); !s) return s.error();
  if (Status s = write_bench_model(three.model, true); !s) return s.error();
  config::Settings settings;
  protocol::FrameLayout layout = protocol::stim300_rate_layout();
  std::erase_if(layout.fields, [](const protocol::FrameField& f) {
    return f.role == protocol::FrameFieldRole::kRateZ;
  });
  layout.name = "stim300_rate_xy";
  settings.frame.preset.clear();
  settings.frame.layout = layout;
  const fs::path two_config = env.work_dir / "axes-two.toml";
  {
    std::ofstream out(two_config, std::ios::trunc);
    out << config::to_toml(settings);
    if (!out) return Error{two_config.string(), "cannot be written"};
  }
  const bool pin = options.pin && std::thread::hardware_concurrency() >= 2;
  const auto frames = static_cast<std::uint32_t>(std::llround(options.seconds * options.rate_hz));
  const std::vector<std::uint8_t> stream = stim300_stream(0, frames);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / options.rate_hz));
  std::vector<double> p99_two, p99_three, p50_two, p50_three, ratios;
  json per_round = json::array();
  for (std::uint32_t round = 0; round < options.rounds; ++round) {
    const std::string tag = "axes-" + std::to_string(round);
    std::fprintf(stderr, "gateway_bench: axes round %u/%u...\n", round + 1, options.rounds);
    auto pty2 = open_pty(env.work_dir / ("gyro-" + tag + "-2"));
    auto pty3 = open_pty(env.work_dir / ("gyro-" + tag + "-3"));
    if (!pty2) return pty2.error();
    if (!pty3) return pty3.error();
    // Which one starts first alternates every two rounds (so that over four rounds every
    // combination of start and feed order runs once).
    const bool two_started_first = (round / 2) % 2 == 0;
    const auto start_two = [&] {
      return start_gateway(two, env.work_dir / ("gyro-" + tag + "-2"), tag + "-2", free_tcp_port(),
                           true, {"--no-modbus", "--config", two_config.string()});
    };
    const auto start_three = [&] {
      return options.control ? start_gateway(two, env.work_dir / ("gyro-" + tag + "-3"), tag + "-3",
                                             free_tcp_port(), true,
                                             {"--no-modbus", "--config", two_config.string()})
                             : start_gateway(three, env.work_dir / ("gyro-" + tag + "-3"),
                                             tag + "-3", free_tcp_port(), true, {"--no-modbus"});
    };
    std::optional<Expected<Gateway>> g2, g3;
    for (int k = 0; k < 2; ++k) {
      auto& g = (k == 0) == two_started_first ? g2 : g3;
      g.emplace(&g == &g2 ? start_two() : start_three());
      if (!g->ok()) return g->error();
    }
    const int cpu_two = static_cast<int>(round % 2), cpu_three = 1 - cpu_two;
    if (pin) {
      if (Status s = pin_process(g2->value().process.pid(), cpu_two); !s) return s.error();
      if (Status s = pin_process(g3->value().process.pid(), cpu_three); !s) return s.error();
    }
    const bool two_first = round % 2 == 0;
    const std::int64_t start = monotonic_ns() + 20 * period_ns;
    const std::int64_t start2 = two_first ? start : start + period_ns / 2;
    const std::int64_t start3 = two_first ? start + period_ns / 2 : start;
    std::atomic<bool> stop{false};
    PacedFeed feed2, feed3;
    std::thread f2([&] {
      feed2 =
          feed_paced(pty2.value(), stream, options.rate_hz, CLOCK_MONOTONIC, false, stop, start2);
    });
    std::thread f3([&] {
      feed3 =
          feed_paced(pty3.value(), stream, options.rate_hz, CLOCK_MONOTONIC, false, stop, start3);
    });
    f2.join();
    f3.join();
    if (!feed2.status) return feed2.status.error();
    if (!feed3.status) return feed3.status.error();
    if (Status s = wait_drained(pty2.value(), 10s); !s) return s.error();
    if (Status s = wait_drained(pty3.value(), 10s); !s) return s.error();
    auto s2 = stop_gateway(g2->value(), tag + "-2");
    if (!s2) return s2.error();
    auto s3 = stop_gateway(g3->value(), tag + "-3");
    if (!s3) return s3.error();
    const json p2 = processing_json(s2.value()), p3 = processing_json(s3.value());
    p99_two.push_back(p2.value("p99_us", 0.0));
    p99_three.push_back(p3.value("p99_us", 0.0));
    p50_two.push_back(p2.value("p50_us", 0.0));
    p50_three.push_back(p3.value("p50_us", 0.0));
    const double ratio = p99_two.back() > 0 ? round_to(p99_three.back() / p99_two.back(), 3) : 0.0;
    ratios.push_back(ratio);
    per_round.push_back(
        {{"round", round},
         {"fed_first", two_first ? "two_axes" : "three_axes"},
         {"started_first", two_started_first ? "two_axes" : "three_axes"},
         {"cpu_two_axes", pin ? json(cpu_two) : json(nullptr)},
         {"cpu_three_axes", pin ? json(cpu_three) : json(nullptr)},
         {"p99_ratio", ratio},
         {"two_axes", p2},
         {"three_axes", p3},
         {"frames_lost_two", lost_total(s2.value())},
         {"frames_lost_three", lost_total(s3.value())},
         {"can_frames_two", s2.value()["can_frames_sent"].get<std::uint64_t>() +
                                s2.value()["can_frames_dropped"].get<std::uint64_t>()},
         {"can_frames_three", s3.value()["can_frames_sent"].get<std::uint64_t>() +
                                  s3.value()["can_frames_dropped"].get<std::uint64_t>()}});
  }
  const double two_p99 = median_of(p99_two), three_p99 = median_of(p99_three);
  return json{
      {"two_axes", "STIM300 datagram read without z (declarative layout), model x, y"},
      {"three_axes", options.control
                         ? "control run: the two-axis configuration again (the ratios show the "
                           "measurement's own scatter)"
                         : "STIM300 preset, model x, y, z, the z frame after each rate frame"},
      {"control", options.control},
      {"model", "ELM L=20 k=1 improved activation per axis"},
      {"schedule",
       "side by side, feeds half a period apart, the first-fed gateway alternating per "
       "round"},
      {"pinned", pin},
      {"rate_hz", options.rate_hz},
      {"seconds_per_run", options.seconds},
      {"rounds", options.rounds},
      {"median_p50_us_two_axes", median_of(p50_two)},
      {"median_p50_us_three_axes", median_of(p50_three)},
      {"median_p99_us_two_axes", two_p99},
      {"median_p99_us_three_axes", three_p99},
      {"p99_ratio", two_p99 > 0 ? round_to(three_p99 / two_p99, 3) : 0.0},
      {"p99_ratio_per_round", ratios},
      {"median_p99_ratio_of_rounds", round_to(median_of(ratios), 3)},
      {"per_round", per_round}};
}

}  // namespace gyrogate::bench
