#include "protocol/can_bus_load.hpp"

#include <array>

#include <gtest/gtest.h>

namespace gyrogate::protocol {
namespace {

TEST(CanBusLoad, ClassicStandardFrameIs47Plus8nPlusStuffing) {
  // ../shared/notes/field-facts.md "CAN bus load": 111-135 bits for 8 bytes with an 11-bit id.
  const CanFrameBits eight = worst_case_frame_bits({8, false, false, false});
  EXPECT_EQ(eight.unstuffed_bits, 111U);
  EXPECT_EQ(eight.nominal_bits, 135U);
  EXPECT_EQ(eight.data_phase_bits, 0U);
  const CanFrameBits one = worst_case_frame_bits({1, false, false, false});
  EXPECT_EQ(one.unstuffed_bits, 55U);
  EXPECT_EQ(one.nominal_bits, 55U + 10U);  // floor(41 / 4)
  const CanFrameBits empty = worst_case_frame_bits({0, false, false, false});
  EXPECT_EQ(empty.nominal_bits, 47U + 8U);  // a SYNC frame
}

TEST(CanBusLoad, ClassicExtendedFrameHas20MoreBitsBeforeStuffing) {
  const CanFrameBits b = worst_case_frame_bits({8, true, false, false});
  EXPECT_EQ(b.unstuffed_bits, 131U);
  EXPECT_EQ(b.nominal_bits, 131U + 29U);  // floor(117 / 4)
}

TEST(CanBusLoad, FdFrameSplitsIntoArbitrationAndDataPhase) {
  const CanFrameBits b = worst_case_frame_bits({8, false, true, true});
  // 17 arbitration bits + 4 stuff bits + 13 tail bits at the nominal rate.
  EXPECT_EQ(b.nominal_bits, 17U + 4U + 13U);
  // 5 + 64 data-phase bits, floor(85 / 4) - 4 = 17 stuff bits, 4 + 17 + 6 stuff count and CRC.
  EXPECT_EQ(b.data_phase_bits, 5U + 64U + 17U + 27U);
  const CanFrameBits big = worst_case_frame_bits({64, true, true, true});
  EXPECT_EQ(big.nominal_bits, 36U + 8U + 13U);
  EXPECT_EQ(big.data_phase_bits, 5U + 512U + (552U / 4U - 8U) + 32U);
}

TEST(CanBusLoad, FdWithoutBitRateSwitchRunsAtTheNominalRate) {
  const CanFrameShape fd{8, false, true, false};
  const double t = worst_case_frame_time_s(fd, 500000, 2000000);
  EXPECT_DOUBLE_EQ(t, worst_case_frame_bits(fd).total() / 500000.0);
  const CanFrameShape brs{8, false, true, true};
  EXPECT_DOUBLE_EQ(worst_case_frame_time_s(brs, 500000, 2000000), 34 / 500000.0 + 113 / 2000000.0);
}

TEST(CanBusLoad, FourThousandEightByteFramesFillMoreThanA500kBus) {
  const std::array<CanTrafficItem, 2> traffic = {
      {{"rate", {8, false, false, false}, 2000.0}, {"rate_z", {8, false, false, false}, 2000.0}}};
  const CanBusLoad at500k = can_bus_load(traffic, 500000, 0);
  EXPECT_DOUBLE_EQ(at500k.frames_per_s, 4000.0);
  EXPECT_DOUBLE_EQ(at500k.worst_bits_per_s, 540000.0);
  EXPECT_DOUBLE_EQ(at500k.unstuffed_bits_per_s, 444000.0);
  EXPECT_DOUBLE_EQ(at500k.load, 1.08);
  EXPECT_DOUBLE_EQ(can_bus_load(traffic, 1000000, 0).load, 0.54);
  EXPECT_DOUBLE_EQ(can_bus_load(traffic, 0, 0).load, 0.0);  // unknown bit rate
}

}  // namespace
}  // namespace gyrogate::protocol
