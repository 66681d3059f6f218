#include "posix/can_link_info.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "posix/errno_text.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

namespace {

// The attributes of a netlink attribute stream: calls `f(type, payload)` for each, returns false
// on a malformed one.
template <typename F>
bool for_each_attribute(std::span<const std::uint8_t> bytes, F&& f) {
  while (bytes.size() >= sizeof(nlattr)) {
    nlattr a;
    std::memcpy(&a, bytes.data(), sizeof a);
    if (a.nla_len < sizeof(nlattr) || a.nla_len > bytes.size()) return false;
    f(static_cast<std::uint16_t>(a.nla_type & NLA_TYPE_MASK),
      bytes.subspan(NLA_HDRLEN, a.nla_len - NLA_HDRLEN));
    const std::size_t step = NLA_ALIGN(a.nla_len);
    if (step >= bytes.size()) break;
    bytes = bytes.subspan(step);
  }
  return true;
}

std::uint32_t bitrate_of(std::span<const std::uint8_t> bittiming) {
  if (bittiming.size() < sizeof(std::uint32_t)) return 0;
  std::uint32_t bitrate = 0;  // struct can_bittiming's first member
  std::memcpy(&bitrate, bittiming.data(), sizeof bitrate);
  return bitrate;
}

}  // namespace

Expected<CanLinkInfo> parse_can_link_answer(std::span<const std::uint8_t> answer,
                                            const std::string& interface) {
  const std::string where = "CAN interface " + interface + " (rtnetlink)";
  while (answer.size() >= sizeof(nlmsghdr)) {
    nlmsghdr h;
    std::memcpy(&h, answer.data(), sizeof h);
    if (h.nlmsg_len < sizeof(nlmsghdr) || h.nlmsg_len > answer.size()) {
      return Error{where, "truncated netlink message"};
    }
    const auto payload = answer.subspan(NLMSG_HDRLEN, h.nlmsg_len - NLMSG_HDRLEN);
    if (h.nlmsg_type == NLMSG_ERROR) {
      nlmsgerr e{};
      if (payload.size() < sizeof e.error) return Error{where, "truncated netlink error"};
      std::memcpy(&e.error, payload.data(), sizeof e.error);
      if (e.error == 0) return Error{where, "no link in the answer"};
      if (-e.error == ENODEV) return Error{where, "no such interface"};
      return Error{where, describe_errno(-e.error)};
    }
    if (h.nlmsg_type == RTM_NEWLINK) {
      if (payload.size() < NLMSG_ALIGN(sizeof(ifinfomsg))) {
        return Error{where, "truncated RTM_NEWLINK"};
      }
      CanLinkInfo info;
      CanLinkBitrates rates;
      bool nested_ok = true;
      const bool ok = for_each_attribute(
          payload.subspan(NLMSG_ALIGN(sizeof(ifinfomsg))), [&](std::uint16_t type, auto value) {
            if (type != IFLA_LINKINFO) return;
            nested_ok &= for_each_attribute(value, [&](std::uint16_t t, auto v) {
              if (t == IFLA_INFO_KIND) {
                const char* text = reinterpret_cast<const char*>(v.data());
                info.kind.assign(text, ::strnlen(text, v.size()));
              } else if (t == IFLA_INFO_DATA) {
                nested_ok &= for_each_attribute(v, [&](std::uint16_t c, auto timing) {
                  if (c == IFLA_CAN_BITTIMING) rates.nominal_bps = bitrate_of(timing);
                  if (c == IFLA_CAN_DATA_BITTIMING) rates.data_bps = bitrate_of(timing);
                });
              }
            });
          });
      if (!ok || !nested_ok) return Error{where, "malformed netlink attribute"};
      if (rates.nominal_bps > 0) info.bitrates = rates;
      return info;
    }
    const std::size_t step = NLMSG_ALIGN(h.nlmsg_len);
    if (step >= answer.size()) break;
    answer = answer.subspan(step);
  }
  return Error{where, "no RTM_NEWLINK in the answer"};
}

Expected<CanLinkInfo> query_can_link(const std::string& interface) {
  const std::string where = "CAN interface " + interface + " (rtnetlink)";
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    return Error{where, "the name must be 1 to 15 characters"};
  }
  UniqueFd fd(::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE));
  if (fd.get() < 0) return Error{where, "netlink socket: " + describe_errno(errno)};
  // RTM_GETLINK by name: the header, an empty ifinfomsg, IFLA_IFNAME.
  struct Request {
    nlmsghdr header;
    ifinfomsg info;
    std::array<char, RTA_SPACE(IFNAMSIZ)> attributes;
  } request{};
  const std::size_t name_len = interface.size() + 1;
  rtattr name{};
  name.rta_type = IFLA_IFNAME;
  name.rta_len = static_cast<unsigned short>(RTA_LENGTH(name_len));
  std::memcpy(request.attributes.data(), &name, sizeof name);
  std::memcpy(request.attributes.data() + RTA_LENGTH(0), interface.c_str(), name_len);
  request.header.nlmsg_len =
      static_cast<std::uint32_t>(NLMSG_LENGTH(sizeof(ifinfomsg)) + RTA_SPACE(name_len));
  request.header.nlmsg_type = RTM_GETLINK;
  request.header.nlmsg_flags = NLM_F_REQUEST;
  request.header.nlmsg_seq = 1;
  request.info.ifi_family = AF_UNSPEC;
  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  if (::sendto(fd.get(), &request, request.header.nlmsg_len, 0,
               reinterpret_cast<const sockaddr*>(&kernel), sizeof kernel) < 0) {
    return Error{where, "netlink send: " + describe_errno(errno)};
  }
  std::array<std::uint8_t, 16384> buffer;
  ssize_t n = 0;
  do {
    n = ::recv(fd.get(), buffer.data(), buffer.size(), 0);
  } while (n < 0 && errno == EINTR);
  if (n < 0) return Error{where, "netlink receive: " + describe_errno(errno)};
  return parse_can_link_answer(std::span(buffer.data(), static_cast<std::size_t>(n)), interface);
}

}  // namespace gyrogate::posix
