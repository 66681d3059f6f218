// The bit rates of a CAN interface as the kernel has them: an rtnetlink RTM_GETLINK request for
// the interface, answered with RTM_NEWLINK whose IFLA_LINKINFO -> IFLA_INFO_DATA holds
// IFLA_CAN_BITTIMING (struct can_bittiming: the nominal bit rate first) and, on a CAN FD
// controller with FD on, IFLA_CAN_DATA_BITTIMING. A vcan (IFLA_INFO_KIND "vcan") or any other
// interface without bit timing has none.
//
// The query opens an AF_NETLINK socket (NETLINK_ROUTE) for one request and closes it; the
// systemd unit must allow AF_NETLINK (RestrictAddressFamilies). Callable from any thread; the
// query blocks for one netlink round trip (the kernel answers at once).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "base/expected.hpp"

namespace gyrogate::posix {

struct CanLinkBitrates {
  std::uint32_t nominal_bps = 0;
  std::uint32_t data_bps = 0;  // 0: none (classic controller, FD off)

  friend bool operator==(const CanLinkBitrates&, const CanLinkBitrates&) = default;
};

// What the kernel said about one interface.
struct CanLinkInfo {
  std::string kind;                         // IFLA_INFO_KIND: "can", "vcan", ... ("" if none)
  std::optional<CanLinkBitrates> bitrates;  // none: no IFLA_CAN_BITTIMING or a bit rate of 0
};

// Parses the kernel's answer to RTM_GETLINK (one or more netlink messages in `answer`): the
// first RTM_NEWLINK, or the Error of an NLMSG_ERROR (e.g. ENODEV: "no such interface") or of a
// truncated or malformed message. `interface` names the interface in errors. Pure.
[[nodiscard]] Expected<CanLinkInfo> parse_can_link_answer(std::span<const std::uint8_t> answer,
                                                          const std::string& interface);

// Asks the kernel about `interface` (at most 15 characters). Errors: the socket refused
// (EAFNOSUPPORT in a sandbox without AF_NETLINK), no such interface, no answer.
[[nodiscard]] Expected<CanLinkInfo> query_can_link(const std::string& interface);

}  // namespace gyrogate::posix
