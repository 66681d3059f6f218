#include "gateway/modbus_server.hpp"

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "config/identity.hpp"
#include "config/ipv4_network.hpp"
#include "config/modbus_settings.hpp"
#include "config/settings_file.hpp"
#include "gateway/modbus_input_values.hpp"
#include "gateway/serial_port.hpp"
#include "gateway/settings_adapters.hpp"
#include "posix/epoll.hpp"
#include "posix/errno_text.hpp"
#include "posix/event_fd.hpp"
#include "posix/unique_fd.hpp"
#include "protocol/device_identity.hpp"
#include "protocol/modbus_adu.hpp"
#include "protocol/modbus_device_id.hpp"
#include "protocol/modbus_register_map.hpp"
#include "protocol/modbus_rtu_framer.hpp"
#include "protocol/modbus_unlock.hpp"
#include "protocol/serial_line.hpp"

namespace gyrogate::gateway {
namespace {

using Clock = std::chrono::steady_clock;
using protocol::ModbusExceptionCode;

constexpr std::uint64_t kTagStop = 0;
constexpr std::uint64_t kTagListen = 1;
constexpr std::uint64_t kTagRtu = 2;
constexpr std::uint64_t kFirstClientTag = 16;
constexpr std::size_t kReadChunk = 1024;
constexpr int kListenBacklog = 16;
constexpr std::size_t kMaxEvents = 32;
// After accept() failed for want of descriptors (EMFILE, ENFILE, ENOBUFS, ENOMEM): a level-
// triggered listening socket would wake the loop at once again; pause accepting instead.
constexpr std::chrono::seconds kAcceptPause{1};

struct ModbusContextDeleter {
  void operator()(modbus_t* ctx) const noexcept {
    modbus_set_socket(ctx, -1);  // the descriptors belong to the server, not to libmodbus
    modbus_free(ctx);
  }
};
using ModbusContext = std::unique_ptr<modbus_t, ModbusContextDeleter>;

struct ModbusMappingDeleter {
  void operator()(modbus_mapping_t* mapping) const noexcept { modbus_mapping_free(mapping); }
};
using ModbusMapping = std::unique_ptr<modbus_mapping_t, ModbusMappingDeleter>;

Error call_failed(const std::string& where, const std::string& call, int error_number) {
  return Error{where, call + " failed: " + posix::describe_errno(error_number)};
}

Error libmodbus_failed(const std::string& where, const std::string& call, int error_number) {
  return Error{where, call + " failed: " + modbus_strerror(error_number)};
}

char parity_letter(Parity parity) {
  switch (parity) {
    case Parity::kNone:
      return 'N';
    case Parity::kEven:
      return 'E';
    case Parity::kOdd:
      return 'O';
  }
  return 'N';
}

// The RTU line's port: the serial line's adapter, with what a Modbus master sent before the
// port opened dropped (a half request would only be answered with an error).
SerialOptions rtu_serial_options(const config::ModbusSettings& modbus) {
  SerialOptions o = serial_options(modbus.rtu, SerialOptions{}.read_timeout_ds);
  o.discard_pending_input = true;
  return o;
}

// The listening socket of tcp_bind:tcp_port: non-blocking, close-on-exec, SO_REUSEADDR.
Expected<posix::UniqueFd> listen_tcp(const config::ModbusSettings& modbus) {
  const std::string where = "modbus TCP " + modbus.tcp_bind + ":" + std::to_string(modbus.tcp_port);
  const std::optional<std::uint32_t> address = config::parse_ipv4_address(modbus.tcp_bind);
  if (!address) return Error{"modbus.tcp_bind", "'" + modbus.tcp_bind + "' is not an address"};
  posix::UniqueFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd.valid()) return call_failed(where, "socket(AF_INET, SOCK_STREAM)", errno);
  const int one = 1;
  if (::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) {
    return call_failed(where, "setsockopt(SO_REUSEADDR)", errno);
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(modbus.tcp_port);
  addr.sin_addr.s_addr = htonl(*address);
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    return call_failed(where, "bind", errno);
  }
  if (::listen(fd.get(), kListenBacklog) != 0) return call_failed(where, "listen", errno);
  return fd;
}

// "can_mode 0 -> 1, decimation 10 -> 25": the holding registers whose values differ.
std::string holding_changes(const protocol::ModbusHoldingValues& before,
                            const protocol::ModbusHoldingValues& after) {
  const protocol::ModbusUnlock locked;
  const auto old_registers = protocol::encode_holding_registers(before, locked, {});
  const auto new_registers = protocol::encode_holding_registers(after, locked, {});
  std::string out;
  for (const protocol::ModbusRegister& r : protocol::modbus_holding_registers()) {
    if (r.address == protocol::kModbusHoldingUnlock ||
        r.address == protocol::kModbusHoldingCommand) {
      continue;
    }
    std::uint32_t old_value = 0;
    std::uint32_t new_value = 0;
    if (r.count == 2) {  // uint32: each side in its own word order
      old_value = protocol::decode_modbus_uint32(old_registers[r.address],
                                                 old_registers[r.address + 1], before.word_order);
      new_value = protocol::decode_modbus_uint32(new_registers[r.address],
                                                 new_registers[r.address + 1], after.word_order);
    } else {
      old_value = old_registers[r.address];
      new_value = new_registers[r.address];
    }
    if (old_value == new_value) continue;
    if (!out.empty()) out += ", ";
    const auto format = [&r](std::uint32_t v) {
      if (r.type == protocol::ModbusRegisterType::kInt16) {
        return std::to_string(static_cast<std::int16_t>(static_cast<std::uint16_t>(v)));
      }
      return r.hex ? fmt::format("0x{:X}", v) : std::to_string(v);
    };
    out += std::string(r.name) + " " + format(old_value) + " -> " + format(new_value);
  }
  return out.empty() ? "none of the holding values" : out;
}

struct AtomicCounters {
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> exceptions{0};
  std::atomic<std::uint64_t> clients_accepted{0};
  std::atomic<std::uint64_t> clients_refused{0};
  std::atomic<std::uint64_t> clients_open{0};
  std::atomic<std::uint64_t> rtu_bytes_dropped{0};
};

}  // namespace

// Everything the server thread works with. Only the server thread touches it, except
// request_stop(), counters() and settings() (any thread) and close_all() (after the thread).
class ModbusServer::Loop {
 public:
  static Expected<std::unique_ptr<Loop>> create(const config::Settings& settings,
                                                std::filesystem::path config_path,
                                                SnapshotFunction snapshot, ControlMailbox& mailbox,
                                                const ModbusServerOptions& options);

  void run();

  void request_stop() noexcept { stop_.signal(); }

  [[nodiscard]] ModbusServerCounters counters() const {
    ModbusServerCounters c;
    c.requests = counters_.requests.load();
    c.exceptions = counters_.exceptions.load();
    c.clients_accepted = counters_.clients_accepted.load();
    c.clients_refused = counters_.clients_refused.load();
    c.clients_open = counters_.clients_open.load();
    c.rtu_bytes_dropped = counters_.rtu_bytes_dropped.load();
    return c;
  }

  [[nodiscard]] config::Settings settings() const {
    std::lock_guard lock(settings_mutex_);
    return settings_;
  }

  // Closes the connections, the listening socket and the RTU port. Only once run() returned.
  void close_all() {
    while (!clients_.empty()) {
      close_client(clients_.size() - 1, "server stopped", spdlog::level::debug);
    }
    if (listen_.valid()) epoll_.remove(listen_.get());
    listen_.reset();
    if (rtu_port_) epoll_.remove(rtu_port_->fd());
    if (rtu_ctx_) modbus_set_socket(rtu_ctx_.get(), -1);
    rtu_port_.reset();
  }

 private:
  struct Client {
    std::uint64_t tag = 0;
    posix::UniqueFd fd;
    std::string peer;  // "a.b.c.d:port"
    std::vector<std::uint8_t> buffer;
    std::optional<Clock::time_point> partial_since;  // a request has been incomplete since
  };

  Loop(const config::Settings& settings, std::filesystem::path config_path,
       SnapshotFunction snapshot, ControlMailbox& mailbox, const ModbusServerOptions& options,
       std::vector<config::Ipv4Network> allow, posix::Epoll epoll, posix::EventFd stop,
       ModbusMapping mapping)
      : options_(options),
        config_path_(std::move(config_path)),
        snapshot_(std::move(snapshot)),
        mailbox_(mailbox),
        allow_(std::move(allow)),
        epoll_(std::move(epoll)),
        stop_(std::move(stop)),
        mapping_(std::move(mapping)),
        settings_(settings),
        holding_(config::holding_values_from_settings(settings)) {}

  Status open_rtu();

  // TCP.
  void accept_clients(Clock::time_point now);
  void serve_client(std::size_t index, Clock::time_point now);
  void close_client(std::size_t index, const std::string& why, spdlog::level::level_enum level);
  void close_stalled_clients(Clock::time_point now);

  // RTU.
  void serve_rtu(Clock::time_point now);
  void lose_rtu(const std::string& why, Clock::time_point now);
  void reopen_rtu(Clock::time_point now);

  // How long the loop may sleep at `now` (negative: until an event).
  [[nodiscard]] Clock::duration wait_timeout(Clock::time_point now) const;

  // Answers one complete request (TCP: `adu` is MBAP + PDU; RTU: address + PDU + CRC) through
  // `ctx`, or only applies it when `broadcast`. False when the answer could not be sent.
  void adopt_gateway_changes();
  std::uint32_t adopted_generation_ = 0;
  bool serve_device_identification(modbus_t* ctx, std::span<const std::uint8_t> adu,
                                   std::span<const std::uint8_t> pdu, const std::string& peer);
  bool serve_request(modbus_t* ctx, std::span<const std::uint8_t> adu,
                     std::span<const std::uint8_t> pdu, bool broadcast, const std::string& peer);
  bool send_reply(modbus_t* ctx, std::span<const std::uint8_t> adu);
  bool send_exception(modbus_t* ctx, std::span<const std::uint8_t> adu, ModbusExceptionCode code);
  // Applies an accepted write; false (nothing changed) when it must be answered with 0x04.
  bool apply_write(const protocol::ModbusWriteAccepted& accepted, const std::string& peer);
  void reset_counters();

  const ModbusServerOptions options_;
  const std::filesystem::path config_path_;
  const SnapshotFunction snapshot_;
  ControlMailbox& mailbox_;
  const std::vector<config::Ipv4Network> allow_;
  posix::Epoll epoll_;
  posix::EventFd stop_;
  ModbusMapping mapping_;

  posix::UniqueFd listen_;
  ModbusContext tcp_ctx_;
  bool accepting_ = false;
  Clock::time_point accept_resume_at_{};
  std::vector<Client> clients_;
  std::uint64_t next_tag_ = kFirstClientTag;

  std::optional<SerialPort> rtu_port_;
  ModbusContext rtu_ctx_;
  std::string rtu_name_;
  protocol::ModbusRtuFramer rtu_framer_;  // the RTU line's bytes, split into requests
  Clock::time_point rtu_last_bytes_at_{};
  std::optional<Clock::time_point> rtu_reopen_at_;
  bool rtu_reopen_failed_ = false;  // the last attempt failed (only the first is logged)

  // Written by this thread under the mutex; read by this thread without it.
  mutable std::mutex settings_mutex_;
  config::Settings settings_;
  protocol::ModbusHoldingValues holding_;
  protocol::ModbusUnlock unlock_;
  AtomicCounters counters_;
};

Expected<std::unique_ptr<ModbusServer::Loop>> ModbusServer::Loop::create(
    const config::Settings& settings, std::filesystem::path config_path, SnapshotFunction snapshot,
    ControlMailbox& mailbox, const ModbusServerOptions& options) {
  if (Status s = config::validate_settings(settings); !s) return s.error();
  const config::ModbusSettings& modbus = settings.modbus;
  if (!modbus.tcp_enabled && modbus.rtu.device.empty()) {
    return Error{"modbus", "tcp_enabled is false and rtu_device is empty: nothing to serve"};
  }
  if (!snapshot) return Error{"modbus", "no snapshot function"};
  Expected<std::vector<config::Ipv4Network>> allow = config::modbus_allow_list(modbus);
  if (!allow) return allow.error();

  Expected<posix::EventFd> stop = posix::EventFd::create("modbus server");
  if (!stop) return stop.error();
  Expected<posix::Epoll> epoll = posix::Epoll::create();
  if (!epoll) return epoll.error();
  if (Status s = epoll.value().add(stop.value().fd(), EPOLLIN, kTagStop); !s) return s.error();

  ModbusMapping mapping(modbus_mapping_new_start_address(0, 0, 0, 0, 0,
                                                         protocol::kModbusHoldingRegisterCount, 0,
                                                         protocol::kModbusInputRegisterCount));
  if (!mapping) return libmodbus_failed("modbus server", "modbus_mapping_new_start_address", errno);

  std::unique_ptr<Loop> loop(new Loop(settings, std::move(config_path), std::move(snapshot),
                                      mailbox, options, std::move(allow).value(),
                                      std::move(epoll).value(), std::move(stop).value(),
                                      std::move(mapping)));
  if (modbus.tcp_enabled) {
    Expected<posix::UniqueFd> listening = listen_tcp(modbus);
    if (!listening) return listening.error();
    loop->listen_ = std::move(listening).value();
    loop->tcp_ctx_.reset(modbus_new_tcp(modbus.tcp_bind.c_str(), modbus.tcp_port));
    if (!loop->tcp_ctx_) return libmodbus_failed("modbus TCP", "modbus_new_tcp", errno);
    if (Status s = loop->epoll_.add(loop->listen_.get(), EPOLLIN, kTagListen); !s) {
      return s.error();
    }
    loop->accepting_ = true;
    spdlog::info(
        "Modbus TCP server listening on {}:{} (at most {} clients{})", modbus.tcp_bind,
        modbus.tcp_port, modbus.max_clients,
        modbus.allow.empty() ? "" : ", allow-list of " + std::to_string(modbus.allow.size()));
  }
  if (!modbus.rtu.device.empty()) {
    loop->rtu_name_ = "RTU " + modbus.rtu.device;
    loop->rtu_ctx_.reset(modbus_new_rtu(modbus.rtu.device.c_str(),
                                        static_cast<int>(modbus.rtu.baud),
                                        parity_letter(modbus.rtu.parity), 8, modbus.rtu.stop_bits));
    if (!loop->rtu_ctx_) {
      return libmodbus_failed("modbus RTU '" + modbus.rtu.device + "'", "modbus_new_rtu", errno);
    }
    if (modbus_set_slave(loop->rtu_ctx_.get(), modbus.unit_id) != 0) {
      return libmodbus_failed("modbus RTU '" + modbus.rtu.device + "'", "modbus_set_slave", errno);
    }
    if (Status s = loop->open_rtu(); !s) return s.error();
    spdlog::info("Modbus RTU server on {} at {} bit/s, parity {}, {} stop bit(s), unit id {}",
                 modbus.rtu.device, modbus.rtu.baud, protocol::to_string(modbus.rtu.parity),
                 modbus.rtu.stop_bits, modbus.unit_id);
  }
  return loop;
}

Status ModbusServer::Loop::open_rtu() {
  Expected<SerialPort> port = SerialPort::open(rtu_serial_options(settings_.modbus));
  if (!port) return port.error();
  rtu_port_.emplace(std::move(port).value());
  if (Status s = epoll_.add(rtu_port_->fd(), EPOLLIN, kTagRtu); !s) {
    rtu_port_.reset();
    return s;
  }
  modbus_set_socket(rtu_ctx_.get(), rtu_port_->fd());
  rtu_framer_.clear();
  rtu_reopen_at_.reset();
  return Done{};
}

void ModbusServer::Loop::run() {
  std::array<epoll_event, kMaxEvents> events{};
  for (;;) {
    Clock::time_point now = Clock::now();
    close_stalled_clients(now);
    if (rtu_reopen_at_ && now >= *rtu_reopen_at_) reopen_rtu(now);
    if (listen_.valid() && !accepting_ && now >= accept_resume_at_) {
      accepting_ = epoll_.add(listen_.get(), EPOLLIN, kTagListen).ok();
    }
    const Expected<std::size_t> n = epoll_.wait(events, wait_timeout(now));
    if (!n) {
      spdlog::error("Modbus server stopped: {}", n.error().message());
      return;
    }
    now = Clock::now();
    for (std::size_t i = 0; i < n.value(); ++i) {
      const std::uint64_t tag = events[i].data.u64;
      if (tag == kTagStop) return;
      if (tag == kTagListen) {
        accept_clients(now);
      } else if (tag == kTagRtu) {
        if (rtu_port_) serve_rtu(now);
      } else {
        const auto it = std::find_if(clients_.begin(), clients_.end(),
                                     [tag](const Client& c) { return c.tag == tag; });
        // A client closed earlier in this batch has no entry any more.
        if (it != clients_.end()) {
          serve_client(static_cast<std::size_t>(it - clients_.begin()), now);
        }
      }
    }
  }
}

Clock::duration ModbusServer::Loop::wait_timeout(Clock::time_point now) const {
  std::optional<Clock::time_point> wake;
  const auto earliest = [&wake](Clock::time_point t) { wake = wake ? std::min(*wake, t) : t; };
  for (const Client& c : clients_) {
    if (c.partial_since) earliest(*c.partial_since + options_.incomplete_request_timeout);
  }
  if (rtu_reopen_at_) earliest(*rtu_reopen_at_);
  if (listen_.valid() && !accepting_) earliest(accept_resume_at_);
  if (!wake) return Clock::duration(-1);
  return std::max(Clock::duration::zero(), *wake - now);
}

// ---- TCP ------------------------------------------------------------------------------------

void ModbusServer::Loop::accept_clients(Clock::time_point now) {
  for (;;) {
    sockaddr_in addr{};
    socklen_t length = sizeof addr;
    posix::UniqueFd fd(::accept4(listen_.get(), reinterpret_cast<sockaddr*>(&addr), &length,
                                 SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd.valid()) {
      const int e = errno;
      if (e == EAGAIN || e == EWOULDBLOCK) return;
      if (e == EINTR || e == ECONNABORTED || e == EPROTO) continue;
      spdlog::warn("Modbus TCP: accept failed: {}; not accepting for {} s",
                   posix::describe_errno(e), kAcceptPause.count());
      epoll_.remove(listen_.get());
      accepting_ = false;
      accept_resume_at_ = now + kAcceptPause;
      return;
    }
    const std::uint32_t host = ntohl(addr.sin_addr.s_addr);
    const std::string peer =
        config::ipv4_to_string(host) + ":" + std::to_string(ntohs(addr.sin_port));
    if (!config::ipv4_allowed(allow_, host)) {
      counters_.clients_refused.fetch_add(1);
      spdlog::warn("Modbus TCP: refused {}: not in modbus.allow", peer);
      continue;  // closes fd
    }
    if (clients_.size() >= settings_.modbus.max_clients) {
      counters_.clients_refused.fetch_add(1);
      spdlog::warn("Modbus TCP: refused {}: {} clients are connected (modbus.max_clients)", peer,
                   clients_.size());
      continue;
    }
    const int one = 1;
    (void)::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    const std::uint64_t tag = next_tag_++;
    if (Status s = epoll_.add(fd.get(), EPOLLIN, tag); !s) {
      counters_.clients_refused.fetch_add(1);
      spdlog::warn("Modbus TCP: refused {}: {}", peer, s.error().message());
      continue;
    }
    counters_.clients_accepted.fetch_add(1);
    counters_.clients_open.fetch_add(1);
    spdlog::debug("Modbus TCP: client {} connected", peer);
    Client client;
    client.tag = tag;
    client.fd = std::move(fd);
    client.peer = peer;
    clients_.push_back(std::move(client));
  }
}

void ModbusServer::Loop::serve_client(std::size_t index, Clock::time_point now) {
  Client& c = clients_[index];
  std::array<std::uint8_t, kReadChunk> chunk{};
  const ssize_t n = ::recv(c.fd.get(), chunk.data(), chunk.size(), 0);
  if (n < 0) {
    const int e = errno;
    if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR) return;
    close_client(index, "recv failed: " + posix::describe_errno(e), spdlog::level::debug);
    return;
  }
  if (n == 0) {
    close_client(index, "closed by the client", spdlog::level::debug);
    return;
  }
  c.buffer.insert(c.buffer.end(), chunk.begin(), chunk.begin() + n);

  std::size_t used = 0;
  bool completed = false;
  for (;;) {
    const std::span<const std::uint8_t> rest = std::span(c.buffer).subspan(used);
    const protocol::ModbusTcpFrame frame = protocol::frame_modbus_tcp(rest);
    if (frame.status == protocol::ModbusFrameStatus::kNeedMore) break;
    if (frame.status == protocol::ModbusFrameStatus::kInvalid) {
      close_client(index, "malformed request: " + frame.reason, spdlog::level::warn);
      return;
    }
    const std::span<const std::uint8_t> adu = rest.first(frame.length);
    modbus_set_socket(tcp_ctx_.get(), c.fd.get());
    if (!serve_request(tcp_ctx_.get(), adu, protocol::modbus_tcp_pdu(adu), false, c.peer)) {
      close_client(index, "sending the answer failed: " + std::string(modbus_strerror(errno)),
                   spdlog::level::warn);
      return;
    }
    used += frame.length;
    completed = true;
  }
  c.buffer.erase(c.buffer.begin(), c.buffer.begin() + static_cast<std::ptrdiff_t>(used));
  if (c.buffer.empty()) {
    c.partial_since.reset();
  } else if (completed || !c.partial_since) {
    c.partial_since = now;
  }
}

void ModbusServer::Loop::close_client(std::size_t index, const std::string& why,
                                      spdlog::level::level_enum level) {
  Client& c = clients_[index];
  spdlog::log(level, "Modbus TCP: client {} disconnected: {}", c.peer, why);
  epoll_.remove(c.fd.get());
  counters_.clients_open.fetch_sub(1);  // before the close a client may see
  clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(index));
}

void ModbusServer::Loop::close_stalled_clients(Clock::time_point now) {
  for (std::size_t i = clients_.size(); i-- > 0;) {
    const Client& c = clients_[i];
    if (c.partial_since && now - *c.partial_since >= options_.incomplete_request_timeout) {
      close_client(i,
                   "request incomplete for " +
                       std::to_string(options_.incomplete_request_timeout.count()) + " ms (" +
                       std::to_string(c.buffer.size()) + " bytes received)",
                   spdlog::level::warn);
    }
  }
}

// ---- RTU ------------------------------------------------------------------------------------

void ModbusServer::Loop::serve_rtu(Clock::time_point now) {
  std::array<std::uint8_t, kReadChunk> chunk{};
  const ReadResult r = rtu_port_->read(chunk);
  if (r.would_block()) return;
  if (!r.ok()) {
    lose_rtu(r.message(), now);
    return;
  }
  // Silence ends a frame: what is left of an earlier one is not the start of this one.
  if (rtu_framer_.buffered_bytes() != 0 && now - rtu_last_bytes_at_ > options_.rtu_frame_gap) {
    const std::size_t dropped = rtu_framer_.flush();
    counters_.rtu_bytes_dropped.fetch_add(dropped);
    spdlog::debug("Modbus {}: dropped {} bytes of an unfinished frame", rtu_name_, dropped);
  }
  rtu_last_bytes_at_ = now;

  // Bounded work per byte and a bounded buffer, however noisy the line (protocol/
  // modbus_rtu_framer.hpp); noise is dropped one byte at a time and counted.
  // Dropped bytes are counted before an answer leaves, so a client that has its answer sees them.
  std::uint64_t discarded_counted = rtu_framer_.counters().bytes_discarded;
  const auto count_discarded = [&] {
    const std::uint64_t discarded = rtu_framer_.counters().bytes_discarded - discarded_counted;
    if (discarded == 0) return;
    discarded_counted += discarded;
    counters_.rtu_bytes_dropped.fetch_add(discarded);
    spdlog::trace("Modbus {}: dropped {} bytes while resynchronising (last: {})", rtu_name_,
                  discarded, protocol::to_string(rtu_framer_.last_discard()));
  };
  std::span<const std::uint8_t> input(chunk.data(), r.bytes);
  while (const std::optional<protocol::ModbusRtuFramer::Frame> frame = rtu_framer_.next(input)) {
    count_discarded();
    const bool broadcast = frame->address == protocol::kModbusRtuBroadcastAddress;
    if (!broadcast && frame->address != settings_.modbus.unit_id) continue;  // another unit's
    if (!serve_request(rtu_ctx_.get(), frame->adu, protocol::modbus_rtu_pdu(frame->adu), broadcast,
                       rtu_name_)) {
      spdlog::warn("Modbus {}: sending the answer failed: {}", rtu_name_, modbus_strerror(errno));
    }
  }
  count_discarded();
}

void ModbusServer::Loop::lose_rtu(const std::string& why, Clock::time_point now) {
  spdlog::warn("Modbus {}: {}; opening it again every {} ms", rtu_name_, why,
               options_.rtu_reopen_delay.count());
  epoll_.remove(rtu_port_->fd());
  modbus_set_socket(rtu_ctx_.get(), -1);
  rtu_port_.reset();
  rtu_framer_.clear();
  rtu_reopen_failed_ = false;
  rtu_reopen_at_ = now + options_.rtu_reopen_delay;
}

void ModbusServer::Loop::reopen_rtu(Clock::time_point now) {
  if (Status s = open_rtu(); !s) {
    if (!rtu_reopen_failed_) spdlog::warn("Modbus {}: {}", rtu_name_, s.error().message());
    rtu_reopen_failed_ = true;
    rtu_reopen_at_ = now + options_.rtu_reopen_delay;
    return;
  }
  rtu_reopen_failed_ = false;
  spdlog::info("Modbus {}: open again", rtu_name_);
}

// ---- requests -------------------------------------------------------------------------------

bool ModbusServer::Loop::serve_request(modbus_t* ctx, std::span<const std::uint8_t> adu,
                                       std::span<const std::uint8_t> pdu, bool broadcast,
                                       const std::string& peer) {
  adopt_gateway_changes();
  if (!pdu.empty() && pdu[0] == protocol::kModbusFcEncapsulatedInterface) {
    return broadcast || serve_device_identification(ctx, adu, pdu, peer);
  }
  const protocol::ModbusPduResult parsed = protocol::parse_modbus_pdu(pdu);
  if (!parsed.ok()) {
    spdlog::debug("Modbus {}: request refused: {}", peer, parsed.rejection().reason);
    return broadcast || send_exception(ctx, adu, parsed.rejection().code);
  }
  const protocol::ModbusRequest& request = parsed.request();
  const Clock::time_point now = Clock::now();

  if (request.is_read()) {
    if (broadcast) return true;  // a broadcast read has no one to answer to
    if (const std::optional<protocol::ModbusRejection> refused =
            protocol::validate_read(request.read_table(), request.address, request.quantity)) {
      spdlog::debug("Modbus {}: read refused: {}", peer, refused->reason);
      return send_exception(ctx, adu, refused->code);
    }
    if (request.read_table() == protocol::ModbusTable::kInputRegisters) {
      const protocol::ModbusInputValues values =
          modbus_input_values(snapshot_(), counters(), unlock_.is_unlocked(now));
      const auto registers = protocol::encode_input_registers(values, holding_.word_order);
      std::copy(registers.begin(), registers.end(), mapping_->tab_input_registers);
    } else {
      const auto registers = protocol::encode_holding_registers(holding_, unlock_, now);
      std::copy(registers.begin(), registers.end(), mapping_->tab_registers);
    }
    return send_reply(ctx, adu);
  }

  const protocol::ModbusWriteResult result =
      protocol::validate_holding_write(holding_, request.address, request.written(), unlock_, now);
  if (!result.ok()) {
    spdlog::warn("Modbus {}: write of {} register(s) at {} refused (exception {}): {}", peer,
                 request.quantity, request.address, static_cast<int>(result.rejection().code),
                 result.rejection().reason);
    return broadcast || send_exception(ctx, adu, result.rejection().code);
  }
  const bool was_unlocked = unlock_.is_unlocked(now);
  if (!apply_write(result.accepted(), peer)) {
    return broadcast || send_exception(ctx, adu, ModbusExceptionCode::kServerDeviceFailure);
  }
  const bool is_unlocked = unlock_.is_unlocked(now);
  if (was_unlocked != is_unlocked) {
    spdlog::info("Modbus {}: configuration writes {}", peer, is_unlocked ? "unlocked" : "locked");
  }
  return broadcast || send_reply(ctx, adu);
}

// Settings the gateway changed itself (bias capture, SDO writes) replace this server's copy,
// so that the holding registers show them and a later write keeps them.
void ModbusServer::Loop::adopt_gateway_changes() {
  const GatewaySnapshot snap = snapshot_();
  if (snap.config_generation == adopted_generation_) return;
  adopted_generation_ = snap.config_generation;
  config::Settings next = settings_;
  next.model.bias_trim_x_dps = snap.bias_trim_x_dps;
  next.model.bias_trim_y_dps = snap.bias_trim_y_dps;
  next.model.bias_trim_z_dps = snap.bias_trim_z_dps;
  next.can.heartbeat_period_ms = snap.heartbeat_period_ms;
  next.can.sync_every = snap.sync_every;
  next.can.inhibit_time_100us = snap.inhibit_time_100us;
  next.can.aux_period_ms = snap.aux_period_ms;
  next.model.bias_capture_s = snap.bias_capture_duration_s;
  next.can.sync_id = snap.sync_id;
  next.can.error_id = snap.error_id;
  if (snap.sync_mode) {
    next.can.mode = config::CanTxMode::kSync;
  } else if (next.can.mode == config::CanTxMode::kSync) {
    next.can.mode = config::CanTxMode::kEverySample;
  }
  if (!config::validate_settings(next)) return;
  {
    std::lock_guard lock(settings_mutex_);
    settings_ = next;
  }
  const protocol::ModbusWordOrder order = holding_.word_order;
  holding_ = config::holding_values_from_settings(settings_);
  holding_.word_order = order;
}

// Function 0x2B / MEI 0x0E, which libmodbus 3.1.6 does not serve: answered here, the ADU
// framed as the request was (TCP: its MBAP header with the new length; RTU: address and CRC).
bool ModbusServer::Loop::serve_device_identification(modbus_t* ctx,
                                                     std::span<const std::uint8_t> adu,
                                                     std::span<const std::uint8_t> pdu,
                                                     const std::string& peer) {
  const GatewaySnapshot snap = snapshot_();
  const char* id = snap.model_identity.data();
  const auto objects = protocol::gyrogate_device_objects(
      config::device_identity(settings_.identity),
      std::string_view(id, ::strnlen(id, snap.model_identity.size())));
  const protocol::ModbusDeviceIdAnswer answer =
      protocol::answer_device_identification(pdu, objects);
  if (answer.exception) {
    spdlog::debug("Modbus {}: request refused: {}", peer, answer.reason);
    return send_exception(ctx, adu, *answer.exception);
  }
  std::vector<std::uint8_t> out;
  if (ctx == rtu_ctx_.get()) {
    out.push_back(adu[0]);
    out.insert(out.end(), answer.pdu.begin(), answer.pdu.end());
    const auto crc = protocol::modbus_rtu_crc_bytes(out);
    out.insert(out.end(), crc.begin(), crc.end());
  } else {
    const auto length = static_cast<std::uint16_t>(answer.pdu.size() + 1);
    out = {adu[0],
           adu[1],
           0,
           0,
           static_cast<std::uint8_t>(length >> 8),
           static_cast<std::uint8_t>(length & 0xFF),
           adu[6]};
    out.insert(out.end(), answer.pdu.begin(), answer.pdu.end());
  }
  counters_.requests.fetch_add(1);
  const ssize_t n = ::write(modbus_get_socket(ctx), out.data(), out.size());
  if (n != static_cast<ssize_t>(out.size())) {
    counters_.requests.fetch_sub(1);
    return false;
  }
  return true;
}

// The counters go up before the answer leaves, so that a client holding its answer sees them
// counted; they go back down when it could not be sent.
bool ModbusServer::Loop::send_reply(modbus_t* ctx, std::span<const std::uint8_t> adu) {
  counters_.requests.fetch_add(1);
  if (modbus_reply(ctx, adu.data(), static_cast<int>(adu.size()), mapping_.get()) < 0) {
    counters_.requests.fetch_sub(1);
    return false;
  }
  return true;
}

bool ModbusServer::Loop::send_exception(modbus_t* ctx, std::span<const std::uint8_t> adu,
                                        ModbusExceptionCode code) {
  counters_.requests.fetch_add(1);
  counters_.exceptions.fetch_add(1);
  if (modbus_reply_exception(ctx, adu.data(), static_cast<unsigned>(code)) < 0) {
    counters_.requests.fetch_sub(1);
    counters_.exceptions.fetch_sub(1);
    return false;
  }
  return true;
}

bool ModbusServer::Loop::apply_write(const protocol::ModbusWriteAccepted& accepted,
                                     const std::string& peer) {
  Expected<config::Settings> next = config::settings_with_holding(settings_, accepted.values);
  if (!next) {
    spdlog::error("Modbus {}: accepted write gives settings that are refused: {}", peer,
                  next.error().message());
    return false;
  }
  if (accepted.command == protocol::ModbusCommand::kSaveConfiguration) {
    if (config_path_.empty()) {
      spdlog::warn("Modbus {}: save refused: the gateway runs without a configuration file", peer);
      return false;
    }
    if (Status s = config::save_settings_file(config_path_, next.value()); !s) {
      spdlog::error("Modbus {}: saving the configuration failed, nothing changed: {}", peer,
                    s.error().message());
      return false;
    }
    spdlog::info("Modbus {}: configuration saved to {}", peer, config_path_.string());
  }

  const protocol::ModbusHoldingValues before = holding_;
  // What the settings give (not the request's values as they came): ids that followed a new
  // node id read their new values.
  holding_ = config::holding_values_from_settings(next.value());
  unlock_ = accepted.unlock;
  ControlRequest request;
  if (next.value() != settings_) {
    {
      std::lock_guard lock(settings_mutex_);
      settings_ = std::move(next).value();
    }
    if (rtu_ctx_) modbus_set_slave(rtu_ctx_.get(), settings_.modbus.unit_id);
    spdlog::info("Modbus {}: settings changed: {}", peer, holding_changes(before, holding_));
    request.settings = settings_;
  }
  if (accepted.command == protocol::ModbusCommand::kReloadModel) {
    spdlog::info("Modbus {}: reload of the model requested", peer);
    request.reload_model = true;
  }
  if (accepted.command == protocol::ModbusCommand::kCaptureBias ||
      accepted.command == protocol::ModbusCommand::kCaptureBiasAndSave) {
    request.capture_bias = accepted.command == protocol::ModbusCommand::kCaptureBiasAndSave;
    spdlog::info("Modbus {}: bias capture requested{}", peer,
                 *request.capture_bias ? " (then save)" : "");
  }
  if (accepted.command == protocol::ModbusCommand::kRestartNode) {
    spdlog::info("Modbus {}: restart of the CANopen node requested", peer);
    request.restart_node = true;
  }
  if (accepted.command == protocol::ModbusCommand::kResetCounters) {
    spdlog::info("Modbus {}: counters reset requested", peer);
    request.reset_counters = true;
    reset_counters();
  }
  if (!request.empty()) mailbox_.post(std::move(request));
  return true;
}

void ModbusServer::Loop::reset_counters() {
  counters_.requests.store(0);
  counters_.exceptions.store(0);
  counters_.clients_accepted.store(0);
  counters_.clients_refused.store(0);
  counters_.rtu_bytes_dropped.store(0);
}

// ---- ModbusServer ---------------------------------------------------------------------------

Expected<std::unique_ptr<ModbusServer>> ModbusServer::start(const config::Settings& settings,
                                                            std::filesystem::path config_path,
                                                            SnapshotFunction snapshot,
                                                            ControlMailbox& mailbox,
                                                            const ModbusServerOptions& options) {
  Expected<std::unique_ptr<Loop>> loop =
      Loop::create(settings, std::move(config_path), std::move(snapshot), mailbox, options);
  if (!loop) return loop.error();
  std::unique_ptr<ModbusServer> server(new ModbusServer(std::move(loop).value()));
  Loop* running = server->loop_.get();
  server->thread_ = std::thread([running] { running->run(); });
  (void)::pthread_setname_np(server->thread_.native_handle(), "gyrogate-modbus");
  return server;
}

ModbusServer::ModbusServer(std::unique_ptr<Loop> loop) : loop_(std::move(loop)) {}

ModbusServer::~ModbusServer() { stop(); }

void ModbusServer::stop() {
  if (!thread_.joinable()) return;
  loop_->request_stop();
  thread_.join();
  loop_->close_all();
}

ModbusServerCounters ModbusServer::counters() const { return loop_->counters(); }

config::Settings ModbusServer::settings() const { return loop_->settings(); }

}  // namespace gyrogate::gateway
