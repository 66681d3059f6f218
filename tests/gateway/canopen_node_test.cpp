// The gateway's CANopen node: boot-up, NMT commands and what they allow, SDO requests answered
// on 0x580 + node, the heartbeat of each state, resets. Frames byte by byte.
#include "gateway/canopen_node.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

namespace gyrogate::gateway {
namespace {

using protocol::NmtState;
using ::testing::ElementsAre;

CanopenNodeOptions node5(bool start_operational) {
  CanopenNodeOptions o;
  o.objects.node_id = 5;
  o.objects.rate_id = 0x185;
  o.objects.aux_id = 0x285;
  o.objects.diagnostic_id = 0x485;
  o.heartbeat_id = 0x705;
  o.start_operational = start_operational;
  return o;
}

std::vector<std::uint8_t> bytes(const protocol::CanFrameBytes& f) {
  return {f.data.begin(), f.data.begin() + f.dlc};
}

CanopenEvent nmt(CanopenNode& n, std::uint8_t cs, std::uint8_t node) {
  const std::vector<std::uint8_t> p = {cs, node};
  return n.handle(0x000, false, p);
}

CanopenEvent sdo(CanopenNode& n, std::vector<std::uint8_t> request) {
  return n.handle(0x605, false, request);
}

TEST(CanopenNodeTest, BootUpThenPreOperationalOrOperational) {
  CanopenNode pre(node5(false));
  const protocol::CanFrameBytes boot = pre.boot();
  EXPECT_EQ(boot.id, 0x705U);
  EXPECT_THAT(bytes(boot), ElementsAre(0x00));
  EXPECT_EQ(pre.state(), NmtState::kPreOperational);
  EXPECT_FALSE(pre.pdo_allowed());
  EXPECT_THAT(bytes(pre.heartbeat()), ElementsAre(0x7F));

  CanopenNode op(node5(true));
  (void)op.boot();
  EXPECT_EQ(op.state(), NmtState::kOperational);
  EXPECT_TRUE(op.pdo_allowed());
  EXPECT_THAT(bytes(op.heartbeat()), ElementsAre(0x05));
}

TEST(CanopenNodeTest, NmtCommandsToUsOrAllAreObeyed) {
  CanopenNode n(node5(false));
  (void)n.boot();
  EXPECT_EQ(nmt(n, 0x01, 5).nmt->state, NmtState::kOperational);
  EXPECT_TRUE(n.pdo_allowed());
  EXPECT_FALSE(nmt(n, 0x02, 6).nmt.has_value());  // another node's
  EXPECT_TRUE(n.pdo_allowed());
  EXPECT_EQ(nmt(n, 0x02, 0).nmt->state, NmtState::kStopped);  // all nodes
  EXPECT_FALSE(n.pdo_allowed());
  EXPECT_THAT(bytes(n.heartbeat()), ElementsAre(0x04));
  // Stopped: no SDO answer.
  EXPECT_TRUE(sdo(n, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}).frames.empty());
  EXPECT_EQ(nmt(n, 0x80, 5).nmt->state, NmtState::kPreOperational);
  EXPECT_EQ(sdo(n, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}).frames.size(), 1U);
}

TEST(CanopenNodeTest, ResetsSendTheBootUpAndRestoreTheDictionary) {
  CanopenNode n(node5(true));
  (void)n.boot();
  const CanopenEvent w = sdo(n, {0x2B, 0x17, 0x10, 0x00, 0xFA, 0x00, 0, 0});
  ASSERT_TRUE(w.write.has_value());
  EXPECT_EQ(n.dictionary().find(protocol::kOdHeartbeatTime, 0)->value, 250U);
  (void)nmt(n, 0x02, 5);
  const CanopenEvent r = nmt(n, 0x82, 5);  // reset communication
  ASSERT_EQ(r.frames.size(), 1U);
  EXPECT_EQ(r.frames[0].id, 0x705U);
  EXPECT_THAT(bytes(r.frames[0]), ElementsAre(0x00));
  EXPECT_TRUE(r.nmt->reset_communication);
  EXPECT_EQ(n.state(), NmtState::kOperational);  // starts operational by itself
  EXPECT_EQ(n.dictionary().find(protocol::kOdHeartbeatTime, 0)->value, 1000U);
  EXPECT_TRUE(nmt(n, 0x81, 0).nmt->reset_node);
}

TEST(CanopenNodeTest, SdoAnswersOn0x580PlusNode) {
  CanopenNode n(node5(false));
  (void)n.boot();
  const CanopenEvent e = sdo(n, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0});
  ASSERT_EQ(e.frames.size(), 1U);
  EXPECT_EQ(e.frames[0].id, 0x585U);
  EXPECT_THAT(bytes(e.frames[0]), ElementsAre(0x43, 0x18, 0x10, 0x01, 0, 0, 0, 0));
  // COB-ID of TPDO1 (0x185) and the error register as the gateway sets it.
  n.dictionary().set_value(protocol::kOdErrorRegister, 0, 0x11);
  EXPECT_THAT(bytes(sdo(n, {0x40, 0x01, 0x10, 0x00, 0, 0, 0, 0}).frames[0]),
              ElementsAre(0x4F, 0x01, 0x10, 0x00, 0x11, 0, 0, 0));
  EXPECT_THAT(bytes(sdo(n, {0x40, 0x00, 0x18, 0x01, 0, 0, 0, 0}).frames[0]),
              ElementsAre(0x43, 0x00, 0x18, 0x01, 0x85, 0x01, 0, 0));
  // Another node's SDO channel and extended ids are not ours.
  EXPECT_TRUE(n.handle(0x606, false, std::vector<std::uint8_t>(8, 0x40)).frames.empty());
  EXPECT_TRUE(n.handle(0x605, true, std::vector<std::uint8_t>(8, 0x40)).frames.empty());
  // A write check can refuse.
  const std::vector<std::uint8_t> capture = {0x2F, 0x00, 0x21, 0x01, 1, 0, 0, 0};
  const CanopenEvent refused = n.handle(0x605, false, capture, [](const protocol::SdoWrite&) {
    return protocol::kSdoAbortDeviceState;
  });
  EXPECT_THAT(bytes(refused.frames[0]), ElementsAre(0x80, 0x00, 0x21, 0x01, 0x22, 0, 0, 0x08));
  EXPECT_FALSE(refused.write.has_value());
}

std::uint32_t u32_of(const protocol::CanFrameBytes& f) {
  return f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) |
         (static_cast<std::uint32_t>(f.data[7]) << 24);
}

// 0x1003: each EMCY code recorded, newest at sub 1, at most kOdErrorHistoryLength; a write of 0
// to sub 0 clears it; another value is refused; it survives a reconfigure and a reset.
TEST(CanopenNodeTest, PreDefinedErrorFieldKeepsTheEmcyHistory) {
  CanopenNode n(node5(true));
  (void)n.boot();
  n.record_emcy(0x8110);
  n.record_emcy(0);  // "no error" (a clearing) is not recorded
  n.record_emcy(0x5000);
  EXPECT_EQ(bytes(sdo(n, {0x40, 0x03, 0x10, 0x00, 0, 0, 0, 0}).frames[0])[4], 2);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x03, 0x10, 0x01, 0, 0, 0, 0}).frames[0]), 0x5000U);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x03, 0x10, 0x02, 0, 0, 0, 0}).frames[0]), 0x8110U);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x03, 0x10, 0x03, 0, 0, 0, 0}).frames[0]), 0U);
  for (std::uint16_t code = 1; code <= 10; ++code) n.record_emcy(code);
  EXPECT_EQ(n.error_history().size(), protocol::kOdErrorHistoryLength);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x03, 0x10, 0x01, 0, 0, 0, 0}).frames[0]), 10U);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x03, 0x10, 0x08, 0, 0, 0, 0}).frames[0]), 3U);
  n.reconfigure(node5(true));
  (void)nmt(n, 0x81, 5);
  EXPECT_EQ(bytes(sdo(n, {0x40, 0x03, 0x10, 0x00, 0, 0, 0, 0}).frames[0])[4], 8);
  // Sub 1 is read-only; sub 0 takes 0 only (0x06090030 otherwise).
  EXPECT_THAT(bytes(sdo(n, {0x23, 0x03, 0x10, 0x01, 0, 0, 0, 0}).frames[0]),
              ElementsAre(0x80, 0x03, 0x10, 0x01, 0x02, 0x00, 0x01, 0x06));
  EXPECT_THAT(bytes(sdo(n, {0x2F, 0x03, 0x10, 0x00, 1, 0, 0, 0}).frames[0]),
              ElementsAre(0x80, 0x03, 0x10, 0x00, 0x30, 0x00, 0x09, 0x06));
  const CanopenEvent clear = sdo(n, {0x2F, 0x03, 0x10, 0x00, 0, 0, 0, 0});
  EXPECT_THAT(bytes(clear.frames[0]), ElementsAre(0x60, 0x03, 0x10, 0x00, 0, 0, 0, 0));
  EXPECT_TRUE(n.error_history().empty());
  EXPECT_EQ(bytes(sdo(n, {0x40, 0x03, 0x10, 0x00, 0, 0, 0, 0}).frames[0])[4], 0);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x03, 0x10, 0x01, 0, 0, 0, 0}).frames[0]), 0U);
}

// 0x1010 / 0x1011 sub 1: only the signature is accepted (0x08000020 otherwise, before the
// gateway's check is asked); an accepted write is reported and the entry reads 1 again.
TEST(CanopenNodeTest, StoreAndRestoreTakeOnlyTheirSignatures) {
  CanopenNode n(node5(true));
  (void)n.boot();
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x10, 0x10, 0x01, 0, 0, 0, 0}).frames[0]), 1U);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x11, 0x10, 0x01, 0, 0, 0, 0}).frames[0]), 1U);
  int asked = 0;
  const auto check = [&asked](const protocol::SdoWrite&) -> std::uint32_t {
    ++asked;
    return 0;
  };
  // "load" to store, "save" to restore, a number: refused, the check never asked.
  for (const auto& [index, value] : std::vector<std::pair<std::uint8_t, std::uint32_t>>{
           {0x10, protocol::kOdRestoreSignature}, {0x11, protocol::kOdStoreSignature}, {0x10, 1}}) {
    const std::vector<std::uint8_t> r = {0x23,
                                         index,
                                         0x10,
                                         0x01,
                                         static_cast<std::uint8_t>(value),
                                         static_cast<std::uint8_t>(value >> 8),
                                         static_cast<std::uint8_t>(value >> 16),
                                         static_cast<std::uint8_t>(value >> 24)};
    const CanopenEvent e = n.handle(0x605, false, r, check);
    EXPECT_THAT(bytes(e.frames[0]), ElementsAre(0x80, index, 0x10, 0x01, 0x20, 0, 0, 0x08));
    EXPECT_FALSE(e.write.has_value());
  }
  EXPECT_EQ(asked, 0);
  // 's' 'a' 'v' 'e' and 'l' 'o' 'a' 'd' as the bytes of the download.
  const CanopenEvent save = n.handle(
      0x605, false, std::vector<std::uint8_t>{0x23, 0x10, 0x10, 0x01, 's', 'a', 'v', 'e'}, check);
  EXPECT_THAT(bytes(save.frames[0]), ElementsAre(0x60, 0x10, 0x10, 0x01, 0, 0, 0, 0));
  ASSERT_TRUE(save.write.has_value());
  EXPECT_EQ(save.write->value, protocol::kOdStoreSignature);
  const CanopenEvent load = n.handle(
      0x605, false, std::vector<std::uint8_t>{0x23, 0x11, 0x10, 0x01, 'l', 'o', 'a', 'd'}, check);
  ASSERT_TRUE(load.write.has_value());
  EXPECT_EQ(load.write->value, protocol::kOdRestoreSignature);
  EXPECT_EQ(asked, 2);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x10, 0x10, 0x01, 0, 0, 0, 0}).frames[0]), 1U);
  EXPECT_EQ(u32_of(sdo(n, {0x40, 0x11, 0x10, 0x01, 0, 0, 0, 0}).frames[0]), 1U);
  // A failed store: the gateway's check gives the abort.
  const CanopenEvent failed =
      n.handle(0x605, false, std::vector<std::uint8_t>{0x23, 0x10, 0x10, 0x01, 's', 'a', 'v', 'e'},
               [](const protocol::SdoWrite&) { return protocol::kOdAbortStore; });
  EXPECT_THAT(bytes(failed.frames[0]), ElementsAre(0x80, 0x10, 0x10, 0x01, 0x20, 0, 0, 0x08));
}

// A pending node id applies at the next reset (NMT reset node / communication, restart()): the
// boot-up on the new heartbeat id, SDO on the new channel; never before.
TEST(CanopenNodeTest, PendingNodeIdAppliesAtTheNextReset) {
  CanopenNode n(node5(true));
  (void)n.boot();
  CanopenNodeOptions seven = node5(true);
  seven.objects.node_id = 7;
  seven.objects.rate_id = 0x187;
  seven.heartbeat_id = 0x707;
  n.set_pending(seven);
  EXPECT_TRUE(n.has_pending());
  EXPECT_EQ(n.node_id(), 5);
  EXPECT_EQ(sdo(n, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}).frames.size(), 1U);  // still node 5
  (void)nmt(n, 0x02, 7);                                                      // not ours yet
  EXPECT_EQ(n.state(), NmtState::kOperational);
  const CanopenEvent r = nmt(n, 0x81, 5);
  ASSERT_EQ(r.frames.size(), 1U);
  EXPECT_EQ(r.frames[0].id, 0x707U);
  EXPECT_THAT(bytes(r.frames[0]), ElementsAre(0x00));
  EXPECT_EQ(n.node_id(), 7);
  EXPECT_FALSE(n.has_pending());
  EXPECT_TRUE(sdo(n, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}).frames.empty());
  const CanopenEvent a =
      n.handle(0x607, false, std::vector<std::uint8_t>{0x40, 0x00, 0x18, 0x01, 0, 0, 0, 0});
  ASSERT_EQ(a.frames.size(), 1U);
  EXPECT_EQ(a.frames[0].id, 0x587U);
  EXPECT_EQ(u32_of(a.frames[0]), 0x187U);
  // restart(): the same as a reset node asked on the bus, with a pending id again.
  n.set_pending(node5(true));
  const CanopenEvent local = n.restart();
  ASSERT_EQ(local.frames.size(), 1U);
  EXPECT_EQ(local.frames[0].id, 0x705U);
  ASSERT_TRUE(local.nmt.has_value());
  EXPECT_TRUE(local.nmt->reset_node);
  EXPECT_EQ(n.node_id(), 5);
  EXPECT_EQ(n.state(), NmtState::kOperational);
}

}  // namespace
}  // namespace gyrogate::gateway
