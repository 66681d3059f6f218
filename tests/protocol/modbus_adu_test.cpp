// Modbus request framing and PDU parsing with hand-made byte vectors: the MBAP header's checks
// (protocol id, length range, partial headers), RTU lengths by function code, CRC-16/MODBUS
// (published example frames), resynchronisation cases, unknown functions found by their CRC,
// and every length / quantity / byte-count rule of the four supported functions.
#include "protocol/modbus_adu.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace gyrogate::protocol {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Bytes = std::vector<std::uint8_t>;

Bytes with_crc(Bytes frame) {
  const std::array<std::uint8_t, 2> crc = modbus_rtu_crc_bytes(frame);
  frame.push_back(crc[0]);
  frame.push_back(crc[1]);
  return frame;
}

// ---- TCP ------------------------------------------------------------------------------------

TEST(ModbusTcpFrame, CompleteReadRequest) {
  // Transaction 0x1234, protocol 0, length 6, unit 0x11, read input registers 10..11.
  const Bytes adu = {0x12, 0x34, 0x00, 0x00, 0x00, 0x06, 0x11, 0x04, 0x00, 0x0A, 0x00, 0x02};
  const ModbusTcpFrame f = frame_modbus_tcp(adu);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 12U);
  EXPECT_EQ(f.transaction_id, 0x1234);
  EXPECT_EQ(f.unit_id, 0x11);
  EXPECT_THAT(modbus_tcp_pdu(std::span(adu).first(f.length)),
              ElementsAre(0x04, 0x00, 0x0A, 0x00, 0x02));
}

TEST(ModbusTcpFrame, EveryPrefixNeedsMore) {
  const Bytes adu = {0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x01, 0x03, 0x00, 0x00, 0x00, 0x01};
  for (std::size_t n = 0; n < adu.size(); ++n) {
    EXPECT_EQ(frame_modbus_tcp(std::span(adu).first(n)).status, ModbusFrameStatus::kNeedMore)
        << n << " bytes";
  }
}

TEST(ModbusTcpFrame, OnlyTheFirstAduOfSeveral) {
  Bytes two = {0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x01, 0x03, 0x00, 0x00, 0x00, 0x01};
  const Bytes second = {0x00, 0x02, 0x00, 0x00, 0x00, 0x06, 0x01, 0x04, 0x00, 0x00, 0x00, 0x01};
  two.insert(two.end(), second.begin(), second.begin() + 5);  // and part of the next one
  const ModbusTcpFrame f = frame_modbus_tcp(two);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 12U);
  EXPECT_EQ(f.transaction_id, 1);
}

TEST(ModbusTcpFrame, ProtocolIdOtherThanZeroIsInvalidAsSoonAsSeen) {
  const Bytes four = {0x00, 0x01, 0x00, 0x01};
  const ModbusTcpFrame f = frame_modbus_tcp(four);
  EXPECT_EQ(f.status, ModbusFrameStatus::kInvalid);
  EXPECT_THAT(f.reason, HasSubstr("protocol id 0x0001"));
  // An HTTP request on the Modbus port: "GET " has protocol id 0x5420.
  const Bytes http = {'G', 'E', 'T', ' ', '/', ' ', 'H'};
  EXPECT_EQ(frame_modbus_tcp(http).status, ModbusFrameStatus::kInvalid);
}

TEST(ModbusTcpFrame, LengthOutOfRangeIsInvalid) {
  for (const std::uint16_t length : {0, 1, 255, 256, 0xFFFF}) {
    const Bytes header = {0x00,
                          0x01,
                          0x00,
                          0x00,
                          static_cast<std::uint8_t>(length >> 8),
                          static_cast<std::uint8_t>(length & 0xFF)};
    const ModbusTcpFrame f = frame_modbus_tcp(header);
    EXPECT_EQ(f.status, ModbusFrameStatus::kInvalid) << length;
    EXPECT_THAT(f.reason, HasSubstr("MBAP length " + std::to_string(length)));
  }
}

TEST(ModbusTcpFrame, LengthLimitsAreAccepted) {
  Bytes shortest = {0x00, 0x07, 0x00, 0x00, 0x00, 0x02, 0xFF, 0x2B};
  ModbusTcpFrame f = frame_modbus_tcp(shortest);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 8U);
  EXPECT_EQ(f.unit_id, 0xFF);

  Bytes longest = {0x00, 0x08, 0x00, 0x00, 0x00, 0xFE};
  longest.resize(6 + 254, 0x00);
  f = frame_modbus_tcp(longest);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, kModbusTcpMaxAduLength);
  longest.pop_back();
  EXPECT_EQ(frame_modbus_tcp(longest).status, ModbusFrameStatus::kNeedMore);
}

// ---- RTU ------------------------------------------------------------------------------------

TEST(ModbusRtuCrc, PublishedExampleFrames) {
  // The Modbus specification's read holding registers example (unit 17, registers 108..110).
  const Bytes spec = {0x11, 0x03, 0x00, 0x6B, 0x00, 0x03};
  EXPECT_THAT(modbus_rtu_crc_bytes(spec), ElementsAre(0x76, 0x87));
  const Bytes read10 = {0x01, 0x03, 0x00, 0x00, 0x00, 0x0A};
  EXPECT_THAT(modbus_rtu_crc_bytes(read10), ElementsAre(0xC5, 0xCD));
  const Bytes write = {0x01, 0x06, 0x00, 0x01, 0x00, 0x03};
  EXPECT_THAT(modbus_rtu_crc_bytes(write), ElementsAre(0x98, 0x0B));
}

TEST(ModbusRtuFrame, FixedLengthFunctions) {
  const Bytes read = {0x11, 0x03, 0x00, 0x6B, 0x00, 0x03, 0x76, 0x87};
  ModbusRtuFrame f = frame_modbus_rtu(read);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 8U);
  EXPECT_EQ(f.address, 0x11);
  EXPECT_EQ(f.function, 0x03);
  EXPECT_TRUE(f.supported);
  EXPECT_THAT(modbus_rtu_pdu(read), ElementsAre(0x03, 0x00, 0x6B, 0x00, 0x03));

  const Bytes write = {0x01, 0x06, 0x00, 0x01, 0x00, 0x03, 0x98, 0x0B};
  f = frame_modbus_rtu(write);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 8U);

  const Bytes input = with_crc({0x05, 0x04, 0x00, 0x00, 0x00, 0x38});
  f = frame_modbus_rtu(input);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.address, 5);
  EXPECT_EQ(f.function, 0x04);
}

TEST(ModbusRtuFrame, EveryPrefixNeedsMore) {
  const Bytes read = {0x11, 0x03, 0x00, 0x6B, 0x00, 0x03, 0x76, 0x87};
  for (std::size_t n = 0; n < read.size(); ++n) {
    EXPECT_EQ(frame_modbus_rtu(std::span(read).first(n)).status, ModbusFrameStatus::kNeedMore) << n;
  }
  const Bytes multi = {0x01, 0x10, 0x00, 0x01, 0x00, 0x02, 0x04,
                       0x00, 0x0A, 0x01, 0x02, 0x92, 0x30};
  for (std::size_t n = 0; n < multi.size(); ++n) {
    EXPECT_EQ(frame_modbus_rtu(std::span(multi).first(n)).status, ModbusFrameStatus::kNeedMore)
        << n;
  }
}

TEST(ModbusRtuFrame, WriteMultipleLengthFromByteCount) {
  // Unit 1 writes 0x000A, 0x0102 to registers 1..2; CRC 0x3092.
  const Bytes multi = {0x01, 0x10, 0x00, 0x01, 0x00, 0x02, 0x04,
                       0x00, 0x0A, 0x01, 0x02, 0x92, 0x30};
  const ModbusRtuFrame f = frame_modbus_rtu(multi);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 13U);
  EXPECT_EQ(f.function, 0x10);
  // Broadcast: the same write to address 0; CRC 0xCC96.
  const Bytes broadcast = {0x00, 0x10, 0x00, 0x01, 0x00, 0x02, 0x04,
                           0x00, 0x0A, 0x01, 0x02, 0x96, 0xCC};
  const ModbusRtuFrame b = frame_modbus_rtu(broadcast);
  ASSERT_EQ(b.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(b.address, kModbusRtuBroadcastAddress);
}

TEST(ModbusRtuFrame, ByteCountBeyondTheLongestFrameIsInvalid) {
  const Bytes head = {0x01, 0x10, 0x00, 0x00, 0x00, 0x7C, 0xF8};  // 9 + 248 = 257 bytes
  const ModbusRtuFrame f = frame_modbus_rtu(head);
  EXPECT_EQ(f.status, ModbusFrameStatus::kInvalid);
  EXPECT_THAT(f.reason, HasSubstr("byte count 248"));
  const Bytes fits = {0x01, 0x10, 0x00, 0x00, 0x00, 0x7B, 0xF7};  // 256 bytes: wait for them
  EXPECT_EQ(frame_modbus_rtu(fits).status, ModbusFrameStatus::kNeedMore);
}

TEST(ModbusRtuFrame, BadCrcIsInvalid) {
  Bytes read = {0x11, 0x03, 0x00, 0x6B, 0x00, 0x03, 0x76, 0x88};
  const ModbusRtuFrame f = frame_modbus_rtu(read);
  EXPECT_EQ(f.status, ModbusFrameStatus::kInvalid);
  EXPECT_THAT(f.reason, HasSubstr("CRC 0x8876 received, 0x8776 computed"));
  read[7] = 0x87;
  read[3] = 0x6C;  // a flipped data bit
  EXPECT_EQ(frame_modbus_rtu(read).status, ModbusFrameStatus::kInvalid);
}

TEST(ModbusRtuFrame, ResynchronisesByDroppingLeadingBytes) {
  // Two noise bytes, then a good frame: dropping one byte per kInvalid finds it.
  Bytes line = {0xFF, 0x03};
  const Bytes read = {0x11, 0x03, 0x00, 0x6B, 0x00, 0x03, 0x76, 0x87};
  line.insert(line.end(), read.begin(), read.end());
  std::span<const std::uint8_t> rest(line);
  std::size_t dropped = 0;
  ModbusRtuFrame f = frame_modbus_rtu(rest);
  while (f.status == ModbusFrameStatus::kInvalid) {
    rest = rest.subspan(1);
    ++dropped;
    f = frame_modbus_rtu(rest);
  }
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(dropped, 2U);
  EXPECT_EQ(f.address, 0x11);
  EXPECT_EQ(f.length, 8U);
}

TEST(ModbusRtuFrame, NoiseThatAsksForMoreBytesBeforeACompleteFrame) {
  // 0x01 0x10 ... 0xF0: a write-multiple head asking for 249 bytes, then a whole frame.
  Bytes line = {0x01, 0x10, 0x00, 0x00, 0x00, 0x78, 0xF0};
  const Bytes read = {0x11, 0x03, 0x00, 0x6B, 0x00, 0x03, 0x76, 0x87};
  line.insert(line.end(), read.begin(), read.end());
  const ModbusRtuFrame f = frame_modbus_rtu(line);
  EXPECT_EQ(f.status, ModbusFrameStatus::kInvalid);
  EXPECT_THAT(f.reason, HasSubstr("a complete frame follows at byte 7"));
  // Without the whole frame behind it, the head may be real: wait.
  EXPECT_EQ(frame_modbus_rtu(std::span(line).first(14)).status, ModbusFrameStatus::kNeedMore);
}

TEST(ModbusRtuFrame, UnknownFunctionFoundByItsCrc) {
  // Read device identification (0x2B / MEI 0x0E), not supported: 7 bytes with the CRC.
  const Bytes mei = {0x01, 0x2B, 0x0E, 0x01, 0x00, 0x70, 0x77};
  ModbusRtuFrame f = frame_modbus_rtu(mei);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 7U);
  EXPECT_EQ(f.function, 0x2B);
  EXPECT_FALSE(f.supported);
  EXPECT_THAT(modbus_rtu_pdu(mei), ElementsAre(0x2B, 0x0E, 0x01, 0x00));
  // Followed by the next frame: still the first one only.
  Bytes two = mei;
  two.insert(two.end(), {0x11, 0x03, 0x00, 0x6B});
  f = frame_modbus_rtu(two);
  ASSERT_EQ(f.status, ModbusFrameStatus::kComplete);
  EXPECT_EQ(f.length, 7U);
  // Without its last byte: no CRC matches yet.
  EXPECT_EQ(frame_modbus_rtu(std::span(mei).first(6)).status, ModbusFrameStatus::kNeedMore);
}

TEST(ModbusRtuFrame, UnknownFunctionWithoutCrcMatchIsInvalidAt256Bytes) {
  Bytes noise(kModbusRtuMaxAduLength, 0x00);
  noise[0] = 0x01;
  noise[1] = 0x41;
  // Make sure no prefix happens to end in its own CRC.
  for (std::size_t n = 4; n <= noise.size(); ++n) {
    const auto crc = modbus_rtu_crc_bytes(std::span(noise).first(n - 2));
    ASSERT_FALSE(noise[n - 2] == crc[0] && noise[n - 1] == crc[1]) << n;
  }
  EXPECT_EQ(frame_modbus_rtu(std::span(noise).first(255)).status, ModbusFrameStatus::kNeedMore);
  const ModbusRtuFrame f = frame_modbus_rtu(noise);
  EXPECT_EQ(f.status, ModbusFrameStatus::kInvalid);
  EXPECT_THAT(f.reason, HasSubstr("function 0x41"));
}

// ---- PDU ------------------------------------------------------------------------------------

TEST(ModbusPdu, ReadRequests) {
  const Bytes holding = {0x03, 0x00, 0x6B, 0x00, 0x03};
  ModbusPduResult r = parse_modbus_pdu(holding);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.request().function, 0x03);
  EXPECT_EQ(r.request().address, 0x6B);
  EXPECT_EQ(r.request().quantity, 3);
  EXPECT_TRUE(r.request().is_read());
  EXPECT_EQ(r.request().read_table(), ModbusTable::kHoldingRegisters);
  EXPECT_TRUE(r.request().written().empty());

  const Bytes input = {0x04, 0x12, 0x34, 0x00, 0x7D};  // 125: the most
  r = parse_modbus_pdu(input);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.request().address, 0x1234);
  EXPECT_EQ(r.request().quantity, 125);
  EXPECT_EQ(r.request().read_table(), ModbusTable::kInputRegisters);
}

TEST(ModbusPdu, ReadQuantityOutOfRange) {
  for (const std::uint8_t fc : {0x03, 0x04}) {
    for (const std::uint16_t q : {0, 126, 0xFFFF}) {
      const Bytes pdu = {fc, 0x00, 0x00, static_cast<std::uint8_t>(q >> 8),
                         static_cast<std::uint8_t>(q & 0xFF)};
      const ModbusPduResult r = parse_modbus_pdu(pdu);
      ASSERT_FALSE(r.ok());
      EXPECT_EQ(r.rejection().code, ModbusExceptionCode::kIllegalDataValue);
      EXPECT_THAT(r.rejection().reason, HasSubstr("quantity " + std::to_string(q)));
    }
  }
}

TEST(ModbusPdu, WrongLengthsAreIllegalDataValue) {
  const std::vector<Bytes> bad = {
      {0x03},
      {0x03, 0x00, 0x00, 0x00},
      {0x04, 0x00, 0x00, 0x00, 0x01, 0x00},
      {0x06, 0x00, 0x01, 0x00},
      {0x06, 0x00, 0x01, 0x00, 0x03, 0x00},
      {0x10, 0x00, 0x01, 0x00, 0x01},
  };
  for (const Bytes& pdu : bad) {
    const ModbusPduResult r = parse_modbus_pdu(pdu);
    ASSERT_FALSE(r.ok()) << pdu.size();
    EXPECT_EQ(r.rejection().code, ModbusExceptionCode::kIllegalDataValue);
    EXPECT_THAT(r.rejection().reason, HasSubstr("PDU of " + std::to_string(pdu.size())));
  }
  const ModbusPduResult empty = parse_modbus_pdu({});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.rejection().code, ModbusExceptionCode::kIllegalDataValue);
}

TEST(ModbusPdu, WriteSingle) {
  const Bytes pdu = {0x06, 0x00, 0x00, 0xC0, 0xDE};
  const ModbusPduResult r = parse_modbus_pdu(pdu);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.request().address, 0);
  EXPECT_EQ(r.request().quantity, 1);
  EXPECT_FALSE(r.request().is_read());
  EXPECT_THAT(r.request().written(), ElementsAre(0xC0DE));
}

TEST(ModbusPdu, WriteMultiple) {
  const Bytes pdu = {0x10, 0x00, 0x03, 0x00, 0x03, 0x06, 0x00, 0x01, 0x00, 0x19, 0xFF, 0xFE};
  const ModbusPduResult r = parse_modbus_pdu(pdu);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.request().address, 3);
  EXPECT_EQ(r.request().quantity, 3);
  EXPECT_THAT(r.request().written(), ElementsAre(0x0001, 0x0019, 0xFFFE));
}

TEST(ModbusPdu, WriteMultipleLimits) {
  Bytes most = {0x10, 0x00, 0x00, 0x00, 123, 246};
  most.resize(6 + 246, 0xAB);
  ModbusPduResult r = parse_modbus_pdu(most);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.request().written().size(), 123U);
  EXPECT_EQ(r.request().written()[122], 0xABAB);

  Bytes too_many = {0x10, 0x00, 0x00, 0x00, 124, 248};
  too_many.resize(6 + 248, 0x00);
  r = parse_modbus_pdu(too_many);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.rejection().code, ModbusExceptionCode::kIllegalDataValue);
  EXPECT_THAT(r.rejection().reason, HasSubstr("quantity 124"));

  const Bytes none = {0x10, 0x00, 0x00, 0x00, 0x00, 0x00};
  r = parse_modbus_pdu(none);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.rejection().reason, HasSubstr("quantity 0"));
}

TEST(ModbusPdu, WriteMultipleByteCountMustMatch) {
  // Quantity 2 but byte count 2 (libmodbus 3.1.6 would read 4 bytes of values).
  const Bytes short_count = {0x10, 0x00, 0x03, 0x00, 0x02, 0x02, 0x00, 0x01};
  ModbusPduResult r = parse_modbus_pdu(short_count);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.rejection().code, ModbusExceptionCode::kIllegalDataValue);
  EXPECT_THAT(r.rejection().reason, HasSubstr("byte count 2 is not 2 * quantity 2"));
  // Byte count right, but fewer value bytes than it says.
  const Bytes truncated = {0x10, 0x00, 0x03, 0x00, 0x02, 0x04, 0x00, 0x01, 0x00};
  r = parse_modbus_pdu(truncated);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.rejection().reason, HasSubstr("PDU of 9 bytes, expected 10"));
  // And more.
  const Bytes extra = {0x10, 0x00, 0x03, 0x00, 0x01, 0x02, 0x00, 0x01, 0x00};
  r = parse_modbus_pdu(extra);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.rejection().reason, HasSubstr("PDU of 9 bytes, expected 8"));
}

TEST(ModbusPdu, UnsupportedFunctionsAreIllegalFunction) {
  for (const std::uint8_t fc : {0x01, 0x02, 0x05, 0x07, 0x0F, 0x11, 0x16, 0x17, 0x2B, 0x83}) {
    const Bytes pdu = {fc, 0x00, 0x00, 0x00, 0x01};
    const ModbusPduResult r = parse_modbus_pdu(pdu);
    ASSERT_FALSE(r.ok()) << int{fc};
    EXPECT_EQ(r.rejection().code, ModbusExceptionCode::kIllegalFunction);
    EXPECT_THAT(r.rejection().reason, HasSubstr("not supported"));
  }
}

}  // namespace
}  // namespace gyrogate::protocol
