// The Modbus face's pure parts: the four word orders (hand-made vectors and libmodbus 3.1.6's
// own getters), the unlock window, the input and holding tables and their encoders, every
// rule of the write validation (exception code and "nothing changes"), the read validation and
// the generated Markdown. No socket: libmodbus is linked only for its data conversion
// functions.
#include "protocol/modbus_register_map.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/can_layout.hpp"

namespace gyrogate::protocol {
namespace {

using ::testing::HasSubstr;
using Clock = ModbusUnlock::Clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

using Regs = std::array<std::uint16_t, 2>;

constexpr ModbusWordOrder kABCD = ModbusWordOrder::kABCD;
constexpr ModbusWordOrder kBADC = ModbusWordOrder::kBADC;
constexpr ModbusWordOrder kCDAB = ModbusWordOrder::kCDAB;
constexpr ModbusWordOrder kDCBA = ModbusWordOrder::kDCBA;

// A fixed point in time; the tests never read a clock.
const Clock::time_point kT0 = Clock::time_point{} + std::chrono::hours(1000);

// libmodbus' getter for `order`.
float libmodbus_get(const std::uint16_t* r, ModbusWordOrder order) {
  switch (order) {
    case kABCD:
      return modbus_get_float_abcd(r);
    case kBADC:
      return modbus_get_float_badc(r);
    case kCDAB:
      return modbus_get_float_cdab(r);
    case kDCBA:
      return modbus_get_float_dcba(r);
  }
  return 0.0F;
}

// The four bytes as they go on the wire (each register high byte first).
std::array<std::uint8_t, 4> wire_bytes(const Regs& r) {
  return {static_cast<std::uint8_t>(r[0] >> 8), static_cast<std::uint8_t>(r[0] & 0xFF),
          static_cast<std::uint8_t>(r[1] >> 8), static_cast<std::uint8_t>(r[1] & 0xFF)};
}

// ---- word order -----------------------------------------------------------------------------

TEST(ModbusWordOrderTest, NamesAndRegisterValues) {
  const std::vector<std::string> names = {"ABCD", "BADC", "CDAB", "DCBA"};
  for (std::size_t i = 0; i < kModbusWordOrders.size(); ++i) {
    const ModbusWordOrder o = kModbusWordOrders[i];
    EXPECT_EQ(to_string(o), names[i]);
    EXPECT_EQ(parse_modbus_word_order(names[i]), o);
    EXPECT_EQ(static_cast<std::size_t>(o), i);
    EXPECT_EQ(modbus_word_order_from_register(static_cast<std::uint16_t>(i)), o);
  }
  EXPECT_EQ(parse_modbus_word_order("abcd"), std::nullopt);
  EXPECT_EQ(parse_modbus_word_order("ABDC"), std::nullopt);
  EXPECT_EQ(parse_modbus_word_order(""), std::nullopt);
  EXPECT_EQ(modbus_word_order_from_register(4), std::nullopt);
  EXPECT_EQ(modbus_word_order_from_register(0xFFFF), std::nullopt);
}

struct FloatVector {
  float value;
  ModbusWordOrder order;
  Regs registers;
};

// Hand-made: 1.0f = 0x3F800000, 123.456f = 0x42F6E979, -2.5f = 0xC0200000.
const std::vector<FloatVector> kFloatVectors = {
    {1.0F, kABCD, {0x3F80, 0x0000}},     {1.0F, kBADC, {0x803F, 0x0000}},
    {1.0F, kCDAB, {0x0000, 0x3F80}},     {1.0F, kDCBA, {0x0000, 0x803F}},
    {123.456F, kABCD, {0x42F6, 0xE979}}, {123.456F, kBADC, {0xF642, 0x79E9}},
    {123.456F, kCDAB, {0xE979, 0x42F6}}, {123.456F, kDCBA, {0x79E9, 0xF642}},
    {-2.5F, kABCD, {0xC020, 0x0000}},    {-2.5F, kBADC, {0x20C0, 0x0000}},
    {-2.5F, kCDAB, {0x0000, 0xC020}},    {-2.5F, kDCBA, {0x0000, 0x20C0}},
};

TEST(ModbusWordOrderTest, FloatHandVectorsInEveryOrder) {
  ASSERT_EQ(std::bit_cast<std::uint32_t>(123.456F), 0x42F6E979U);
  for (const FloatVector& v : kFloatVectors) {
    EXPECT_EQ(encode_modbus_float32(v.value, v.order), v.registers)
        << v.value << " " << to_string(v.order);
    EXPECT_EQ(decode_modbus_float32(v.registers[0], v.registers[1], v.order), v.value)
        << v.value << " " << to_string(v.order);
  }
}

TEST(ModbusWordOrderTest, Uint32AndInt32HandVectors) {
  EXPECT_EQ(encode_modbus_uint32(0x11223344U, kABCD), (Regs{0x1122, 0x3344}));
  EXPECT_EQ(encode_modbus_uint32(0x11223344U, kBADC), (Regs{0x2211, 0x4433}));
  EXPECT_EQ(encode_modbus_uint32(0x11223344U, kCDAB), (Regs{0x3344, 0x1122}));
  EXPECT_EQ(encode_modbus_uint32(0x11223344U, kDCBA), (Regs{0x4433, 0x2211}));
  for (const ModbusWordOrder o : kModbusWordOrders) {
    for (const std::uint32_t v : {0U, 1U, 0x7FFU, 0x18FF0001U, 0xFFFFFFFFU, 0x80000000U}) {
      const Regs r = encode_modbus_uint32(v, o);
      EXPECT_EQ(decode_modbus_uint32(r[0], r[1], o), v) << to_string(o);
    }
    for (const std::int32_t v : {0, -1, -2, std::numeric_limits<std::int32_t>::min(),
                                 std::numeric_limits<std::int32_t>::max()}) {
      const Regs r = encode_modbus_int32(v, o);
      EXPECT_EQ(decode_modbus_int32(r[0], r[1], o), v) << to_string(o);
      EXPECT_EQ(r, encode_modbus_uint32(static_cast<std::uint32_t>(v), o));
    }
  }
  EXPECT_EQ(encode_modbus_int32(-2, kABCD), (Regs{0xFFFF, 0xFFFE}));
  EXPECT_EQ(encode_modbus_int32(-2, kCDAB), (Regs{0xFFFE, 0xFFFF}));
}

// The name says the order of the bytes on the wire: A is the most significant byte.
TEST(ModbusWordOrderTest, NameIsTheWireByteOrder) {
  const std::uint32_t value = 0xA1B2C3D4U;
  const std::array<std::uint8_t, 4> big_endian = {0xA1, 0xB2, 0xC3, 0xD4};
  for (const ModbusWordOrder o : kModbusWordOrders) {
    const std::string_view name = to_string(o);
    const std::array<std::uint8_t, 4> wire = wire_bytes(encode_modbus_uint32(value, o));
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(wire[i], big_endian[static_cast<std::size_t>(name[i] - 'A')]) << name << i;
    }
  }
}

// libmodbus 3.1.6's getters read what the encoders write, bit for bit, in every order.
TEST(ModbusWordOrderTest, LibmodbusGettersReadTheEncodedFloats) {
  const std::vector<float> values = {0.0F,     -0.0F,    1.0F,     -1.0F,      123.456F,
                                     -2.5F,    1e-38F,   3.4e38F,  0.0001F,    -327.68F,
                                     1.0F / 3, 65536.5F, 7.0e-45F, -12345.678F};
  for (const ModbusWordOrder o : kModbusWordOrders) {
    for (const float v : values) {
      const Regs r = encode_modbus_float32(v, o);
      const float back = libmodbus_get(r.data(), o);
      EXPECT_EQ(std::bit_cast<std::uint32_t>(back), std::bit_cast<std::uint32_t>(v))
          << v << " " << to_string(o);
    }
    for (const FloatVector& fv : kFloatVectors) {
      if (fv.order == o) {
        EXPECT_EQ(libmodbus_get(fv.registers.data(), o), fv.value) << to_string(o);
      }
    }
  }
}

#if LIBMODBUS_VERSION_MAJOR == 3 && LIBMODBUS_VERSION_MINOR == 1 && LIBMODBUS_VERSION_MICRO == 6
// Documents why the gateway does not use libmodbus 3.1.6's setters (modbus_set_float_*): on a
// little-endian host they store the bytes A B C D in memory order, so each register comes out
// byte-swapped (upstream issues #757, #807). On a big-endian host they match their names.
TEST(ModbusWordOrderTest, Libmodbus316SettersAreByteSwappedOnLittleEndianHosts) {
  struct Setter {
    void (*set)(float, std::uint16_t*);
    ModbusWordOrder named;
    ModbusWordOrder actual_on_little_endian;
  };
  const std::vector<Setter> setters = {
      {modbus_set_float_abcd, kABCD, kBADC},
      {modbus_set_float_badc, kBADC, kABCD},
      {modbus_set_float_cdab, kCDAB, kDCBA},
      {modbus_set_float_dcba, kDCBA, kCDAB},
  };
  for (const Setter& s : setters) {
    for (const float v : {1.0F, 123.456F, -2.5F}) {
      Regs r{};
      s.set(v, r.data());
      const ModbusWordOrder actual =
          std::endian::native == std::endian::little ? s.actual_on_little_endian : s.named;
      EXPECT_EQ(r, encode_modbus_float32(v, actual)) << to_string(s.named) << " " << v;
    }
  }
}
#endif

// ---- unlock ---------------------------------------------------------------------------------

TEST(ModbusUnlockTest, KeyOpensAWindowOfSixtySeconds) {
  ModbusUnlock u;
  EXPECT_FALSE(u.is_unlocked(kT0));
  EXPECT_EQ(u.register_value(kT0), 0);
  EXPECT_EQ(u.unlocked_until(), std::nullopt);
  EXPECT_EQ(u.window(), seconds(60));

  u.write(kModbusUnlockKey, kT0);
  EXPECT_TRUE(u.is_unlocked(kT0));
  EXPECT_TRUE(u.is_unlocked(kT0 + seconds(60) - milliseconds(1)));
  EXPECT_FALSE(u.is_unlocked(kT0 + seconds(60)));  // the end of the window is locked
  EXPECT_FALSE(u.is_unlocked(kT0 + seconds(3600)));
  EXPECT_EQ(u.register_value(kT0 + seconds(1)), 0xC0DE);
  EXPECT_EQ(u.register_value(kT0 + seconds(61)), 0);
  EXPECT_EQ(u.unlocked_until(), kT0 + seconds(60));
}

TEST(ModbusUnlockTest, KeyAgainRestartsTheWindow) {
  ModbusUnlock u;
  u.write(kModbusUnlockKey, kT0);
  u.write(kModbusUnlockKey, kT0 + seconds(30));
  EXPECT_TRUE(u.is_unlocked(kT0 + seconds(89)));
  EXPECT_FALSE(u.is_unlocked(kT0 + seconds(90)));
  // After the window ran out the key unlocks again.
  u.write(kModbusUnlockKey, kT0 + seconds(500));
  EXPECT_TRUE(u.is_unlocked(kT0 + seconds(500)));
}

TEST(ModbusUnlockTest, AnyOtherValueLocks) {
  for (const std::uint16_t v : {std::uint16_t{0}, std::uint16_t{1}, std::uint16_t{0xC0DF},
                                std::uint16_t{0xDEC0}, std::uint16_t{0xFFFF}}) {
    ModbusUnlock u;
    u.write(kModbusUnlockKey, kT0);
    u.write(v, kT0 + seconds(1));
    EXPECT_FALSE(u.is_unlocked(kT0 + seconds(1))) << v;
    EXPECT_EQ(u.unlocked_until(), std::nullopt);
    ModbusUnlock locked;
    locked.write(v, kT0);
    EXPECT_FALSE(locked.is_unlocked(kT0)) << v;
  }
  ModbusUnlock u;
  u.write(kModbusUnlockKey, kT0);
  u.lock();
  EXPECT_FALSE(u.is_unlocked(kT0));
  EXPECT_EQ(u, ModbusUnlock{});
}

TEST(ModbusUnlockTest, WindowIsAParameter) {
  ModbusUnlock u(seconds(5));
  u.write(kModbusUnlockKey, kT0);
  EXPECT_TRUE(u.is_unlocked(kT0 + seconds(4)));
  EXPECT_FALSE(u.is_unlocked(kT0 + seconds(5)));
  ModbusUnlock never(Clock::duration::zero());
  never.write(kModbusUnlockKey, kT0);
  EXPECT_FALSE(never.is_unlocked(kT0));
}

// ---- tables ---------------------------------------------------------------------------------

void expect_well_formed(ModbusTable table, std::uint16_t count) {
  std::uint32_t next = 0;
  std::set<std::string_view> names;
  for (const ModbusRegister& r : modbus_registers(table)) {
    EXPECT_EQ(r.address, next) << r.name;
    next += r.count;
    EXPECT_TRUE(names.insert(r.name).second) << "duplicate " << r.name;
    EXPECT_FALSE(r.description.empty()) << r.name;
    EXPECT_EQ(r.description.find('|'), std::string_view::npos) << r.name;
    EXPECT_EQ(r.description.find('\n'), std::string_view::npos) << r.name;
    for (const char c : r.name) {
      EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || c == '_') << r.name;
    }
    const std::uint16_t expected_count =
        r.type == ModbusRegisterType::kUint32 || r.type == ModbusRegisterType::kFloat32
            ? 2
            : (r.type == ModbusRegisterType::kString ? r.count : 1);
    EXPECT_EQ(r.count, expected_count) << r.name;
    EXPECT_EQ(r.scale != 1.0, r.type == ModbusRegisterType::kInt16) << r.name;
    EXPECT_EQ(find_modbus_register(table, r.name), &r);
    for (std::uint16_t a = r.address; a < r.address + r.count; ++a) {
      EXPECT_EQ(modbus_register_at(table, a), &r) << r.name << " " << a;
    }
  }
  EXPECT_EQ(next, count);
  EXPECT_EQ(modbus_register_at(table, count), nullptr);
  EXPECT_EQ(find_modbus_register(table, "nonexistent"), nullptr);
}

TEST(ModbusRegisterMapTest, TablesCoverTheirBlocksWithoutGaps) {
  expect_well_formed(ModbusTable::kInputRegisters, kModbusInputRegisterCount);
  expect_well_formed(ModbusTable::kHoldingRegisters, kModbusHoldingRegisterCount);
  EXPECT_EQ(modbus_holding_registers()[kModbusHoldingUnlock].name, "unlock");
  EXPECT_EQ(modbus_holding_registers()[kModbusHoldingCommand].name, "command");
  const ModbusRegister* identity =
      find_modbus_register(ModbusTable::kInputRegisters, "model_identity");
  ASSERT_NE(identity, nullptr);
  EXPECT_EQ(identity->count * 2U, kModbusModelIdentityLength);
  // Every 32-bit value starts at an even address (clients that read pairs align them).
  for (const ModbusTable t : {ModbusTable::kInputRegisters, ModbusTable::kHoldingRegisters}) {
    for (const ModbusRegister& r : modbus_registers(t)) {
      if (r.count == 2) {
        EXPECT_EQ(r.address % 2, 0) << r.name;
      }
    }
  }
}

// ---- input registers ------------------------------------------------------------------------

std::uint16_t input_at(const std::array<std::uint16_t, kModbusInputRegisterCount>& regs,
                       std::string_view name, std::size_t word = 0) {
  const ModbusRegister* r = find_modbus_register(ModbusTable::kInputRegisters, name);
  EXPECT_NE(r, nullptr) << name;
  return r == nullptr ? 0 : regs[r->address + word];
}

float input_float(const std::array<std::uint16_t, kModbusInputRegisterCount>& regs,
                  std::string_view name, ModbusWordOrder o) {
  return decode_modbus_float32(input_at(regs, name, 0), input_at(regs, name, 1), o);
}

std::uint32_t input_uint32(const std::array<std::uint16_t, kModbusInputRegisterCount>& regs,
                           std::string_view name, ModbusWordOrder o) {
  return decode_modbus_uint32(input_at(regs, name, 0), input_at(regs, name, 1), o);
}

std::int16_t input_int16(const std::array<std::uint16_t, kModbusInputRegisterCount>& regs,
                         std::string_view name) {
  return static_cast<std::int16_t>(input_at(regs, name));
}

ModbusInputValues sample_values() {
  ModbusInputValues v;
  v.rate_x_dps = 12.345;
  v.rate_y_dps = -0.5;
  v.raw_rate_x_dps = 12.5;
  v.raw_rate_y_dps = -0.625;
  v.rate_z_dps = 3.75;
  v.raw_rate_z_dps = -7.125;
  v.rate_axes = 3;
  v.compensated_axes = 7;
  v.temp_degC = 25.25;
  v.status = kCanStatusModelLoaded | kCanStatusCompensationOn | kModbusStatusConfigUnlocked;
  v.fault_code = static_cast<std::uint16_t>(CanFaultCode::kGyroFrameErrors);
  v.model_generation = 3;
  v.published_samples = 0x1'0000'0005ULL;  // more than 32 bits: the low 32 are published
  v.good_frames = 1000;
  v.bad_checksums = 2;
  v.bytes_skipped = 37;
  v.lost_frames = 4;
  v.can_frames_sent = 0xFFFF'FFFFULL;
  v.can_frames_dropped = 6;
  v.modbus_requests = 70000;
  v.modbus_exceptions = 8;
  v.uptime_s = 86400;
  set_model_identity(v, "elm-v3 2024-06-01");
  v.nmt_state = kCanNmtPreOperational;
  v.bias_capture_result = 2;
  v.bias_capture_dps = {0.125, -0.25, 0.5};
  v.bias_capture_u_dps = {0.001953125, 0.0009765625, 0.00048828125};
  v.bias_capture_s = 5.0;
  v.out_of_envelope_samples = 0x1'0002'0003ULL;  // the low 32 bits go out
  v.can_bus_load_permille = 1083;
  v.can_frames_per_s = 4012;
  v.can_bitrate_bps = 500000;
  v.can_queue_full_drops = 0x2'0000'0009ULL;
  return v;
}

TEST(ModbusInputRegistersTest, EveryValueInEveryWordOrder) {
  const ModbusInputValues v = sample_values();
  for (const ModbusWordOrder o : kModbusWordOrders) {
    SCOPED_TRACE(std::string(to_string(o)));
    const auto regs = encode_input_registers(v, o);
    EXPECT_EQ(input_at(regs, "map_version"), kModbusMapVersion);
    EXPECT_EQ(input_at(regs, "status"), 0x0103);
    EXPECT_EQ(input_at(regs, "fault_code"), 0xFF03);
    EXPECT_EQ(input_at(regs, "model_generation"), 3);
    EXPECT_EQ(input_at(regs, "word_order"), static_cast<std::uint16_t>(o));

    EXPECT_EQ(input_float(regs, "rate_x_dps", o), 12.345F);
    EXPECT_EQ(input_float(regs, "rate_y_dps", o), -0.5F);
    EXPECT_EQ(input_float(regs, "raw_rate_x_dps", o), 12.5F);
    EXPECT_EQ(input_float(regs, "raw_rate_y_dps", o), -0.625F);
    EXPECT_EQ(input_float(regs, "temperature_degC", o), 25.25F);
    EXPECT_EQ(input_float(regs, "rate_z_dps", o), 3.75F);
    EXPECT_EQ(input_float(regs, "raw_rate_z_dps", o), -7.125F);
    EXPECT_EQ(input_int16(regs, "rate_z_dps_i16"), 375);
    EXPECT_EQ(input_int16(regs, "raw_rate_z_dps_i16"), -713);  // -712.5
    EXPECT_EQ(input_at(regs, "rate_axes"), 3);
    EXPECT_EQ(input_at(regs, "compensated_axes"), 7);
    EXPECT_EQ(input_uint32(regs, "out_of_envelope_samples", o), 0x0002'0003U);
    EXPECT_EQ(input_at(regs, "can_bus_load_permille"), 1083);
    EXPECT_EQ(input_at(regs, "can_frames_per_s"), 4012);
    EXPECT_EQ(input_uint32(regs, "can_bitrate_bps", o), 500000U);
    EXPECT_EQ(input_uint32(regs, "can_queue_full_drops", o), 9U);
    // The bus budget comes after every address of map version 3.
    EXPECT_EQ(find_modbus_register(ModbusTable::kInputRegisters, "can_bus_load_permille")->address,
              82);
    // The envelope's counter comes after every address of map version 2.
    EXPECT_EQ(
        find_modbus_register(ModbusTable::kInputRegisters, "out_of_envelope_samples")->address, 80);
    // The z registers come after every address of map version 1.
    EXPECT_EQ(find_modbus_register(ModbusTable::kInputRegisters, "rate_z_dps_i16")->address, 56);
    EXPECT_EQ(find_modbus_register(ModbusTable::kHoldingRegisters, "bias_trim_z_dps")->address, 22);

    EXPECT_EQ(input_int16(regs, "rate_x_dps_i16"), 1235);  // 1234.5 rounds away from zero
    EXPECT_EQ(input_int16(regs, "rate_y_dps_i16"), -50);
    EXPECT_EQ(input_int16(regs, "raw_rate_x_dps_i16"), 1250);
    EXPECT_EQ(input_int16(regs, "raw_rate_y_dps_i16"), -63);  // -62.5
    EXPECT_EQ(input_int16(regs, "temperature_degC_i16"), 2525);

    EXPECT_EQ(input_uint32(regs, "published_samples", o), 5U);
    EXPECT_EQ(input_uint32(regs, "good_frames", o), 1000U);
    EXPECT_EQ(input_uint32(regs, "bad_checksums", o), 2U);
    EXPECT_EQ(input_uint32(regs, "bytes_skipped", o), 37U);
    EXPECT_EQ(input_uint32(regs, "lost_frames", o), 4U);
    EXPECT_EQ(input_uint32(regs, "can_frames_sent", o), 0xFFFFFFFFU);
    EXPECT_EQ(input_uint32(regs, "can_frames_dropped", o), 6U);
    EXPECT_EQ(input_uint32(regs, "modbus_requests", o), 70000U);
    EXPECT_EQ(input_uint32(regs, "modbus_exceptions", o), 8U);
    EXPECT_EQ(input_uint32(regs, "uptime_s", o), 86400U);
    EXPECT_EQ(regs[find_modbus_register(ModbusTable::kInputRegisters, "nmt_state")->address], 0x7F);
    EXPECT_EQ(
        regs[find_modbus_register(ModbusTable::kInputRegisters, "bias_capture_result")->address],
        2);
    EXPECT_EQ(input_float(regs, "bias_capture_x_dps", o), 0.125F);
    EXPECT_EQ(input_float(regs, "bias_capture_y_dps", o), -0.25F);
    EXPECT_EQ(input_float(regs, "bias_capture_z_dps", o), 0.5F);
    EXPECT_EQ(input_float(regs, "bias_capture_x_u_dps", o), 0.001953125F);
    EXPECT_EQ(input_float(regs, "bias_capture_z_u_dps", o), 0.00048828125F);
    EXPECT_EQ(input_float(regs, "bias_capture_s", o), 5.0F);

    const ModbusRegister* id = find_modbus_register(ModbusTable::kInputRegisters, "model_identity");
    EXPECT_EQ(decode_modbus_string(std::span(regs).subspan(id->address, id->count)),
              "elm-v3 2024-06-01");
    EXPECT_EQ(regs[id->address], ('e' << 8) | 'l');  // first character in the high byte
    EXPECT_EQ(regs[id->address + id->count - 1], 0);

    // libmodbus' getter for the configured order reads every float32 register.
    for (const ModbusRegister& r : modbus_input_registers()) {
      if (r.type != ModbusRegisterType::kFloat32) continue;
      EXPECT_EQ(libmodbus_get(&regs[r.address], o), input_float(regs, r.name, o)) << r.name;
    }
  }
  // The 16-bit registers do not depend on the word order.
  const auto abcd = encode_input_registers(v, kABCD);
  const auto dcba = encode_input_registers(v, kDCBA);
  for (const ModbusRegister& r : modbus_input_registers()) {
    if (r.count == 2 || r.name == "word_order") continue;
    for (std::uint16_t a = r.address; a < r.address + r.count; ++a) {
      EXPECT_EQ(abcd[a], dcba[a]) << r.name;
    }
  }
  // In ABCD the high word of the float's bits comes first.
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(12.345F);
  EXPECT_EQ(input_at(abcd, "rate_x_dps", 0), bits >> 16);
  EXPECT_EQ(input_at(abcd, "rate_x_dps", 1), bits & 0xFFFF);
}

TEST(ModbusInputRegistersTest, NotAvailableValues) {
  const ModbusInputValues v;  // no sample yet: rates and temperature are NaN
  for (const ModbusWordOrder o : kModbusWordOrders) {
    const auto regs = encode_input_registers(v, o);
    for (const std::string_view n :
         {"rate_x_dps", "rate_y_dps", "raw_rate_x_dps", "raw_rate_y_dps", "temperature_degC"}) {
      EXPECT_EQ(input_uint32(regs, n, o), 0x7FC00000U) << n << " " << to_string(o);
    }
    for (const std::string_view n : {"rate_x_dps_i16", "rate_y_dps_i16", "raw_rate_x_dps_i16",
                                     "raw_rate_y_dps_i16", "temperature_degC_i16"}) {
      EXPECT_EQ(input_at(regs, n), 0x8000) << n;
    }
  }
  // A negative NaN with a payload is published as the same quiet NaN.
  ModbusInputValues w;
  w.rate_x_dps = -std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(input_uint32(encode_input_registers(w, kABCD), "rate_x_dps", kABCD), 0x7FC00000U);
}

TEST(ModbusInputRegistersTest, ScaledInt16SaturatesAndRounds) {
  EXPECT_EQ(encode_modbus_scaled_int16(2.5, 1.0), 3);
  EXPECT_EQ(encode_modbus_scaled_int16(-2.5, 1.0), static_cast<std::uint16_t>(-3));
  EXPECT_EQ(encode_modbus_scaled_int16(2.4999, 1.0), 2);
  EXPECT_EQ(encode_modbus_scaled_int16(0.0, 0.01), 0);
  EXPECT_EQ(encode_modbus_scaled_int16(-0.0, 0.01), 0);
  EXPECT_EQ(encode_modbus_scaled_int16(327.67, 0.01), 32767);
  EXPECT_EQ(encode_modbus_scaled_int16(327.674, 0.01), 32767);
  EXPECT_EQ(encode_modbus_scaled_int16(400.0, 0.01), 32767);
  EXPECT_EQ(encode_modbus_scaled_int16(-327.67, 0.01), 0x8001);
  EXPECT_EQ(encode_modbus_scaled_int16(-400.0, 0.01), 0x8001);  // never 0x8000
  EXPECT_EQ(encode_modbus_scaled_int16(-1e300, 0.01), 0x8001);
  EXPECT_EQ(encode_modbus_scaled_int16(std::numeric_limits<double>::infinity(), 0.01), 32767);
  EXPECT_EQ(encode_modbus_scaled_int16(-std::numeric_limits<double>::infinity(), 0.01), 0x8001);
  EXPECT_EQ(encode_modbus_scaled_int16(std::numeric_limits<double>::quiet_NaN(), 0.01), 0x8000);

  ModbusInputValues v = sample_values();
  v.rate_x_dps = 450.0;  // a STIM300 covers +-400 deg/s
  v.rate_y_dps = -1e9;
  const auto regs = encode_input_registers(v, kABCD);
  EXPECT_EQ(input_int16(regs, "rate_x_dps_i16"), 32767);
  EXPECT_EQ(input_int16(regs, "rate_y_dps_i16"), -32767);
  EXPECT_EQ(input_float(regs, "rate_x_dps", kABCD), 450.0F);
  EXPECT_EQ(input_float(regs, "rate_y_dps", kABCD), -1e9F);
  v.rate_x_dps = 1e300;  // beyond float: infinity, not undefined behaviour
  EXPECT_EQ(input_float(encode_input_registers(v, kABCD), "rate_x_dps", kABCD),
            std::numeric_limits<float>::infinity());
}

TEST(ModbusInputRegistersTest, ModelIdentityIsPrintableAsciiUpTo32Characters) {
  ModbusInputValues v;
  const ModbusRegister* id = find_modbus_register(ModbusTable::kInputRegisters, "model_identity");
  auto identity = [&] {
    const auto regs = encode_input_registers(v, kABCD);
    return decode_modbus_string(std::span(regs).subspan(id->address, id->count));
  };
  EXPECT_EQ(identity(), "");
  set_model_identity(v, "0123456789abcdefghijklmnopqrstuvwxyz");
  EXPECT_EQ(identity(), "0123456789abcdefghijklmnopqrstuv");
  set_model_identity(v, "tab\there \xC3\xA9");
  EXPECT_EQ(identity(), "tab?here ??");
  set_model_identity(v, "odd");  // shorter again: no leftovers
  EXPECT_EQ(identity(), "odd");
  const auto regs = encode_input_registers(v, kABCD);
  EXPECT_EQ(regs[id->address], ('o' << 8) | 'd');
  EXPECT_EQ(regs[id->address + 1], 'd' << 8);
}

// ---- holding registers ----------------------------------------------------------------------

std::uint16_t holding_address(std::string_view name) {
  const ModbusRegister* r = find_modbus_register(ModbusTable::kHoldingRegisters, name);
  EXPECT_NE(r, nullptr) << name;
  return r == nullptr ? 0 : r->address;
}

ModbusUnlock unlocked_at(Clock::time_point t) {
  ModbusUnlock u;
  u.write(kModbusUnlockKey, t);
  return u;
}

ModbusHoldingValues changed_values() {
  ModbusHoldingValues v;
  v.compensation = false;
  v.can_mode = 2;
  v.decimation = 40;
  v.aux_period_ms = 0;
  v.heartbeat_period_ms = 65535;
  v.extended_ids = true;
  v.unit_id = 247;
  v.bias_trim_x_lsb = -32767;
  v.bias_trim_y_lsb = 123;
  v.rate_id = 0x18FF0001;
  v.aux_id = 0x18FF0002;
  v.heartbeat_id = 0x80;  // a 29-bit id may equal the SYNC id
  v.error_id = 0x1FFFFFFF;
  v.sync_id = 0x7FF;
  return v;
}

TEST(ModbusHoldingRegistersTest, DefaultsAreValidAndEncodeAsDocumented) {
  const ModbusHoldingValues v;
  EXPECT_EQ(validate_holding_values(v), std::nullopt);
  const auto regs = encode_holding_registers(v, ModbusUnlock{}, kT0);
  const std::array<std::uint16_t, kModbusHoldingRegisterCount> expected = {
      0,     0,      1,      0,      10,     100,    1000,   0,      0,
      1,     0,      0,      0x0000, 0x0181, 0x0000, 0x0281, 0x0000, 0x0701,
      0x000, 0x0081, 0x0000, 0x0080, 0,      1,      0x0000, 0x0381,  // 22..25: z
      0,     0,      0,      0,      0,      0,                       // 26..31 reserved
      1,     1,      0x0000, 0x0481, 5};
  EXPECT_EQ(regs, expected);
  EXPECT_EQ(encode_holding_registers(v, unlocked_at(kT0), kT0 + seconds(59))[0], 0xC0DE);
  EXPECT_EQ(encode_holding_registers(v, unlocked_at(kT0), kT0 + seconds(60))[0], 0);

  ModbusHoldingValues c = changed_values();
  c.word_order = kCDAB;
  const auto cr = encode_holding_registers(c, ModbusUnlock{}, kT0);
  EXPECT_EQ(cr[holding_address("rate_id")], 0x0001);  // CDAB: low word first
  EXPECT_EQ(cr[holding_address("rate_id") + 1], 0x18FF);
  EXPECT_EQ(cr[holding_address("bias_trim_x_dps")], 0x8001);  // -32767
  EXPECT_EQ(cr[holding_address("word_order")], 2);
  EXPECT_EQ(cr[kModbusHoldingCommand], 0);
}

// The whole block written back (with the key in the unlock register) gives the same values,
// in every word order.
TEST(ModbusHoldingRegistersTest, BlockRoundTripInEveryWordOrder) {
  for (const ModbusWordOrder o : kModbusWordOrders) {
    ModbusHoldingValues current;
    current.word_order = o;
    ModbusHoldingValues wanted = changed_values();
    wanted.word_order = o;
    auto block = encode_holding_registers(wanted, ModbusUnlock{}, kT0);
    block[kModbusHoldingUnlock] = kModbusUnlockKey;
    const ModbusWriteResult r = validate_holding_write(current, 0, block, ModbusUnlock{}, kT0);
    ASSERT_TRUE(r.ok()) << r.rejection().reason;
    EXPECT_EQ(r.accepted().values, wanted) << to_string(o);
    EXPECT_EQ(r.accepted().command, ModbusCommand::kNone);
    EXPECT_TRUE(r.accepted().unlock.is_unlocked(kT0));
  }
}

// A client that reads the block while unlocked and writes it back changes nothing and stays
// unlocked (the unlock register reads back the key, the command register 0).
TEST(ModbusHoldingRegistersTest, ReadModifyWriteWhileUnlocked) {
  const ModbusHoldingValues current = changed_values();
  const ModbusUnlock unlock = unlocked_at(kT0);
  auto block = encode_holding_registers(current, unlock, kT0 + seconds(10));
  block[holding_address("decimation")] = 7;
  const ModbusWriteResult r = validate_holding_write(current, 0, block, unlock, kT0 + seconds(10));
  ASSERT_TRUE(r.ok()) << r.rejection().reason;
  ModbusHoldingValues expected = current;
  expected.decimation = 7;
  EXPECT_EQ(r.accepted().values, expected);
  EXPECT_EQ(r.accepted().command, ModbusCommand::kNone);
  EXPECT_EQ(r.accepted().unlock.unlocked_until(), kT0 + seconds(70));  // renewed
}

ModbusWriteResult write1(const ModbusHoldingValues& current, std::string_view name,
                         std::uint16_t value, const ModbusUnlock& unlock,
                         Clock::time_point now = kT0) {
  const std::array<std::uint16_t, 1> v = {value};
  return validate_holding_write(current, holding_address(name), v, unlock, now);
}

ModbusWriteResult write_n(const ModbusHoldingValues& current, std::uint16_t address,
                          std::vector<std::uint16_t> values, const ModbusUnlock& unlock,
                          Clock::time_point now = kT0) {
  return validate_holding_write(current, address, values, unlock, now);
}

void expect_rejected(const ModbusWriteResult& r, ModbusExceptionCode code,
                     const std::string& reason) {
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.rejection().code, code) << r.rejection().reason;
  EXPECT_EQ(r.rejection().reason, reason);
}

TEST(ModbusHoldingWriteTest, LockedConfigurationIsIllegalFunction) {
  const ModbusHoldingValues current;
  const std::string locked =
      "configuration writes are locked: write 0xC0DE to holding register 0 (unlock) first";
  expect_rejected(write1(current, "decimation", 5, ModbusUnlock{}),
                  ModbusExceptionCode::kIllegalFunction, locked);
  expect_rejected(write1(current, "command", 1, ModbusUnlock{}),
                  ModbusExceptionCode::kIllegalFunction, locked);
  // Expired window.
  expect_rejected(write1(current, "decimation", 5, unlocked_at(kT0), kT0 + seconds(60)),
                  ModbusExceptionCode::kIllegalFunction, locked);
  // Within the window.
  const ModbusWriteResult ok =
      write1(current, "decimation", 5, unlocked_at(kT0), kT0 + seconds(59));
  ASSERT_TRUE(ok.ok()) << ok.rejection().reason;
  EXPECT_EQ(ok.accepted().values.decimation, 5);
  EXPECT_EQ(ok.accepted().unlock, unlocked_at(kT0));  // a configuration write does not extend it
}

TEST(ModbusHoldingWriteTest, UnlockRegisterNeedsNoUnlockAndAcceptsAnyValue) {
  const ModbusHoldingValues current = changed_values();
  const ModbusWriteResult key = write1(current, "unlock", kModbusUnlockKey, ModbusUnlock{});
  ASSERT_TRUE(key.ok());
  EXPECT_TRUE(key.accepted().unlock.is_unlocked(kT0));
  EXPECT_EQ(key.accepted().values, current);
  EXPECT_EQ(key.accepted().command, ModbusCommand::kNone);
  for (const std::uint16_t v : {std::uint16_t{0}, std::uint16_t{1}, std::uint16_t{0x1234}}) {
    const ModbusWriteResult r = write1(current, "unlock", v, unlocked_at(kT0));
    ASSERT_TRUE(r.ok()) << v;
    EXPECT_FALSE(r.accepted().unlock.is_unlocked(kT0)) << v;
    EXPECT_EQ(r.accepted().values, current);
  }
}

TEST(ModbusHoldingWriteTest, KeyAndConfigurationInOneRequest) {
  const ModbusHoldingValues current;
  // unlock, command, compensation, can_mode, decimation
  const ModbusWriteResult r = write_n(current, 0, {kModbusUnlockKey, 1, 0, 1, 20}, ModbusUnlock{});
  ASSERT_TRUE(r.ok()) << r.rejection().reason;
  EXPECT_FALSE(r.accepted().values.compensation);
  EXPECT_EQ(r.accepted().values.can_mode, 1);
  EXPECT_EQ(r.accepted().values.decimation, 20);
  EXPECT_EQ(r.accepted().command, ModbusCommand::kSaveConfiguration);
  EXPECT_TRUE(r.accepted().unlock.is_unlocked(kT0));

  // A wrong key in the same request locks first, so the rest is refused, and since the write is
  // all or nothing the caller's unlock state is not changed either (it keeps its own copy).
  const ModbusUnlock unlock = unlocked_at(kT0);
  expect_rejected(write_n(current, 0, {0x0000, 0, 0}, unlock),
                  ModbusExceptionCode::kIllegalFunction,
                  "configuration writes are locked: write 0xC0DE to holding register 0 "
                  "(unlock) first");
  EXPECT_TRUE(unlock.is_unlocked(kT0));
}

TEST(ModbusHoldingWriteTest, AddressErrorsComeFirst) {
  const ModbusHoldingValues current;
  const ModbusUnlock u = unlocked_at(kT0);
  expect_rejected(write_n(current, 37, {1}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "holding register 37 does not exist (holding registers are 0 to 36)");
  expect_rejected(write_n(current, 36, {5, 0}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "holding register 37 does not exist (holding registers are 0 to 36)");
  expect_rejected(write_n(current, 65535, {1}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "holding register 65535 does not exist (holding registers are 0 to 36)");
  expect_rejected(write_n(current, 25, {0x381}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "the write 25..25 splits holding register 24 (rate_z_id), registers 24..25; "
                  "write both halves in one request");
  expect_rejected(write_n(current, 12, {0}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "the write 12..12 splits holding register 12 (rate_id), registers 12..13; "
                  "write both halves in one request");
  expect_rejected(write_n(current, 13, {0x181}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "the write 13..13 splits holding register 12 (rate_id), registers 12..13; "
                  "write both halves in one request");
  expect_rejected(write_n(current, 11, {0, 0}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "the write 11..12 splits holding register 12 (rate_id), registers 12..13; "
                  "write both halves in one request");
  expect_rejected(write_n(current, 21, {0x80}, u), ModbusExceptionCode::kIllegalDataAddress,
                  "the write 21..21 splits holding register 20 (sync_id), registers 20..21; "
                  "write both halves in one request");
  // An address error wins over the lock.
  expect_rejected(write_n(current, 37, {1}, ModbusUnlock{}),
                  ModbusExceptionCode::kIllegalDataAddress,
                  "holding register 37 does not exist (holding registers are 0 to 36)");
  // Counts.
  expect_rejected(write_n(current, 2, {}, u), ModbusExceptionCode::kIllegalDataValue,
                  "a write of 0 registers (1 to 123)");
  expect_rejected(write_n(current, 0, std::vector<std::uint16_t>(124, 0), u),
                  ModbusExceptionCode::kIllegalDataValue, "a write of 124 registers (1 to 123)");
  // Both halves together are fine.
  const ModbusWriteResult r = write_n(current, 20, {0, 0x100}, u);
  ASSERT_TRUE(r.ok()) << r.rejection().reason;
  EXPECT_EQ(r.accepted().values.sync_id, 0x100U);
}

TEST(ModbusHoldingWriteTest, EachRegisterRange) {
  const ModbusHoldingValues current;
  const ModbusUnlock u = unlocked_at(kT0);
  struct Case {
    std::string_view name;
    std::uint16_t value;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"command", 7, "holding register 1 (command): 7 is out of range [0, 6]"},
      {"node_id", 0, "holding register 32 (node_id): 0 is out of range [1, 127]"},
      {"node_id", 128, "holding register 32 (node_id): 128 is out of range [1, 127]"},
      {"start_operational", 2, "holding register 33 (start_operational): 2 is out of range [0, 1]"},
      {"bias_capture_s", 0, "holding register 36 (bias_capture_s): 0 is out of range [1, 60]"},
      {"bias_capture_s", 61, "holding register 36 (bias_capture_s): 61 is out of range [1, 60]"},
      {"reserved_26", 1, "holding register 26 (reserved_26): 1 is out of range [0, 0]"},
      {"compensation", 2, "holding register 2 (compensation): 2 is out of range [0, 1]"},
      {"can_mode", 4, "holding register 3 (can_mode): 4 is out of range [0, 3]"},
      {"decimation", 0, "holding register 4 (decimation): 0 is out of range [1, 65535]"},
      {"extended_ids", 2, "holding register 7 (extended_ids): 2 is out of range [0, 1]"},
      {"word_order", 4, "holding register 8 (word_order): 4 is out of range [0, 3]"},
      {"unit_id", 0, "holding register 9 (unit_id): 0 is out of range [1, 247]"},
      {"unit_id", 248, "holding register 9 (unit_id): 248 is out of range [1, 247]"},
      {"bias_trim_x_dps", 0x8000,
       "holding register 10 (bias_trim_x_dps): -32768 is out of range [-32767, 32767]"},
      {"bias_trim_y_dps", 0x8000,
       "holding register 11 (bias_trim_y_dps): -32768 is out of range [-32767, 32767]"},
  };
  for (const Case& c : cases) {
    expect_rejected(write1(current, c.name, c.value, u), ModbusExceptionCode::kIllegalDataValue,
                    c.reason);
  }
  // 32-bit ranges: the register's own, then the cross-field rule.
  expect_rejected(write_n(current, holding_address("error_id"), {0x2000, 0x0000}, u),
                  ModbusExceptionCode::kIllegalDataValue,
                  "holding register 18 (error_id): 0x20000000 is out of range [0x000, "
                  "0x1FFFFFFF]");
  expect_rejected(write_n(current, holding_address("sync_id"), {0, 0x800}, u),
                  ModbusExceptionCode::kIllegalDataValue,
                  "holding register 20 (sync_id): 0x800 is out of range [0x000, 0x7FF]");
  expect_rejected(write_n(current, holding_address("rate_id"), {0, 0x800}, u),
                  ModbusExceptionCode::kIllegalDataValue,
                  "holding registers: rate_id: 0x800 is out of range [0x000, 0x7FF] "
                  "(extended_ids is 0)");
  // Every value inside a range is accepted, the edges included.
  for (const auto& [name, value] : std::vector<std::pair<std::string_view, std::uint16_t>>{
           {"decimation", 1},
           {"decimation", 65535},
           {"aux_period_ms", 0},
           {"heartbeat_period_ms", 65535},
           {"unit_id", 1},
           {"unit_id", 247},
           {"bias_trim_x_dps", 32767},
           {"bias_trim_y_dps", 0x8001},
           {"word_order", 3},
           {"can_mode", 3},
           {"command", 0},
       }) {
    const ModbusWriteResult r = write1(current, name, value, u);
    EXPECT_TRUE(r.ok()) << name << " " << value << ": " << (r.ok() ? "" : r.rejection().reason);
  }
}

TEST(ModbusHoldingWriteTest, ValuesLandInTheirFields) {
  const ModbusHoldingValues current;
  const ModbusUnlock u = unlocked_at(kT0);
  auto one = [&](std::string_view name, std::uint16_t value) {
    const ModbusWriteResult r = write1(current, name, value, u);
    EXPECT_TRUE(r.ok()) << name << ": " << (r.ok() ? "" : r.rejection().reason);
    return r.ok() ? r.accepted().values : current;
  };
  EXPECT_FALSE(one("compensation", 0).compensation);
  EXPECT_EQ(one("can_mode", 3).can_mode, 3);
  EXPECT_EQ(one("decimation", 65535).decimation, 65535);
  EXPECT_EQ(one("aux_period_ms", 20).aux_period_ms, 20);
  EXPECT_EQ(one("heartbeat_period_ms", 0).heartbeat_period_ms, 0);
  EXPECT_EQ(one("word_order", 1).word_order, kBADC);
  EXPECT_EQ(one("unit_id", 17).unit_id, 17);
  EXPECT_EQ(one("bias_trim_x_dps", 0xFF85).bias_trim_x_lsb, -123);
  EXPECT_EQ(one("bias_trim_y_dps", 500).bias_trim_y_lsb, 500);
  // Turning extended ids on alone is fine (11-bit ids are valid 29-bit ids).
  EXPECT_TRUE(one("extended_ids", 1).extended_ids);
}

TEST(ModbusHoldingWriteTest, CrossFieldRules) {
  const ModbusUnlock u = unlocked_at(kT0);
  const ModbusHoldingValues current;
  const std::uint16_t rate = holding_address("rate_id");
  const std::uint16_t ext = holding_address("extended_ids");
  expect_rejected(write_n(current, rate, {0x0000, 0x0281}, u),
                  ModbusExceptionCode::kIllegalDataValue,
                  "holding registers: aux_id: 0x281 is already used by rate_id");
  expect_rejected(write_n(current, rate, {0x0000, 0x0080}, u),
                  ModbusExceptionCode::kIllegalDataValue,
                  "holding registers: rate_id: 0x080 is the SYNC id (sync_id)");
  // With 29-bit ids the SYNC id (an 11-bit frame) does not collide.
  ModbusHoldingValues ext_current = current;
  ext_current.extended_ids = true;
  const ModbusWriteResult e = write_n(ext_current, rate, {0x0000, 0x0080}, u);
  ASSERT_TRUE(e.ok()) << e.rejection().reason;
  EXPECT_EQ(e.accepted().values.rate_id, 0x080U);
  // Extended ids on and a 29-bit id in one request: the range follows the new flag.
  std::vector<std::uint16_t> block(static_cast<std::size_t>(rate - ext + 2), 0);
  auto current_block = encode_holding_registers(current, u, kT0);
  for (std::size_t i = 0; i < block.size(); ++i) block[i] = current_block[ext + i];
  block[0] = 1;  // extended_ids
  block[block.size() - 2] = 0x18FF;
  block[block.size() - 1] = 0x0001;
  const ModbusWriteResult both = write_n(current, ext, block, u);
  ASSERT_TRUE(both.ok()) << both.rejection().reason;
  EXPECT_EQ(both.accepted().values.rate_id, 0x18FF0001U);
  // Turning extended ids off while an id needs 29 bits is refused.
  ModbusHoldingValues wide = current;
  wide.extended_ids = true;
  wide.error_id = 0x18FF0003;
  expect_rejected(write1(wide, "extended_ids", 0, u), ModbusExceptionCode::kIllegalDataValue,
                  "holding registers: error_id: 0x18FF0003 is out of range [0x000, 0x7FF] "
                  "(extended_ids is 0)");
}

TEST(ModbusHoldingWriteTest, AllOrNothing) {
  const ModbusHoldingValues current;
  const ModbusUnlock u = unlocked_at(kT0);
  // decimation 20 is fine, unit_id 0 is not: nothing is taken, the command neither.
  // command, compensation, can_mode, decimation, aux, heartbeat, extended, word_order, unit_id
  const ModbusWriteResult r = write_n(current, 1, {3, 0, 1, 20, 100, 1000, 0, 0, 0}, u);
  expect_rejected(r, ModbusExceptionCode::kIllegalDataValue,
                  "holding register 9 (unit_id): 0 is out of range [1, 247]");
  const ModbusWriteResult ok = write_n(current, 1, {3, 0, 1, 20, 100, 1000, 0, 0, 5}, u);
  ASSERT_TRUE(ok.ok()) << ok.rejection().reason;
  EXPECT_EQ(ok.accepted().command, ModbusCommand::kResetCounters);
  EXPECT_EQ(ok.accepted().values.decimation, 20);
  EXPECT_EQ(ok.accepted().values.unit_id, 5);
}

TEST(ModbusHoldingWriteTest, Commands) {
  const ModbusHoldingValues current = changed_values();
  const ModbusUnlock u = unlocked_at(kT0);
  for (const auto& [value, command] : std::vector<std::pair<std::uint16_t, ModbusCommand>>{
           {0, ModbusCommand::kNone},
           {1, ModbusCommand::kSaveConfiguration},
           {2, ModbusCommand::kReloadModel},
           {3, ModbusCommand::kResetCounters},
           {6, ModbusCommand::kRestartNode},
       }) {
    const ModbusWriteResult r = write1(current, "command", value, u);
    ASSERT_TRUE(r.ok()) << r.rejection().reason;
    EXPECT_EQ(r.accepted().command, command);
    EXPECT_EQ(r.accepted().values, current);
  }
  EXPECT_EQ(to_string(ModbusCommand::kSaveConfiguration), "save_configuration");
  EXPECT_EQ(to_string(ModbusCommand::kReloadModel), "reload_model");
  EXPECT_EQ(to_string(ModbusCommand::kResetCounters), "reset_counters");
  EXPECT_EQ(to_string(ModbusCommand::kRestartNode), "restart_node");
  EXPECT_EQ(to_string(ModbusCommand::kNone), "none");
}

// 32-bit values of a request are read in the order in force; a new order applies afterwards.
TEST(ModbusHoldingWriteTest, WordOrderOfARequestIsTheCurrentOne) {
  ModbusHoldingValues current;
  current.word_order = kCDAB;
  const ModbusUnlock u = unlocked_at(kT0);
  const ModbusWriteResult r = write_n(current, holding_address("rate_id"), {0x0200, 0x0000}, u);
  ASSERT_TRUE(r.ok()) << r.rejection().reason;
  EXPECT_EQ(r.accepted().values.rate_id, 0x200U);  // CDAB: {low, high}

  // word_order (8) .. rate_id (12, 13): the id is decoded in CDAB although the request sets
  // ABCD.
  const ModbusWriteResult s =
      write_n(current, 8, {0, 1, 0, 0, 0x0300, 0x0000}, u);  // order, unit, trims, rate_id
  ASSERT_TRUE(s.ok()) << s.rejection().reason;
  EXPECT_EQ(s.accepted().values.word_order, kABCD);
  EXPECT_EQ(s.accepted().values.rate_id, 0x300U);
}

TEST(ModbusHoldingValuesTest, ValidationMessages) {
  EXPECT_EQ(validate_holding_values(ModbusHoldingValues{}), std::nullopt);
  EXPECT_EQ(validate_holding_values(changed_values()), std::nullopt);
  ModbusHoldingValues v;
  v.can_mode = 4;
  EXPECT_EQ(validate_holding_values(v), "can_mode: 4 is out of range [0, 3]");
  v = {};
  v.decimation = 0;
  EXPECT_EQ(validate_holding_values(v), "decimation: 0 is out of range [1, 65535]");
  v = {};
  v.unit_id = 0;
  EXPECT_EQ(validate_holding_values(v), "unit_id: 0 is out of range [1, 247]");
  v = {};
  v.bias_trim_y_lsb = -32768;
  EXPECT_EQ(validate_holding_values(v), "bias_trim_y_dps: -32768 is out of range [-32767, 32767]");
  v = {};
  v.heartbeat_id = v.rate_id;
  EXPECT_EQ(validate_holding_values(v), "heartbeat_id: 0x181 is already used by rate_id");
  v = {};
  v.sync_id = 0x081;
  EXPECT_EQ(validate_holding_values(v), "error_id: 0x081 is the SYNC id (sync_id)");
  v = {};
  v.sync_id = 0x800;
  EXPECT_EQ(validate_holding_values(v), "sync_id: 0x800 is out of range [0x000, 0x7FF]");
  v = {};
  v.extended_ids = true;
  v.aux_id = 0x20000000;
  EXPECT_EQ(validate_holding_values(v), "aux_id: 0x20000000 is out of range [0x000, 0x1FFFFFFF]");
}

// ---- reads ----------------------------------------------------------------------------------

TEST(ModbusReadTest, Ranges) {
  using T = ModbusTable;
  EXPECT_EQ(validate_read(T::kInputRegisters, 0, 88), std::nullopt);
  EXPECT_EQ(validate_read(T::kInputRegisters, 87, 1), std::nullopt);
  EXPECT_EQ(validate_read(T::kInputRegisters, 11, 1), std::nullopt);  // half a float: allowed
  EXPECT_EQ(validate_read(T::kHoldingRegisters, 0, 37), std::nullopt);
  EXPECT_EQ(validate_read(T::kHoldingRegisters, 36, 1), std::nullopt);

  auto rejected = [](std::optional<ModbusRejection> r) {
    EXPECT_TRUE(r.has_value());
    return r.value_or(ModbusRejection{});
  };
  ModbusRejection r = rejected(validate_read(T::kInputRegisters, 88, 1));
  EXPECT_EQ(r.code, ModbusExceptionCode::kIllegalDataAddress);
  EXPECT_EQ(r.reason, "input register 88 does not exist (input registers are 0 to 87)");
  r = rejected(validate_read(T::kInputRegisters, 83, 10));
  EXPECT_EQ(r.code, ModbusExceptionCode::kIllegalDataAddress);
  EXPECT_EQ(r.reason, "input register 88 does not exist (input registers are 0 to 87)");
  r = rejected(validate_read(T::kHoldingRegisters, 65535, 125));
  EXPECT_EQ(r.code, ModbusExceptionCode::kIllegalDataAddress);
  EXPECT_EQ(r.reason, "holding register 65535 does not exist (holding registers are 0 to 36)");
  r = rejected(validate_read(T::kHoldingRegisters, 0, 38));
  EXPECT_EQ(r.code, ModbusExceptionCode::kIllegalDataAddress);
  r = rejected(validate_read(T::kInputRegisters, 0, 0));
  EXPECT_EQ(r.code, ModbusExceptionCode::kIllegalDataValue);
  EXPECT_EQ(r.reason, "a read of 0 registers (1 to 125)");
  r = rejected(validate_read(T::kInputRegisters, 0, 126));
  EXPECT_EQ(r.code, ModbusExceptionCode::kIllegalDataValue);
  EXPECT_EQ(r.reason, "a read of 126 registers (1 to 125)");
}

// ---- documentation --------------------------------------------------------------------------

TEST(ModbusMarkdownTest, DeterministicWithOneRowPerRegister) {
  const std::string md = generate_register_map_markdown();
  EXPECT_EQ(md, generate_register_map_markdown());
  ASSERT_FALSE(md.empty());
  EXPECT_EQ(md.back(), '\n');
  EXPECT_THAT(md, HasSubstr("\n### Input registers (function 04)\n\n"
                            "| Address | Count | Name | Type | Scale | Unit | Description |\n"
                            "|---:|---:|---|---|---:|---|---|\n"
                            "| 0 | 1 | `map_version` | uint16 |  |  | Version of this register "
                            "map (3); it changes whenever an address or a meaning does |\n"));
  EXPECT_THAT(md, HasSubstr("\n| 6 | 1 | `rate_x_dps_i16` | int16 | 0.01 | deg/s | Published "
                            "(corrected) rate about X, saturated at +-327.67 deg/s |\n"));
  EXPECT_THAT(md, HasSubstr("\n| 10 | 2 | `rate_x_dps` | float32 |  | deg/s |"));
  EXPECT_THAT(md, HasSubstr("\n| 40 | 16 | `model_identity` | string |  |  |"));
  EXPECT_THAT(md, HasSubstr("\n### Holding registers (functions 03, 06, 16)\n\n"
                            "| Address | Count | Name | Type | Range | Scale | Unit | "
                            "Description |\n|---:|---:|---|---|---|---:|---|---|\n"
                            "| 0 | 1 | `unlock` | uint16 | [0, 65535] |  |  | Write 0xC0DE"));
  EXPECT_THAT(md, HasSubstr("\n| 10 | 1 | `bias_trim_x_dps` | int16 | [-32767, 32767] | 0.0001 | "
                            "deg/s |"));
  EXPECT_THAT(md, HasSubstr("\n| 12 | 2 | `rate_id` | uint32 | [0x000, 0x1FFFFFFF] |  |  | CAN "
                            "id of the rate frame"));
  EXPECT_THAT(md, HasSubstr("\n| 20 | 2 | `sync_id` | uint32 | [0x000, 0x7FF] |  |  |"));
  EXPECT_THAT(md, HasSubstr("\n### Writing holding registers\n"));
  EXPECT_THAT(md, HasSubstr("0x01 ILLEGAL FUNCTION when configuration writes are locked"));

  // Every register has its row, and each row has as many cells as its header.
  std::istringstream in(md);
  std::string line;
  int rows = 0;
  std::size_t cells = 0;
  while (std::getline(in, line)) {
    if (line.rfind("| Address", 0) == 0) {
      cells = static_cast<std::size_t>(std::count(line.begin(), line.end(), '|'));
    } else if (line.rfind("| ", 0) == 0) {
      ++rows;
      EXPECT_EQ(static_cast<std::size_t>(std::count(line.begin(), line.end(), '|')), cells) << line;
    }
  }
  EXPECT_EQ(rows,
            static_cast<int>(modbus_input_registers().size() + modbus_holding_registers().size()));
  for (const ModbusTable t : {ModbusTable::kInputRegisters, ModbusTable::kHoldingRegisters}) {
    for (const ModbusRegister& r : modbus_registers(t)) {
      EXPECT_THAT(md, HasSubstr(" | `" + std::string(r.name) + "` | ")) << r.name;
    }
  }
  for (const char c : md) EXPECT_TRUE(c == '\n' || (c >= 0x20 && c <= 0x7E)) << int(c);
}

}  // namespace
}  // namespace gyrogate::protocol
