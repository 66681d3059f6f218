// posix/can_link_info.hpp: the parser on answers built here as the kernel builds them (the
// kernels here have no CAN driver with a bit rate), and the real query on interfaces every
// kernel has ("lo") and none has.
#include "posix/can_link_info.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace gyrogate::posix {
namespace {

using Bytes = std::vector<std::uint8_t>;

void pad(Bytes& b) {
  while (b.size() % 4 != 0) b.push_back(0);
}

// One netlink attribute (header, payload, padding).
Bytes attribute(std::uint16_t type, const Bytes& payload) {
  nlattr a{};
  a.nla_type = type;
  a.nla_len = static_cast<std::uint16_t>(NLA_HDRLEN + payload.size());
  Bytes b(reinterpret_cast<const std::uint8_t*>(&a),
          reinterpret_cast<const std::uint8_t*>(&a) + sizeof a);
  b.insert(b.end(), payload.begin(), payload.end());
  pad(b);
  return b;
}

Bytes text(const std::string& s) {
  Bytes b(s.begin(), s.end());
  b.push_back(0);
  return b;
}

Bytes bittiming(std::uint32_t bitrate) {
  can_bittiming t{};
  t.bitrate = bitrate;
  t.sample_point = 875;
  const auto* p = reinterpret_cast<const std::uint8_t*>(&t);
  return Bytes(p, p + sizeof t);
}

Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes b;
  for (const Bytes& p : parts) b.insert(b.end(), p.begin(), p.end());
  return b;
}

Bytes message(std::uint16_t type, const Bytes& payload) {
  nlmsghdr h{};
  h.nlmsg_type = type;
  h.nlmsg_len = static_cast<std::uint32_t>(NLMSG_HDRLEN + payload.size());
  Bytes b(reinterpret_cast<const std::uint8_t*>(&h),
          reinterpret_cast<const std::uint8_t*>(&h) + sizeof h);
  b.insert(b.end(), payload.begin(), payload.end());
  pad(b);
  return b;
}

Bytes new_link(const Bytes& attributes) {
  ifinfomsg info{};
  info.ifi_index = 3;
  const auto* p = reinterpret_cast<const std::uint8_t*>(&info);
  return message(RTM_NEWLINK, concat({Bytes(p, p + sizeof info), attributes}));
}

TEST(CanLinkInfo, ReadsTheNominalAndDataBitRateOfACanController) {
  const Bytes answer = new_link(
      concat({attribute(IFLA_IFNAME, text("can0")),
              attribute(IFLA_LINKINFO,
                        concat({attribute(IFLA_INFO_KIND, text("can")),
                                attribute(IFLA_INFO_DATA,
                                          concat({attribute(IFLA_CAN_BITTIMING, bittiming(500000)),
                                                  attribute(IFLA_CAN_DATA_BITTIMING,
                                                            bittiming(2000000))}))}))}));
  const auto info = parse_can_link_answer(answer, "can0");
  ASSERT_TRUE(info) << info.error().message();
  EXPECT_EQ(info.value().kind, "can");
  ASSERT_TRUE(info.value().bitrates);
  EXPECT_EQ(info.value().bitrates->nominal_bps, 500000U);
  EXPECT_EQ(info.value().bitrates->data_bps, 2000000U);
}

TEST(CanLinkInfo, AClassicControllerHasNoDataBitRate) {
  const Bytes answer = new_link(attribute(
      IFLA_LINKINFO,
      concat({attribute(IFLA_INFO_KIND, text("can")),
              attribute(IFLA_INFO_DATA, attribute(IFLA_CAN_BITTIMING, bittiming(1000000)))})));
  const auto info = parse_can_link_answer(answer, "can0");
  ASSERT_TRUE(info) << info.error().message();
  EXPECT_EQ(info.value().bitrates, (CanLinkBitrates{1000000, 0}));
}

TEST(CanLinkInfo, AVcanHasNoBitRate) {
  const Bytes answer =
      new_link(concat({attribute(IFLA_IFNAME, text("vcan0")),
                       attribute(IFLA_LINKINFO, attribute(IFLA_INFO_KIND, text("vcan")))}));
  const auto info = parse_can_link_answer(answer, "vcan0");
  ASSERT_TRUE(info) << info.error().message();
  EXPECT_EQ(info.value().kind, "vcan");
  EXPECT_FALSE(info.value().bitrates);
}

TEST(CanLinkInfo, AnErrorAnswerNamesTheInterface) {
  nlmsgerr e{};
  e.error = -ENODEV;
  const auto* p = reinterpret_cast<const std::uint8_t*>(&e);
  const auto info = parse_can_link_answer(message(NLMSG_ERROR, Bytes(p, p + sizeof e)), "can7");
  ASSERT_FALSE(info);
  EXPECT_EQ(info.error().message(), "CAN interface can7 (rtnetlink): no such interface");
}

TEST(CanLinkInfo, ATruncatedAnswerIsAnError) {
  Bytes answer = new_link(attribute(IFLA_LINKINFO, attribute(IFLA_INFO_KIND, text("can"))));
  answer.resize(answer.size() - 8);
  EXPECT_FALSE(parse_can_link_answer(answer, "can0"));
  EXPECT_FALSE(parse_can_link_answer(Bytes{1, 2, 3}, "can0"));
}

TEST(CanLinkInfo, TheKernelAnswersForLoopbackWithoutABitRate) {
  const auto info = query_can_link("lo");
  ASSERT_TRUE(info) << info.error().message();
  EXPECT_FALSE(info.value().bitrates);
}

TEST(CanLinkInfo, TheKernelSaysWhenThereIsNoSuchInterface) {
  const auto info = query_can_link("gyrogate-none");
  ASSERT_FALSE(info);
  EXPECT_EQ(info.error().message(), "CAN interface gyrogate-none (rtnetlink): no such interface");
}

}  // namespace
}  // namespace gyrogate::posix
