// The gateway's Modbus face: a server in its own thread answering Modbus TCP clients and one
// Modbus RTU line, from the register map of protocol/modbus_register_map.hpp.
//
// What it serves:
// - Functions 0x03 (holding registers), 0x04 (input registers), 0x06 and 0x10 (holding
//   writes). Anything else is exception 0x01. Every request is framed and checked by
//   protocol/modbus_adu.hpp, validate_read() and validate_holding_write() BEFORE libmodbus sees
//   it; libmodbus (modbus_reply / modbus_reply_exception) only builds and sends the answers, and
//   is never asked to answer a request it would refuse itself (its own refusals sleep for the
//   response timeout and flush the socket: that would stall every client).
// - Input registers: encode_input_registers(modbus_input_values(snapshot(), counters, unlocked))
//   in the configured word order, computed for each read (snapshot() is called on this
//   thread, once per read of the input table).
// - Holding registers: the values of the running settings plus the unlock state.
//
// TCP (settings.modbus.tcp_enabled): listens on tcp_bind:tcp_port (SO_REUSEADDR). A client
// whose address is not in modbus.allow, or that arrives while max_clients are connected, is
// accepted and closed at once (counted as refused, logged as a warning). Clients are served
// one request at a time each, in the order their bytes arrive; a partial request waits without
// blocking anyone. The connection is closed when a request stays incomplete for
// options.incomplete_request_timeout (10 s), on a malformed MBAP header (protocol id not 0,
// length outside [2, 254]: the stream cannot be resynchronised), when the client closes, or
// when a reply cannot be sent at once (a client that does not read its replies). Idle clients
// (no partial request) stay connected. Every unit id is answered and echoed: this server is the
// end device, and the unit id matters only to gateways onto serial lines (libmodbus does not
// filter it either).
//
// RTU (settings.modbus.rtu.device not empty): the tty is opened raw and non-blocking at
// rtu_baud / rtu_parity / rtu_stop_bits, 8 data bits. Requests addressed to
// settings.modbus.unit_id are answered; address 0 (broadcast) writes are applied and not
// answered (broadcast reads are ignored); other addresses are ignored. A frame with a bad CRC
// is dropped byte by byte until a frame checks (resynchronisation); bytes left over from a
// broken frame are dropped when the line was silent for options.rtu_frame_gap before the next
// bytes. When the device goes away (a hangup, an unplugged adapter), it is closed and opened
// again every options.rtu_reopen_delay.
//
// Writes (both links share one unlock state and one set of holding values):
// - A write validate_holding_write() refuses answers its exception and changes nothing (logged
//   as a warning with the reason).
// - An accepted write: new settings = settings_with_holding(current, values). When the write
//   carries the save command, the new settings are saved first (save_settings_file of
//   config_path); if that fails, or there is no config_path, the answer is exception 0x04
//   SERVER DEVICE FAILURE and NOTHING changes (values, unlock state, settings): so the running
//   settings never differ from the saved file after a save was acknowledged, and a client that
//   sees 0x04 may simply retry. Otherwise the values and the unlock state are kept, the new
//   settings (when they differ) are posted to the mailbox with the command's flag (reload_model
//   for the reload command, reset_counters for the reset command, which also zeroes this
//   server's counters but clients_open), and only then is the echo sent, so a client that got
//   its answer knows the request is in the mailbox. A new unit id or word order applies from
//   the next request.
//
// Threads: start() opens everything on the calling thread (so every setup error comes back from
// it) and starts the server thread. counters() and settings() may be called from any thread.
// stop() and the destructor must not run concurrently with each other. The mailbox must outlive
// the server; `snapshot` is called on the server thread only.
// Ownership: the server owns its thread, sockets, tty, libmodbus contexts and register mapping;
// move-only through unique_ptr (the thread refers to it).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <thread>

#include "base/expected.hpp"
#include "config/settings.hpp"
#include "gateway/control_mailbox.hpp"
#include "gateway/gateway_snapshot.hpp"
#include "gateway/modbus_server_counters.hpp"

namespace gyrogate::gateway {

struct ModbusServerOptions {
  // A TCP client whose request has been incomplete this long is closed.
  std::chrono::milliseconds incomplete_request_timeout{10'000};
  // RTU: silence after which bytes of an unfinished frame are dropped. Far above the Modbus
  // t3.5 (2 ms at 19 200 bit/s), so that USB adapters' latency does not split frames.
  std::chrono::milliseconds rtu_frame_gap{100};
  // RTU: the delay between attempts to open the device again after it went away.
  std::chrono::milliseconds rtu_reopen_delay{1000};
};

class ModbusServer {
 public:
  using SnapshotFunction = std::function<GatewaySnapshot()>;

  // Starts serving. `settings` must pass config::validate_settings() (checked: the Error is
  // validate_settings'); TCP or RTU must be enabled. `config_path` is the file the save command
  // writes ("" = no file: save answers exception 0x04). Fails, naming the call and the errno
  // text, when the TCP port cannot be bound or the RTU device cannot be opened.
  [[nodiscard]] static Expected<std::unique_ptr<ModbusServer>> start(
      const config::Settings& settings, std::filesystem::path config_path,
      SnapshotFunction snapshot, ControlMailbox& mailbox, const ModbusServerOptions& options = {});

  ModbusServer(const ModbusServer&) = delete;
  ModbusServer& operator=(const ModbusServer&) = delete;
  ~ModbusServer();  // stop()

  // Stops the server thread and waits for it; closes every connection. Idempotent.
  void stop();

  [[nodiscard]] ModbusServerCounters counters() const;
  // A copy of the settings as the Modbus face last changed them (those given to start() until
  // a write changes them).
  [[nodiscard]] config::Settings settings() const;

 private:
  class Loop;
  explicit ModbusServer(std::unique_ptr<Loop> loop);

  std::unique_ptr<Loop> loop_;
  std::thread thread_;
};

}  // namespace gyrogate::gateway
