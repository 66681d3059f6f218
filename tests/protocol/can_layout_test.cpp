// CAN output layout: frames written byte by byte from the layout's description, saturation,
// counter wrap, round trips at the signals' resolution, validation. The DBC text and the
// committed config/gyrogate.dbc: tests/protocol/can_dbc_test.cpp.
#include "protocol/can_layout.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace gyrogate::protocol {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;

std::vector<std::uint8_t> payload(const CanFrameBytes& f) {
  return {f.data.begin(), f.data.begin() + f.dlc};
}

TEST(CanLayoutTest, DefaultLayoutIsValidWithCanopenIdsOfNode1) {
  const CanLayout l = default_can_layout();
  EXPECT_EQ(l.validate(), std::nullopt);
  EXPECT_EQ(l.rate.id, 0x181U);
  EXPECT_EQ(l.aux.id, 0x281U);
  EXPECT_EQ(l.heartbeat.id, 0x701U);
  EXPECT_EQ(l.error.id, 0x081U);
  EXPECT_EQ(l.diagnostic.id, 0x481U);
  for (const CanFrameLayout* f : l.frames()) {
    EXPECT_FALSE(f->extended) << f->name;
    EXPECT_EQ(f->dlc, f == &l.heartbeat ? 1 : 8) << f->name;  // CiA 301: a one-byte heartbeat
  }
  EXPECT_EQ(l.aux.trigger, CanTrigger::kPeriodic);
  EXPECT_EQ(l.aux.period_ms, 100U);
  EXPECT_EQ(l.heartbeat.period_ms, 1000U);
  EXPECT_EQ(l.error.trigger, CanTrigger::kOnEvent);
  EXPECT_EQ(canopen_ids(1), CanLayoutIds{});
  const CanLayoutIds n5 = canopen_ids(5);
  EXPECT_EQ(n5.rate, 0x185U);
  EXPECT_EQ(n5.aux, 0x285U);
  EXPECT_EQ(n5.heartbeat, 0x705U);
  EXPECT_EQ(n5.error, 0x085U);
  EXPECT_EQ(n5.diagnostic, 0x485U);
}

TEST(CanLayoutTest, RateFrameBytesByHand) {
  // x = +1 deg/s = +16384 LSB = 0x004000 -> 00 40 00 (little-endian)
  // y = -1 deg/s = -16384 LSB = 0xFFC000 -> 00 C0 FF
  // counter 7, status model loaded | compensation on = 0x03
  const CanFrameBytes f = encode_rate_frame(default_can_layout(), 1.0, -1.0, 7,
                                            kCanStatusModelLoaded | kCanStatusCompensationOn);
  EXPECT_EQ(f.id, 0x181U);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_THAT(payload(f), ElementsAre(0x00, 0x40, 0x00, 0x00, 0xC0, 0xFF, 0x07, 0x03));
  for (std::size_t i = 8; i < f.data.size(); ++i) EXPECT_EQ(f.data[i], 0) << i;
}

TEST(CanLayoutTest, RateZFrameBytesByHandAndBack) {
  // z = -0.5 deg/s = 0xFFE000, raw z = +2 deg/s = 0x008000, counter 200, status 0x01; then a
  // raw rate beyond +-512 clamps and sets the saturated bit, as in the rate frame.
  const CanLayout l = default_can_layout();
  const CanFrameBytes f = encode_rate_z_frame(l, -0.5, 2.0, 200, kCanStatusModelLoaded);
  EXPECT_EQ(f.id, 0x381U);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_THAT(payload(f), ElementsAre(0x00, 0xE0, 0xFF, 0x00, 0x80, 0x00, 200, 0x01));
  const auto v = decode_rate_z_frame(l, f);
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, (CanRateZValues{-0.5, 2.0, 200, kCanStatusModelLoaded}));
  EXPECT_FALSE(decode_rate_z_frame(l, encode_rate_frame(l, 0.0, 0.0, 0, 0)));  // other id
  const CanFrameBytes over = encode_rate_z_frame(l, 0.0, -700.0, 0, 0);
  EXPECT_THAT(payload(over), ElementsAre(0, 0, 0, 0x00, 0x00, 0x80, 0, kCanStatusSaturated));
  // The CANopen ids of node 5: TPDO3 0x385.
  EXPECT_EQ(make_can_layout({canopen_ids(5)}).rate_z.id, 0x385U);
}

TEST(CanLayoutTest, RateFrameNegativeAndFractionalValues) {
  const CanLayout l = default_can_layout();
  // -0.5 deg/s = -8192 = 0xFFE000; +300.25 deg/s = 4919296 = 0x4B1000.
  EXPECT_THAT(payload(encode_rate_frame(l, -0.5, 300.25, 0, 0)),
              ElementsAre(0x00, 0xE0, 0xFF, 0x00, 0x10, 0x4B, 0x00, 0x00));
  // One LSB below zero: -1 = 0xFFFFFF; one LSB above: 0x000001.
  EXPECT_THAT(payload(encode_rate_frame(l, -1.0 / 16384, 1.0 / 16384, 0, 0)),
              ElementsAre(0xFF, 0xFF, 0xFF, 0x01, 0x00, 0x00, 0x00, 0x00));
  // Rounding to nearest, halves away from zero: 0.4 LSB -> 0, 0.5 LSB -> 1, -1.5 LSB -> -2.
  EXPECT_THAT(payload(encode_rate_frame(l, 0.4 / 16384, 0.5 / 16384, 0, 0)),
              ElementsAre(0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00));
  EXPECT_THAT(payload(encode_rate_frame(l, -1.5 / 16384, 0.0, 0, 0)),
              ElementsAre(0xFE, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x00, 0x00));
}

TEST(CanLayoutTest, RateFrameSaturatesAtPlusMinus512AndSetsTheBit) {
  const CanLayout l = default_can_layout();
  // Full scale is exactly representable and not saturated: -512 = 0x800000,
  // +511.99993896484375 = 0x7FFFFF.
  const CanFrameBytes full = encode_rate_frame(l, -512.0, 8388607.0 / 16384.0, 1, 0);
  EXPECT_THAT(payload(full), ElementsAre(0x00, 0x00, 0x80, 0xFF, 0xFF, 0x7F, 0x01, 0x00));

  // +512 is one LSB beyond the top: clamped to 0x7FFFFF, saturated bit 3 set, other bits kept.
  const CanFrameBytes over = encode_rate_frame(l, 512.0, 0.0, 2, kCanStatusModelLoaded);
  EXPECT_THAT(payload(over), ElementsAre(0xFF, 0xFF, 0x7F, 0x00, 0x00, 0x00, 0x02, 0x09));
  const CanFrameBytes under = encode_rate_frame(l, 0.0, -600.0, 3, 0);
  EXPECT_THAT(payload(under), ElementsAre(0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x03, 0x08));

  const double inf = std::numeric_limits<double>::infinity();
  const CanFrameBytes infinite = encode_rate_frame(l, inf, -inf, 0, 0);
  EXPECT_THAT(payload(infinite), ElementsAre(0xFF, 0xFF, 0x7F, 0x00, 0x00, 0x80, 0x00, 0x08));
  const CanFrameBytes nan =
      encode_rate_frame(l, std::numeric_limits<double>::quiet_NaN(), 1.0, 0, 0);
  EXPECT_THAT(payload(nan), ElementsAre(0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x08));

  const auto decoded = decode_rate_frame(l, over);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(decoded->rate_x_dps, 8388607.0 / 16384.0);
  EXPECT_EQ(decoded->status, kCanStatusModelLoaded | kCanStatusSaturated);
}

TEST(CanLayoutTest, CounterWrapsModulo256) {
  const CanLayout l = default_can_layout();
  for (unsigned i = 0; i < 600; ++i) {
    const auto counter = static_cast<std::uint8_t>(i);  // what the gateway sends: i mod 256
    const CanFrameBytes f = encode_rate_frame(l, 0.0, 0.0, counter, 0);
    ASSERT_EQ(f.data[6], i % 256) << i;
    const auto d = decode_rate_frame(l, f);
    ASSERT_TRUE(d.has_value());
    ASSERT_EQ(d->counter, i % 256) << i;
  }
  EXPECT_EQ(encode_rate_frame(l, 0.0, 0.0, 255, 0).data[6], 0xFF);
  EXPECT_EQ(encode_rate_frame(l, 0.0, 0.0, static_cast<std::uint8_t>(255 + 1), 0).data[6], 0x00);
}

TEST(CanLayoutTest, RateRoundTripIsExactAtTheResolution) {
  const CanLayout l = default_can_layout();
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> rate(-511.9, 511.9);
  for (int i = 0; i < 20000; ++i) {
    const double x = rate(rng);
    const double y = rate(rng) / 1000.0;  // small rates too
    const auto status = static_cast<std::uint8_t>(i % 128 & ~kCanStatusSaturated);
    const CanFrameBytes f = encode_rate_frame(l, x, y, static_cast<std::uint8_t>(i), status);
    const auto d = decode_rate_frame(l, f);
    ASSERT_TRUE(d.has_value());
    ASSERT_EQ(d->rate_x_dps, std::round(x * 16384.0) / 16384.0) << x;
    ASSERT_EQ(d->rate_y_dps, std::round(y * 16384.0) / 16384.0) << y;
    ASSERT_LE(std::abs(d->rate_x_dps - x), 0.5 / 16384.0);
    ASSERT_EQ(d->counter, static_cast<std::uint8_t>(i));
    ASSERT_EQ(d->status, status);  // in range: the saturated bit stays clear
  }
}

TEST(CanLayoutTest, AuxFrameBytesByHand) {
  const CanLayout l = default_can_layout();
  // temperature 25.00 degC = 2500 = 0x09C4 -> C4 09; raw x +1 deg/s -> 00 40 00; raw y -1 ->
  // 00 C0 FF.
  const CanFrameBytes f = encode_aux_frame(l, 25.0, 1.0, -1.0);
  EXPECT_EQ(f.id, 0x281U);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_THAT(payload(f), ElementsAre(0xC4, 0x09, 0x00, 0x40, 0x00, 0x00, 0xC0, 0xFF));
  // -40.00 degC = -4000 = 0xF060 -> 60 F0; temperatures beyond +-327.67 clamp to 0x7FFF/0x8000.
  EXPECT_THAT(payload(encode_aux_frame(l, -40.0, 0.0, 0.0)),
              ElementsAre(0x60, 0xF0, 0, 0, 0, 0, 0, 0));
  EXPECT_THAT(payload(encode_aux_frame(l, 400.0, 1000.0, -1000.0)),
              ElementsAre(0xFF, 0x7F, 0xFF, 0xFF, 0x7F, 0x00, 0x00, 0x80));
  EXPECT_THAT(payload(encode_aux_frame(l, -400.0, 0.0, 0.0)),
              ElementsAre(0x00, 0x80, 0, 0, 0, 0, 0, 0));

  const auto d = decode_aux_frame(l, encode_aux_frame(l, 36.789, 12.3456789, -0.001));
  ASSERT_TRUE(d.has_value());
  EXPECT_DOUBLE_EQ(d->temp_degC, 36.79);
  EXPECT_EQ(d->raw_rate_x_dps, std::round(12.3456789 * 16384.0) / 16384.0);
  EXPECT_EQ(d->raw_rate_y_dps, std::round(-0.001 * 16384.0) / 16384.0);
}

TEST(CanLayoutTest, HeartbeatFrameBytesByHand) {
  const CanLayout l = default_can_layout();
  CanHeartbeatValues v;
  v.state = kCanNmtOperational;
  v.device_status = 0x03;
  v.uptime_s = 0x01020304;
  v.can_dropped = 0xBEEF;
  const CanFrameBytes f = encode_heartbeat_frame(l, v);
  EXPECT_EQ(f.id, 0x701U);
  EXPECT_THAT(payload(f), ElementsAre(0x05));  // CiA 301: the NMT state only
  EXPECT_EQ(decode_heartbeat_frame(l, f)->state, kCanNmtOperational);
  const CanFrameBytes d = encode_diagnostic_frame(l, v);
  EXPECT_EQ(d.id, 0x481U);
  EXPECT_THAT(payload(d), ElementsAre(0x03, 0x04, 0x03, 0x02, 0x01, 0xEF, 0xBE, 0x00));
  const auto back = decode_diagnostic_frame(l, d);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->device_status, 0x03);
  EXPECT_EQ(back->uptime_s, 0x01020304U);
  EXPECT_EQ(back->can_dropped, 0xBEEF);
  CanHeartbeatValues max;
  max.uptime_s = 0xFFFFFFFFU;
  max.can_dropped = 0xFFFF;
  max.device_status = 0xFF;
  EXPECT_EQ(decode_diagnostic_frame(l, encode_diagnostic_frame(l, max)), max);
  EXPECT_EQ(decode_heartbeat_frame(l, d), std::nullopt);
}

TEST(CanLayoutTest, ErrorFrameBytesByHand) {
  const CanLayout l = default_can_layout();
  CanErrorValues v;
  v.fault_code = CanFaultCode::kGyroDeviceLost;                                 // 0xFF01 -> 01 FF
  v.error_register = kCanErrorRegisterGeneric | kCanErrorRegisterManufacturer;  // 0x81
  v.fault_events = 0x0102;
  v.fault_detail = 0x123456;
  const CanFrameBytes f = encode_error_frame(l, v);
  EXPECT_EQ(f.id, 0x081U);
  EXPECT_THAT(payload(f), ElementsAre(0x01, 0xFF, 0x81, 0x02, 0x01, 0x56, 0x34, 0x12));
  EXPECT_EQ(decode_error_frame(l, f), v);

  // CAN overrun, 0x8110 -> 10 81; the detail saturates at 24 bits.
  CanErrorValues big;
  big.fault_code = CanFaultCode::kCanOverrun;
  big.error_register = kCanErrorRegisterGeneric | kCanErrorRegisterCommunication;
  big.fault_detail = 0x01000000;
  EXPECT_THAT(payload(encode_error_frame(l, big)),
              ElementsAre(0x10, 0x81, 0x11, 0x00, 0x00, 0xFF, 0xFF, 0xFF));
  // "Faults cleared" is code 0.
  EXPECT_THAT(payload(encode_error_frame(l, CanErrorValues{})),
              ElementsAre(0, 0, 0, 0, 0, 0, 0, 0));
}

TEST(CanLayoutTest, DecodersRejectOtherFrames) {
  const CanLayout l = default_can_layout();
  const CanFrameBytes rate = encode_rate_frame(l, 1.0, 2.0, 3, 0);
  EXPECT_FALSE(decode_aux_frame(l, rate).has_value());
  EXPECT_FALSE(decode_heartbeat_frame(l, rate).has_value());
  EXPECT_FALSE(decode_error_frame(l, rate).has_value());
  CanFrameBytes wrong_kind = rate;
  wrong_kind.extended = true;
  EXPECT_FALSE(decode_rate_frame(l, wrong_kind).has_value());
  CanFrameBytes short_frame = rate;
  short_frame.dlc = 7;
  EXPECT_FALSE(decode_rate_frame(l, short_frame).has_value());
  CanFrameBytes other_id = rate;
  other_id.id = 0x182;
  EXPECT_FALSE(decode_rate_frame(l, other_id).has_value());
  EXPECT_TRUE(decode_rate_frame(l, rate).has_value());
}

TEST(CanLayoutTest, ConfiguredExtendedIdsReachFramesAndDbc) {
  CanLayoutParams p;
  p.ids.rate = 0x18FF0001;
  p.ids.aux = 0x18FF0002;
  p.ids.heartbeat = 0x18FF0003;
  p.ids.error = 0x18FF0004;
  p.ids.extended = true;
  p.aux_period_ms = 20;
  const CanLayout l = make_can_layout(p);
  EXPECT_EQ(l.validate(), std::nullopt);
  const CanFrameBytes f = encode_rate_frame(l, 1.0, 0.0, 0, 0);
  EXPECT_EQ(f.id, 0x18FF0001U);
  EXPECT_TRUE(f.extended);
  EXPECT_TRUE(decode_rate_frame(l, f).has_value());
  EXPECT_FALSE(decode_rate_frame(default_can_layout(), f).has_value());

  const std::string dbc = generate_dbc(l);
  // 0x18FF0001 | 0x80000000 = 0x98FF0001 = 2566848513.
  EXPECT_THAT(dbc, HasSubstr("\nBO_ 2566848513 gyro_rate: 8 GYROGATE\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBO_ 2566848516 gyro_error: 8 GYROGATE\n"));
  EXPECT_THAT(dbc, HasSubstr("\nCM_ SG_ 2566848513 rate_x \""));
  EXPECT_THAT(dbc, HasSubstr("\nBA_ \"GenMsgCycleTime\" BO_ 2566848514 20;\n"));
}

TEST(CanLayoutTest, ValidateNamesTheProblem) {
  CanLayout l = default_can_layout();
  l.rate.id = 0x800;
  EXPECT_EQ(l.validate(), "frame 'gyro_rate': id 0x800 is out of range [0x0, 0x7FF] (11-bit id)");
  l.rate.extended = true;
  EXPECT_EQ(l.validate(), std::nullopt);
  l.rate.id = 0x20000000;
  EXPECT_EQ(l.validate(),
            "frame 'gyro_rate': id 0x20000000 is out of range [0x0, 0x1FFFFFFF] (29-bit id)");

  l = default_can_layout();
  l.aux.id = 0x181;
  EXPECT_EQ(l.validate(), "frame 'gyro_aux': id 0x181 is already used by frame 'gyro_rate'");
  l.aux.extended = true;  // same number, other kind: distinct ids on the bus
  EXPECT_EQ(l.validate(), std::nullopt);

  l = default_can_layout();
  l.rate.signals[1].start_bit = 20;  // rate_y over rate_x's top bits
  EXPECT_EQ(l.validate(), "frame 'gyro_rate' signal 'rate_y': bit 20 is used twice");
  l = default_can_layout();
  l.rate.dlc = 7;
  EXPECT_EQ(l.validate(), "frame 'gyro_rate' signal 'status': bits 56|8 do not fit in dlc 7");
  l = default_can_layout();
  l.rate.dlc = 9;
  EXPECT_THAT(l.validate().value_or(""), HasSubstr("dlc 9 is not a CAN length"));
  l = default_can_layout();
  l.rate.signals[0].factor = 0.0;
  EXPECT_EQ(l.validate(), "frame 'gyro_rate' signal 'rate_x': factor 0 must be finite and > 0");
  l = default_can_layout();
  l.rate.signals.pop_back();
  EXPECT_EQ(l.validate(), "frame 'gyro_rate': has no signal 'status' (the encoder needs it)");
  l = default_can_layout();
  l.heartbeat.period_ms = 70000;
  EXPECT_EQ(l.validate(), "frame 'gyro_heartbeat': period_ms 70000 is out of range [0, 65535]");
  l = default_can_layout();
  l.error.signals[0].unit = "a\"b";
  EXPECT_THAT(l.validate().value_or(""), HasSubstr("unit has a '\"'"));
}

// The encoders pack the handles resolved from the frames: a frame changed after
// make_can_layout() makes the layout stale (validate() says so) until resolve().
TEST(CanLayoutTest, HandlesFollowTheFramesAfterResolve) {
  CanLayout l = default_can_layout();
  EXPECT_EQ(l, default_can_layout());
  l.rate.signals[2].min = 10;  // counter: raw values below 10 clamp to 10
  EXPECT_THAT(l.validate().value_or(""), HasSubstr("call resolve()"));
  l.resolve();
  EXPECT_EQ(l.validate(), std::nullopt);
  EXPECT_EQ(encode_rate_frame(l, 0.0, 0.0, 3, 0).data[6], 10);
  EXPECT_EQ(encode_rate_frame(l, 0.0, 0.0, 11, 0).data[6], 11);
  EXPECT_EQ(decode_rate_frame(l, encode_rate_frame(l, 0.0, 0.0, 3, 0))->counter, 10);
}

TEST(CanSignalTest, IntelAndMotorolaBitPositions) {
  CanSignal s;
  s.length = 12;
  s.min = -2048;
  s.max = 4095;
  std::array<std::uint8_t, 8> data{};

  // Intel, start bit 4 (byte 0 bit 4): low nibble of 0xABC in byte 0's high nibble, then 0xAB.
  s.start_bit = 4;
  s.little_endian = true;
  EXPECT_FALSE(write_signal_raw(s, 0xABC, data));
  EXPECT_THAT(data, ElementsAre(0xC0, 0xAB, 0, 0, 0, 0, 0, 0));
  EXPECT_EQ(read_signal_raw(s, data), 0xABC);
  s.is_signed = true;
  EXPECT_EQ(read_signal_raw(s, data), 0xABC - 4096);  // sign-extended

  // Motorola, start bit 11 = MSB at byte 1 bit 3: 0xA in byte 1's low nibble, 0xBC in byte 2.
  data.fill(0);
  s.is_signed = false;
  s.little_endian = false;
  s.start_bit = 11;
  EXPECT_FALSE(write_signal_raw(s, 0xABC, data));
  EXPECT_THAT(data, ElementsAre(0, 0x0A, 0xBC, 0, 0, 0, 0, 0));
  EXPECT_EQ(read_signal_raw(s, data), 0xABC);

  // Motorola 16 bits from bit 7: plain big-endian bytes 0-1.
  data.fill(0);
  s.start_bit = 7;
  s.length = 16;
  s.max = 65535;
  EXPECT_FALSE(write_signal_raw(s, 0x1234, data));
  EXPECT_THAT(data, ElementsAre(0x12, 0x34, 0, 0, 0, 0, 0, 0));

  // Writing leaves the other bits alone; clamping reports true.
  data.fill(0xFF);
  s.little_endian = true;
  s.start_bit = 8;
  s.length = 8;
  s.max = 100;
  EXPECT_TRUE(write_signal_raw(s, 300, data));
  EXPECT_THAT(data, ElementsAre(0xFF, 100, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF));
}

}  // namespace
}  // namespace gyrogate::protocol
