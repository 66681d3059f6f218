// The SDO server over the gateway's object dictionary: requests and answers byte by byte
// (expedited upload and download, segmented upload of the strings, every abort), the EDS made
// from the same table, and the committed config/gyrogate.eds.
#include "protocol/canopen_sdo.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/committed_file.hpp"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/canopen_object_dictionary.hpp"
#include "protocol/canopen_pdo_mapping.hpp"

namespace gyrogate::protocol {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

class SdoTest : public ::testing::Test {
 protected:
  SdoReply send(std::vector<std::uint8_t> request, const SdoWriteCheck& check = {}) {
    return server_.handle(request, od_, check);
  }
  SdoPayload answer(std::vector<std::uint8_t> request) {
    const SdoReply r = send(std::move(request));
    EXPECT_TRUE(r.response.has_value());
    return r.response.value_or(SdoPayload{});
  }
  // The whole segmented upload of a string object.
  std::string upload_string(std::uint16_t index) {
    const SdoPayload init = answer({0x40, static_cast<std::uint8_t>(index),
                                    static_cast<std::uint8_t>(index >> 8), 0, 0, 0, 0, 0});
    EXPECT_EQ(init[0], 0x41);
    const std::uint32_t size = init[4] | (init[5] << 8) | (init[6] << 16) | (init[7] << 24);
    std::string text;
    bool toggle = false;
    for (int i = 0; i < 100; ++i) {
      const SdoPayload seg =
          answer({static_cast<std::uint8_t>(0x60 | (toggle ? 0x10 : 0)), 0, 0, 0, 0, 0, 0, 0});
      EXPECT_EQ(seg[0] & 0xE0, 0x00);
      EXPECT_EQ((seg[0] & 0x10) != 0, toggle);
      const int n = 7 - ((seg[0] >> 1) & 0x07);
      text.append(seg.begin() + 1, seg.begin() + 1 + n);
      if ((seg[0] & 0x01) != 0) break;
      toggle = !toggle;
    }
    EXPECT_EQ(text.size(), size);
    EXPECT_FALSE(server_.upload_in_progress());
    return text;
  }

  GatewayObjectParams params_ = [] {
    GatewayObjectParams p;
    p.node_id = 5;
    p.rate_id = 0x185;
    p.aux_id = 0x285;
    p.diagnostic_id = 0x485;
    p.rate_z_id.reset();  // a two-axis gyro
    p.emcy_id = 0x085;
    p.identity.serial = 0x12345678;
    return p;
  }();
  ObjectDictionary od_ = make_gateway_object_dictionary(params_);
  SdoServer server_;
};

TEST_F(SdoTest, ExpeditedUploadOfEachSize) {
  // 0x1000 device type, UNSIGNED32 0
  EXPECT_THAT(answer({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x00, 0x10, 0x00, 0, 0, 0, 0));
  // 0x1001 error register, UNSIGNED8: 0x4F
  od_.set_value(kOdErrorRegister, 0, 0x11);
  EXPECT_THAT(answer({0x40, 0x01, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x4F, 0x01, 0x10, 0x00, 0x11, 0, 0, 0));
  // 0x1017 heartbeat 1000 ms = 0x03E8, UNSIGNED16: 0x4B
  EXPECT_THAT(answer({0x40, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x4B, 0x17, 0x10, 0x00, 0xE8, 0x03, 0, 0));
  // 0x1018 sub 0 = 4, sub 2 product code, sub 4 serial
  EXPECT_THAT(answer({0x40, 0x18, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x4F, 0x18, 0x10, 0x00, 4, 0, 0, 0));
  EXPECT_THAT(answer({0x40, 0x18, 0x10, 0x02, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x18, 0x10, 0x02, 0x01, 0x00, 0x47, 0x47));
  EXPECT_THAT(answer({0x40, 0x18, 0x10, 0x04, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x18, 0x10, 0x04, 0x78, 0x56, 0x34, 0x12));
  // TPDO1 COB-ID 0x185, transmission type 0xFF
  EXPECT_THAT(answer({0x40, 0x00, 0x18, 0x01, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x00, 0x18, 0x01, 0x85, 0x01, 0, 0));
  EXPECT_THAT(answer({0x40, 0x00, 0x18, 0x02, 0, 0, 0, 0}),
              ElementsAre(0x4F, 0x00, 0x18, 0x02, 0xFF, 0, 0, 0));
  // TPDO3 (no z axis): bit 31 set, "not valid"
  EXPECT_THAT(answer({0x40, 0x02, 0x18, 0x01, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x02, 0x18, 0x01, 0x85, 0x03, 0x00, 0x80));
  // A PDO value (0x2000 sub 1, rate_x, INTEGER24): three bytes, 0x47; the mapping entry of
  // 0x1A00 sub 1, UNSIGNED32.
  od_.set_value(kOdPdoValuesBase, 1, 0xFFC000);  // -1 deg/s at 2^-14 deg/s
  EXPECT_THAT(answer({0x40, 0x00, 0x20, 0x01, 0, 0, 0, 0}),
              ElementsAre(0x47, 0x00, 0x20, 0x01, 0x00, 0xC0, 0xFF, 0));
  EXPECT_THAT(answer({0x40, 0x00, 0x1A, 0x01, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x00, 0x1A, 0x01, 0x18, 0x01, 0x00, 0x20));
  // The request's bytes 4-7 are ignored by an upload.
  EXPECT_THAT(answer({0x40, 0x00, 0x10, 0x00, 1, 2, 3, 4}),
              ElementsAre(0x43, 0x00, 0x10, 0x00, 0, 0, 0, 0));
}

TEST_F(SdoTest, SegmentedUploadOfTheStrings) {
  EXPECT_EQ(upload_string(kOdDeviceName), "gyrogate");  // 8 bytes: 7 + 1
  EXPECT_EQ(upload_string(kOdHardwareVersion), params_.identity.hardware_version);
  EXPECT_EQ(upload_string(kOdSoftwareVersion), gyrogate_identity().version());
}

TEST_F(SdoTest, SegmentedUploadBytes) {
  // "gyrogate": initiate 0x41 size 8, then 7 bytes (t=0, n=7: 0x00), then 1 byte last (t=1,
  // 6 unused, c: 0x10 | 6 << 1 | 1 = 0x1D)
  EXPECT_THAT(answer({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x41, 0x08, 0x10, 0x00, 8, 0, 0, 0));
  EXPECT_THAT(answer({0x60, 0, 0, 0, 0, 0, 0, 0}),
              ElementsAre(0x00, 'g', 'y', 'r', 'o', 'g', 'a', 't'));
  EXPECT_TRUE(server_.upload_in_progress());
  EXPECT_THAT(answer({0x70, 0, 0, 0, 0, 0, 0, 0}), ElementsAre(0x1D, 'e', 0, 0, 0, 0, 0, 0));
  EXPECT_FALSE(server_.upload_in_progress());
  // No upload in progress any more: an upload segment is not valid.
  EXPECT_THAT(answer({0x60, 0, 0, 0, 0, 0, 0, 0}),
              ElementsAre(0x80, 0, 0, 0, 0x01, 0x00, 0x04, 0x05));
}

TEST_F(SdoTest, ToggleBitErrorAbortsTheUpload) {
  answer({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0});
  // First segment must have t = 0.
  EXPECT_THAT(answer({0x70, 0, 0, 0, 0, 0, 0, 0}),
              ElementsAre(0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05));
  EXPECT_FALSE(server_.upload_in_progress());
}

TEST_F(SdoTest, ClientAbortEndsTheUploadWithoutAnswer) {
  answer({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0});
  const SdoReply r = send({0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x00, 0x08});
  EXPECT_FALSE(r.response.has_value());
  EXPECT_FALSE(server_.upload_in_progress());
}

TEST_F(SdoTest, ExpeditedDownloadOfTheHeartbeatTime) {
  // 0x2B: 2 bytes; 250 ms = 0x00FA
  const SdoReply r = send({0x2B, 0x17, 0x10, 0x00, 0xFA, 0x00, 0, 0});
  ASSERT_TRUE(r.response.has_value());
  EXPECT_THAT(*r.response, ElementsAre(0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0));
  ASSERT_TRUE(r.write.has_value());
  EXPECT_EQ(*r.write, (SdoWrite{kOdHeartbeatTime, 0, 250}));
  EXPECT_EQ(od_.find(kOdHeartbeatTime, 0)->value, 250U);
  EXPECT_THAT(answer({0x40, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x4B, 0x17, 0x10, 0x00, 0xFA, 0x00, 0, 0));
  // 0x22: size not indicated, taken as the object's 2 bytes.
  EXPECT_THAT(answer({0x22, 0x17, 0x10, 0x00, 0x00, 0x00, 0xAA, 0xBB}),
              ElementsAre(0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0));
  EXPECT_EQ(od_.find(kOdHeartbeatTime, 0)->value, 0U);
}

TEST_F(SdoTest, DownloadAborts) {
  // read-only: 0x1018 sub 1 (0x06010002)
  EXPECT_THAT(answer({0x23, 0x18, 0x10, 0x01, 1, 0, 0, 0}),
              ElementsAre(0x80, 0x18, 0x10, 0x01, 0x02, 0x00, 0x01, 0x06));
  // const: 0x1008 string
  EXPECT_THAT(answer({0x2F, 0x08, 0x10, 0x00, 'x', 0, 0, 0}),
              ElementsAre(0x80, 0x08, 0x10, 0x00, 0x02, 0x00, 0x01, 0x06));
  // wrong length: 4 bytes to the UNSIGNED16 0x1017 (0x06070010)
  EXPECT_THAT(answer({0x23, 0x17, 0x10, 0x00, 1, 0, 0, 0}),
              ElementsAre(0x80, 0x17, 0x10, 0x00, 0x10, 0x00, 0x07, 0x06));
  EXPECT_THAT(answer({0x2F, 0x17, 0x10, 0x00, 1, 0, 0, 0}),
              ElementsAre(0x80, 0x17, 0x10, 0x00, 0x10, 0x00, 0x07, 0x06));
  // value range: transmission types 0 (acyclic) and 241-253 (0x06090030); 1-240, 0xFE, 0xFF
  // accepted
  for (const std::uint8_t refused : {0, 241, 253}) {
    EXPECT_THAT(answer({0x2F, 0x00, 0x18, 0x02, refused, 0, 0, 0}),
                ElementsAre(0x80, 0x00, 0x18, 0x02, 0x30, 0x00, 0x09, 0x06))
        << int{refused};
  }
  for (const std::uint8_t accepted : {1, 2, 10, 240, 254, 255}) {
    EXPECT_THAT(answer({0x2F, 0x00, 0x18, 0x02, accepted, 0, 0, 0}),
                ElementsAre(0x60, 0x00, 0x18, 0x02, 0, 0, 0, 0))
        << int{accepted};
  }
  // bias capture duration 0 and 61 out of [1, 60]
  EXPECT_EQ(answer({0x2B, 0x00, 0x21, 0x02, 0, 0, 0, 0})[0], 0x80);
  EXPECT_EQ(answer({0x2B, 0x00, 0x21, 0x02, 61, 0, 0, 0})[7], 0x06);
  EXPECT_EQ(answer({0x2B, 0x00, 0x21, 0x02, 60, 0, 0, 0})[0], 0x60);
  EXPECT_EQ(od_.find(kOdHeartbeatTime, 0)->value, 1000U);  // nothing stored by the aborts
}

TEST_F(SdoTest, UnknownObjectsAndCommands) {
  // no such index (0x06020000), no such sub-index (0x06090011)
  EXPECT_THAT(answer({0x40, 0x00, 0x30, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x80, 0x00, 0x30, 0x00, 0x00, 0x00, 0x02, 0x06));
  EXPECT_THAT(answer({0x40, 0x18, 0x10, 0x05, 0, 0, 0, 0}),
              ElementsAre(0x80, 0x18, 0x10, 0x05, 0x11, 0x00, 0x09, 0x06));
  EXPECT_THAT(answer({0x23, 0x00, 0x60, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x80, 0x00, 0x60, 0x00, 0x00, 0x00, 0x02, 0x06));
  // segmented download initiate (0x21), block download (0xC0), block upload (0xA0), a download
  // segment (0x00), reserved 0xE0: command not valid (0x05040001)
  for (const std::uint8_t cs : {0x21, 0xC0, 0xA0, 0x00, 0xE0}) {
    EXPECT_THAT(answer({cs, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
                ElementsAre(0x80, 0x17, 0x10, 0x00, 0x01, 0x00, 0x04, 0x05))
        << int(cs);
  }
  // Not 8 bytes: ignored.
  EXPECT_FALSE(send({0x40, 0x00, 0x10, 0x00}).response.has_value());
  EXPECT_FALSE(send({}).response.has_value());
}

TEST_F(SdoTest, WriteCheckCanRefuse) {
  const auto refuse = [](const SdoWrite& w) {
    return w.index == kOdBiasCapture ? kSdoAbortDeviceState : 0U;
  };
  EXPECT_THAT(send({0x2F, 0x00, 0x21, 0x01, 1, 0, 0, 0}, refuse).response.value(),
              ElementsAre(0x80, 0x00, 0x21, 0x01, 0x22, 0x00, 0x00, 0x08));
  const SdoReply ok = send({0x2B, 0x17, 0x10, 0x00, 100, 0, 0, 0}, refuse);
  EXPECT_EQ(ok.response.value()[0], 0x60);
  EXPECT_TRUE(ok.write.has_value());
}

std::uint32_t u32_of(const SdoPayload& a) {
  return a[4] | (a[5] << 8) | (a[6] << 16) | (static_cast<std::uint32_t>(a[7]) << 24);
}

// 0x1005, 0x1014, 0x1003, 0x1010, 0x1011 and the TPDO timing subs, read and written by SDO.
TEST_F(SdoTest, CommunicationObjects) {
  EXPECT_THAT(answer({0x40, 0x05, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x05, 0x10, 0x00, 0x80, 0x00, 0, 0));
  EXPECT_THAT(answer({0x40, 0x14, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x14, 0x10, 0x00, 0x85, 0x00, 0, 0));
  // Both writable (the gateway checks the value against its settings: see
  // config::settings_with_cob_id).
  const SdoReply sync = send({0x23, 0x05, 0x10, 0x00, 0x81, 0, 0, 0});
  ASSERT_TRUE(sync.write.has_value());
  EXPECT_EQ(*sync.write, (SdoWrite{kOdSyncCobId, 0, 0x081}));
  const SdoReply refused = send({0x23, 0x14, 0x10, 0x00, 0x85, 0, 0, 0x80},
                                [](const SdoWrite&) { return kSdoAbortRange; });
  EXPECT_EQ(u32_of(*refused.response), kSdoAbortRange);
  EXPECT_EQ(od_.find(kOdEmcyCobId, 0)->value, 0x085U);
  // 0x1003: sub 0 UNSIGNED8 0, subs 1..8 UNSIGNED32 0, no sub 9.
  EXPECT_THAT(answer({0x40, 0x03, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x4F, 0x03, 0x10, 0x00, 0, 0, 0, 0));
  EXPECT_THAT(answer({0x40, 0x03, 0x10, 0x08, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x03, 0x10, 0x08, 0, 0, 0, 0));
  EXPECT_EQ(u32_of(answer({0x40, 0x03, 0x10, 0x09, 0, 0, 0, 0})), kSdoAbortNoSubindex);
  // 0x1010 / 0x1011: sub 0 = 1, sub 1 reads 1 (stores on command).
  EXPECT_THAT(answer({0x40, 0x10, 0x10, 0x00, 0, 0, 0, 0}),
              ElementsAre(0x4F, 0x10, 0x10, 0x00, 1, 0, 0, 0));
  EXPECT_THAT(answer({0x40, 0x11, 0x10, 0x01, 0, 0, 0, 0}),
              ElementsAre(0x43, 0x11, 0x10, 0x01, 1, 0, 0, 0));
  // TPDO1: highest sub 5, inhibit time rw UNSIGNED16, event timer ro 0; TPDO2's event timer is
  // the aux period (rw), TPDO4's the heartbeat time (ro).
  EXPECT_EQ(answer({0x40, 0x00, 0x18, 0x00, 0, 0, 0, 0})[4], 5);
  EXPECT_THAT(answer({0x2B, 0x00, 0x18, 0x03, 0x0A, 0x00, 0, 0}),
              ElementsAre(0x60, 0x00, 0x18, 0x03, 0, 0, 0, 0));
  EXPECT_THAT(answer({0x40, 0x00, 0x18, 0x03, 0, 0, 0, 0}),
              ElementsAre(0x4B, 0x00, 0x18, 0x03, 0x0A, 0x00, 0, 0));
  EXPECT_EQ(u32_of(answer({0x2B, 0x00, 0x18, 0x05, 0x0A, 0x00, 0, 0})), kSdoAbortReadOnly);
  EXPECT_THAT(answer({0x40, 0x01, 0x18, 0x05, 0, 0, 0, 0}),
              ElementsAre(0x4B, 0x01, 0x18, 0x05, 100, 0, 0, 0));
  const SdoReply timer = send({0x2B, 0x01, 0x18, 0x05, 0x32, 0x00, 0, 0});
  ASSERT_TRUE(timer.write.has_value());
  EXPECT_EQ(*timer.write, (SdoWrite{kOdTpdo2Comm, kOdTpdoEventTimer, 50}));
  EXPECT_THAT(answer({0x40, 0x03, 0x18, 0x05, 0, 0, 0, 0}),
              ElementsAre(0x4B, 0x03, 0x18, 0x05, 0xE8, 0x03, 0, 0));
  EXPECT_EQ(u32_of(answer({0x2B, 0x01, 0x18, 0x03, 1, 0, 0, 0})), kSdoAbortReadOnly);
}

TEST(ObjectDictionaryTest, StoreSignatures) {
  EXPECT_EQ(kOdStoreSignature,
            's' | ('a' << 8) | ('v' << 16) | (static_cast<std::uint32_t>('e') << 24));
  EXPECT_EQ(kOdRestoreSignature,
            'l' | ('o' << 8) | ('a' << 16) | (static_cast<std::uint32_t>('d') << 24));
  EXPECT_EQ(check_store_signature(kOdStoreParameters, 1, kOdStoreSignature), 0U);
  EXPECT_EQ(check_store_signature(kOdRestoreDefaults, 1, kOdRestoreSignature), 0U);
  EXPECT_EQ(check_store_signature(kOdStoreParameters, 1, kOdRestoreSignature), kOdAbortStore);
  EXPECT_EQ(check_store_signature(kOdRestoreDefaults, 1, 0), kOdAbortStore);
  EXPECT_EQ(check_store_signature(kOdHeartbeatTime, 0, 5), 0U);
}

// The identity and the COB-IDs come from the parameters (the settings).
TEST(ObjectDictionaryTest, IdentityAndCobIdsFromTheParameters) {
  GatewayObjectParams p;
  p.node_id = 9;
  p.identity.vendor_id = 0x000001AB;
  p.identity.product_number = 0x00010002;
  p.identity.revision = 0x00030004;
  p.identity.serial = 4711;
  p.identity.product_name = "rate unit";
  p.sync_id = 0x081;
  p.emcy_id = 0x089;
  p.rate_transmission = 10;
  const ObjectDictionary od = make_gateway_object_dictionary(p);
  EXPECT_EQ(od.find(kOdIdentity, 1)->value, 0x1ABU);
  EXPECT_EQ(od.find(kOdIdentity, 2)->value, 0x00010002U);
  EXPECT_EQ(od.find(kOdIdentity, 3)->value, 0x00030004U);
  EXPECT_EQ(od.find(kOdIdentity, 4)->value, 4711U);
  EXPECT_EQ(od.find(kOdDeviceName, 0)->text, "rate unit");
  EXPECT_EQ(od.find(kOdSyncCobId, 0)->value, 0x081U);
  EXPECT_EQ(od.find(kOdEmcyCobId, 0)->value, 0x089U);
  EXPECT_TRUE(od.find(kOdEmcyCobId, 0)->node_relative);
  EXPECT_EQ(od.find(kOdTpdo1Comm, kOdTpdoTransmissionType)->value, 10U);
  p.identity.revision = 0;  // the build's version
  EXPECT_EQ(make_gateway_object_dictionary(p).find(kOdIdentity, 3)->value,
            gyrogate_identity().revision_number());
  p.extended_ids = true;
  p.emcy_id = 0x1000;
  EXPECT_EQ(make_gateway_object_dictionary(p).find(kOdEmcyCobId, 0)->value,
            0x1000U | kCobIdExtended);
}

TEST(ObjectDictionaryTest, ExtendedIdsAndDisabledPdos) {
  GatewayObjectParams p;
  p.extended_ids = true;
  p.rate_id = 0x1000;
  p.aux_id.reset();
  p.rate_z_id = 0x1002;
  const ObjectDictionary od = make_gateway_object_dictionary(p);
  EXPECT_EQ(od.find(kOdTpdo1Comm, 1)->value, 0x1000U | kCobIdExtended);
  EXPECT_EQ(od.find(kOdTpdo2Comm, 1)->value & kCobIdNotValid, kCobIdNotValid);
  EXPECT_EQ(od.find(kOdTpdo3Comm, 1)->value, 0x1002U | kCobIdExtended);
  EXPECT_FALSE(od.find(kOdTpdo1Comm, 1)->node_relative);
}

TEST(EdsTest, DescribesEveryObject) {
  const ObjectDictionary od = make_gateway_object_dictionary({});
  const std::string eds = generate_eds(od, gyrogate_identity());
  EXPECT_THAT(eds,
              HasSubstr("[MandatoryObjects]\nSupportedObjects=3\n1=0x1000\n2=0x1001\n3=0x1018\n"));
  EXPECT_THAT(eds, HasSubstr("[1017]\nParameterName=Producer heartbeat time\nObjectType=0x7\n"
                             "DataType=0x0006\nAccessType=rw\nDefaultValue=0x03E8\n"));
  EXPECT_THAT(eds, HasSubstr("[1800sub1]\nParameterName=COB-ID used by TPDO\nObjectType=0x7\n"
                             "DataType=0x0007\nAccessType=ro\nDefaultValue=$NODEID+0x180\n"));
  EXPECT_THAT(eds,
              HasSubstr("[1018]\nParameterName=Identity object\nObjectType=0x9\nSubNumber=0x5\n"));
  EXPECT_THAT(eds, HasSubstr("[1003]\nParameterName=Pre-defined error field\nObjectType=0x8\n"
                             "SubNumber=0x9\n"));
  EXPECT_THAT(eds, HasSubstr("[1014]\nParameterName=COB-ID EMCY\nObjectType=0x7\n"
                             "DataType=0x0007\nAccessType=rw\nDefaultValue=$NODEID+0x080\n"));
  EXPECT_THAT(eds, HasSubstr("[1005]\nParameterName=COB-ID SYNC\nObjectType=0x7\n"
                             "DataType=0x0007\nAccessType=rw\nDefaultValue=0x00000080\n"));
  EXPECT_THAT(eds, HasSubstr("[1010sub1]\nParameterName=Save all parameters\nObjectType=0x7\n"
                             "DataType=0x0007\nAccessType=rw\nDefaultValue=0x00000001\n"));
  EXPECT_THAT(eds, HasSubstr("[1800sub3]\nParameterName=Inhibit time\nObjectType=0x7\n"
                             "DataType=0x0006\nAccessType=rw\nDefaultValue=0x0000\n"));
  EXPECT_THAT(eds, HasSubstr("[1008]\nParameterName=Manufacturer device name\nObjectType=0x7\n"
                             "DataType=0x0009\nAccessType=const\nDefaultValue=gyrogate\n"));
  EXPECT_THAT(eds, HasSubstr("[2100sub2]\nParameterName=Bias capture duration s\nObjectType=0x7\n"
                             "DataType=0x0006\nAccessType=rw\nDefaultValue=0x0005\n"
                             "LowLimit=0x0001\nHighLimit=0x003C\n"));
  // Every entry of the table has its section.
  for (const OdEntry& e : od.entries()) {
    char name[16];
    if (od.record(e.index) != nullptr) {
      std::snprintf(name, sizeof name, "[%04Xsub%X]", e.index, e.subindex);
    } else {
      std::snprintf(name, sizeof name, "[%04X]", e.index);
    }
    EXPECT_THAT(eds, HasSubstr(name));
  }
}

// The committed EDS must be what the code generates (gyrogate --print-eds prints the same for
// the default settings: tests/gateway/gyrogate_cli_test). To regenerate after changing the table:
//   GYROGATE_WRITE_EDS=1 <build>/protocol_canopen_sdo_test --gtest_filter='*CommittedEds*'
TEST(EdsTest, CommittedEdsEqualsGenerated) {
  gyrogate::testing::expect_committed_file(
      GYROGATE_SOURCE_DIR "/config/gyrogate.eds",
      generate_eds(make_gateway_object_dictionary({}), gyrogate_identity()), "GYROGATE_WRITE_EDS",
      "<build>/protocol_canopen_sdo_test --gtest_filter='*CommittedEds*'");
}

}  // namespace
}  // namespace gyrogate::protocol
