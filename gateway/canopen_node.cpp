#include "gateway/canopen_node.hpp"

#include <algorithm>
#include <utility>

#include "protocol/canopen_pdo_mapping.hpp"

namespace gyrogate::gateway {

using protocol::NmtState;

namespace {

NmtState start_state(const CanopenNodeOptions& o) {
  return o.start_operational ? NmtState::kOperational : NmtState::kPreOperational;
}

}  // namespace

CanopenNode::CanopenNode(CanopenNodeOptions options)
    : options_(std::move(options)),
      nmt_(start_state(options_)),
      od_(protocol::make_gateway_object_dictionary(options_.objects)) {}

protocol::CanFrameBytes CanopenNode::boot() {
  nmt_ = protocol::NmtStateMachine(start_state(options_));
  return protocol::encode_nmt_heartbeat(options_.heartbeat_id, options_.extended_ids,
                                        NmtState::kBootUp);
}

protocol::CanFrameBytes CanopenNode::heartbeat() const {
  return protocol::encode_nmt_heartbeat(options_.heartbeat_id, options_.extended_ids, nmt_.state());
}

void CanopenNode::reconfigure(CanopenNodeOptions options) {
  const protocol::ObjectDictionary before = od_;
  options_ = std::move(options);
  od_ = protocol::make_gateway_object_dictionary(options_.objects);
  // The device's live values survive (error register, the last bias capture result).
  for (const auto& [index, sub] :
       {std::pair{protocol::kOdErrorRegister, std::uint8_t{0}},
        std::pair{protocol::kOdBiasCapture, protocol::kOdBiasCaptureResult}}) {
    if (const protocol::OdEntry* e = before.find(index, sub)) od_.set_value(index, sub, e->value);
  }
  write_error_history();
}

void CanopenNode::write_error_history() {
  od_.set_value(protocol::kOdErrorHistory, 0, static_cast<std::uint32_t>(errors_.size()));
  for (std::uint8_t n = 1; n <= protocol::kOdErrorHistoryLength; ++n) {
    od_.set_value(protocol::kOdErrorHistory, n, n <= errors_.size() ? errors_[n - 1U] : 0U);
  }
}

void CanopenNode::record_emcy(std::uint16_t error_code) {
  if (error_code == 0) return;
  errors_.insert(errors_.begin(), error_code);
  if (errors_.size() > protocol::kOdErrorHistoryLength)
    errors_.resize(protocol::kOdErrorHistoryLength);
  write_error_history();
}

CanopenEvent CanopenNode::reset(const protocol::NmtTransition& t) {
  CanopenEvent event;
  // Communication (and application) values back to the configured ones (a pending node id now
  // applies); the boot-up frame goes first.
  if (pending_) {
    CanopenNodeOptions next = std::move(*pending_);
    pending_.reset();
    reconfigure(std::move(next));
  } else {
    reconfigure(options_);
  }
  event.frames.push_back(protocol::encode_nmt_heartbeat(options_.heartbeat_id,
                                                        options_.extended_ids, NmtState::kBootUp));
  event.nmt = t;
  return event;
}

CanopenEvent CanopenNode::restart() {
  return reset(nmt_.apply(protocol::NmtCommand::kResetNode, start_state(options_)));
}

CanopenEvent CanopenNode::handle(std::uint32_t id, bool extended,
                                 std::span<const std::uint8_t> payload,
                                 const protocol::SdoWriteCheck& check) {
  CanopenEvent event;
  const std::uint8_t node = options_.objects.node_id;
  if (const auto command = protocol::parse_nmt_command(id, extended, payload, node)) {
    const protocol::NmtTransition t = nmt_.apply(*command, start_state(options_));
    if (t.reset_communication) return reset(t);
    event.nmt = t;
    return event;
  }
  if (!extended && id == protocol::kCanSdoRequestBaseId + node &&
      protocol::nmt_allows_sdo(nmt_.state())) {
    const auto checked = [&check](const protocol::SdoWrite& w) -> std::uint32_t {
      if (const std::uint32_t code = protocol::check_store_signature(w.index, w.subindex, w.value);
          code != 0) {
        return code;
      }
      return check ? check(w) : 0;
    };
    const protocol::SdoReply r = sdo_.handle(payload, od_, checked);
    if (r.write) {
      const protocol::SdoWrite& w = *r.write;
      if (w.index == protocol::kOdErrorHistory && w.subindex == 0) {
        errors_.clear();  // only 0 is accepted
        write_error_history();
      } else if ((w.index == protocol::kOdStoreParameters ||
                  w.index == protocol::kOdRestoreDefaults) &&
                 w.subindex == protocol::kOdStoreAll) {
        od_.set_value(w.index, w.subindex, protocol::kOdStoreOnCommand);
      }
    }
    if (r.response) {
      protocol::CanFrameBytes f;
      f.id = protocol::kCanSdoResponseBaseId + node;
      f.dlc = 8;
      std::copy(r.response->begin(), r.response->end(), f.data.begin());
      event.frames.push_back(f);
    }
    event.write = r.write;
  }
  return event;
}

void CanopenNode::set_pdo_values(std::size_t pdo, const protocol::CanFrameLayout& layout,
                                 const protocol::CanFrameBytes& frame) {
  const auto index = static_cast<std::uint16_t>(protocol::kOdPdoValuesBase + pdo);
  for (std::uint8_t sub = 1;; ++sub) {
    const auto v = protocol::pdo_object_value(layout, sub, frame);
    if (!v || !od_.set_value(index, sub, *v)) break;
  }
}

}  // namespace gyrogate::gateway
