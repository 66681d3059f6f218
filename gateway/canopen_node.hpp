// The gateway's CANopen node (CiA 301 slave): the NMT state, the object dictionary and its SDO
// server, and the frames these produce, as pure logic on the control thread
// (gateway/gateway_canopen.cpp feeds it the received SDO requests and the NMT commands the serial
// thread obeyed for the PDOs already, and acts on what it reports; it opens nothing and reads no
// clock).
//
// - At start (boot()) and after an NMT reset it sends the boot-up frame (0x700 + node, one byte
//   0) and enters pre-operational, or operational when the node starts operational by itself
//   (can.start_operational).
// - NMT commands (id 0x000) to this node or to all are obeyed; nothing is answered.
// - SDO requests on 0x600 + node (pre-operational and operational only) are answered on
//   0x580 + node. An accepted download is reported (CanopenEvent::write) for the gateway to act
//   on: 0x1017 heartbeat time, 0x1800 / 0x1802 transmission type and inhibit time, 0x1801
//   event timer, 0x1010 store ("save"), 0x1011 restore defaults ("load"), 0x2100 bias capture.
//   The write check passed to handle() may refuse a download with an abort code; a write of
//   another value than the signature to 0x1010 / 0x1011 sub 1 is refused (0x08000020) before
//   it is asked. After an accepted store or restore those entries read 1 again.
// - The pre-defined error field (0x1003): record_emcy() puts each EMCY code sent at sub 1 (the
//   older ones move up, at most kOdErrorHistoryLength kept); an SDO write of 0 to sub 0 clears
//   it. It survives reconfigure() and resets.
// - A node id (and the ids, heartbeat id and settings that go with it) set by set_pending()
//   takes effect at the next NMT reset node / reset communication or restart(), as CiA 301
//   has it: the boot-up frame then goes out with the new heartbeat id.
// - pdo_allowed(): rate, aux and diagnostic frames go out only in operational.
// Thread: one thread (the control thread); not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "protocol/can_layout.hpp"
#include "protocol/canopen_nmt.hpp"
#include "protocol/canopen_object_dictionary.hpp"
#include "protocol/canopen_sdo.hpp"

namespace gyrogate::gateway {

struct CanopenNodeOptions {
  protocol::GatewayObjectParams objects;  // node id, identity, COB-IDs, heartbeat time
  std::uint32_t heartbeat_id = 0x701;     // the configured heartbeat id (CiA 301: 0x700 + node)
  bool extended_ids = false;              // the heartbeat id is 29-bit
  bool start_operational = true;
};

// What one received frame did.
struct CanopenEvent {
  std::vector<protocol::CanFrameBytes> frames;  // to send, in order
  std::optional<protocol::NmtTransition> nmt;   // an NMT command was obeyed
  std::optional<protocol::SdoWrite> write;      // an SDO download was accepted
  friend bool operator==(const CanopenEvent&, const CanopenEvent&) = default;
};

class CanopenNode {
 public:
  // Starts in the state after the boot-up (so that a gateway without its CAN interface yet
  // publishes, and counts as dropped, what it would send).
  explicit CanopenNode(CanopenNodeOptions options);

  // The boot-up frame; the state becomes the start state (see above).
  [[nodiscard]] protocol::CanFrameBytes boot();

  // A received frame (NMT, SDO or anything else: ignored, empty event).
  [[nodiscard]] CanopenEvent handle(std::uint32_t id, bool extended,
                                    std::span<const std::uint8_t> payload,
                                    const protocol::SdoWriteCheck& check = {});

  [[nodiscard]] protocol::NmtState state() const { return nmt_.state(); }
  [[nodiscard]] bool pdo_allowed() const { return protocol::nmt_allows_pdo(nmt_.state()); }
  [[nodiscard]] std::uint8_t node_id() const { return options_.objects.node_id; }
  // The heartbeat frame of the current state.
  [[nodiscard]] protocol::CanFrameBytes heartbeat() const;

  // The device's own values in the dictionary (error register, heartbeat time, COB-IDs, the
  // bias capture result).
  [[nodiscard]] protocol::ObjectDictionary& dictionary() { return od_; }
  [[nodiscard]] const protocol::ObjectDictionary& dictionary() const { return od_; }
  // New options (settings changed): the dictionary is rebuilt from them, the NMT state and a
  // transfer in progress stay.
  void reconfigure(CanopenNodeOptions options);
  // Options (a new node id) that apply at the next reset instead of the current ones; nullopt
  // withdraws them.
  void set_pending(std::optional<CanopenNodeOptions> options) { pending_ = std::move(options); }
  [[nodiscard]] bool has_pending() const { return pending_.has_value(); }
  // A reset node asked locally (the Modbus restart command): what an NMT reset node to this node
  // does, the event as handle() gives it.
  [[nodiscard]] CanopenEvent restart();

  // The PDO value objects 0x2000 + `pdo` (0: rate, 1: aux, 2: rate z, 3: diagnostic; what SDO
  // reads of them show, protocol/canopen_pdo_mapping.hpp), sub 1.. from the signals of `frame`
  // (laid out as `layout`), up to the first sub-index that maps no signal.
  void set_pdo_values(std::size_t pdo, const protocol::CanFrameLayout& layout,
                      const protocol::CanFrameBytes& frame);

  // An EMCY with this error code was sent: the newest entry of 0x1003 (code 0, "error reset or
  // no error", is not recorded).
  void record_emcy(std::uint16_t error_code);
  // 0x1003 subs 1..n, newest first.
  [[nodiscard]] const std::vector<std::uint32_t>& error_history() const { return errors_; }

 private:
  CanopenEvent reset(const protocol::NmtTransition& t);
  void write_error_history();

  CanopenNodeOptions options_;
  std::optional<CanopenNodeOptions> pending_;
  std::vector<std::uint32_t> errors_;  // newest first
  protocol::NmtStateMachine nmt_;
  protocol::ObjectDictionary od_;
  protocol::SdoServer sdo_;
};

}  // namespace gyrogate::gateway
