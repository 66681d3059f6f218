// The Modbus face's settings: holding values <-> Settings (every field, the bias trim's
// steps, the same rules on both sides, a write carried through to the TOML file), and the IPv4
// parsing and allow-list check of config/ipv4_network.hpp.
#include "config/modbus_settings.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/modbus_register_map.hpp"

namespace gyrogate::config {
namespace {

using protocol::ModbusHoldingValues;
using protocol::ModbusTable;
using protocol::ModbusUnlock;
using protocol::ModbusWordOrder;
using ::testing::HasSubstr;

const ModbusUnlock::Clock::time_point kT0 =
    ModbusUnlock::Clock::time_point{} + std::chrono::hours(5);

Settings changed_settings() {
  Settings s;
  s.model.compensation = false;
  s.model.bias_trim_x_dps = -0.0123;
  s.model.bias_trim_y_dps = 3.2767;
  s.can.mode = CanTxMode::kSync;
  s.can.decimation = 65535;
  s.can.aux_period_ms = 0;
  s.can.heartbeat_period_ms = 250;
  s.can.extended_ids = true;
  s.can.rate_id = 0x18FF0001;
  s.can.aux_id = 0x18FF0002;
  s.can.heartbeat_id = 0x1FFFFFFF;
  s.can.error_id = 0x100;  // 29-bit ids may equal the SYNC id
  s.can.sync_id = 0x100;
  s.modbus.word_order = ModbusWordOrder::kDCBA;
  s.modbus.unit_id = 247;
  return s;
}

TEST(ModbusSettingsTest, DefaultsMatch) {
  EXPECT_EQ(holding_values_from_settings(Settings{}), ModbusHoldingValues{});
  EXPECT_EQ(settings_with_holding(Settings{}, ModbusHoldingValues{}).value(), Settings{});
}

TEST(ModbusSettingsTest, EveryFieldBothWays) {
  const Settings s = changed_settings();
  ASSERT_TRUE(validate_settings(s).ok()) << validate_settings(s).error().message();
  const ModbusHoldingValues v = holding_values_from_settings(s);
  EXPECT_FALSE(v.compensation);
  EXPECT_EQ(v.can_mode, 3);
  EXPECT_EQ(v.decimation, 65535);
  EXPECT_EQ(v.aux_period_ms, 0);
  EXPECT_EQ(v.heartbeat_period_ms, 250);
  EXPECT_TRUE(v.extended_ids);
  EXPECT_EQ(v.word_order, ModbusWordOrder::kDCBA);
  EXPECT_EQ(v.unit_id, 247);
  EXPECT_EQ(v.bias_trim_x_lsb, -123);
  EXPECT_EQ(v.bias_trim_y_lsb, 32767);
  EXPECT_EQ(v.rate_id, 0x18FF0001U);
  EXPECT_EQ(v.aux_id, 0x18FF0002U);
  EXPECT_EQ(v.heartbeat_id, 0x1FFFFFFFU);
  EXPECT_EQ(v.error_id, 0x100U);
  EXPECT_EQ(v.sync_id, 0x100U);
  EXPECT_EQ(protocol::validate_holding_values(v), std::nullopt);

  const Expected<Settings> back = settings_with_holding(Settings{}, v);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back.value(), s);  // every setting with a register, and nothing else, changed
  // Settings without a register are kept.
  Settings other = s;
  other.serial.baud = 460800;
  other.can.interface = "vcan1";
  other.modbus.tcp_port = 5020;
  other.modbus.allow = {"10.0.0.0/8"};
  other.record.path = "/tmp/r.csv";
  EXPECT_EQ(settings_with_holding(other, ModbusHoldingValues{}).value().serial.baud, 460800U);
  const Settings kept = settings_with_holding(other, v).value();
  EXPECT_EQ(kept, other);

  for (std::size_t i = 0; i < 4; ++i) {
    ModbusHoldingValues m;
    m.can_mode = static_cast<std::uint8_t>(i);
    const Settings t = settings_with_holding(Settings{}, m).value();
    EXPECT_EQ(holding_values_from_settings(t).can_mode, i);
    EXPECT_EQ(static_cast<std::size_t>(t.can.mode), i);
  }
}

// Holding register 32: the ids at the previous node's defaults follow the node id (rate_z too),
// an id set elsewhere, or written by the same request, keeps its value.
TEST(ModbusSettingsTest, NodeIdMovesTheIdsAtTheirDefaults) {
  Settings before;
  before.can.aux_id = 0x300;  // not a default
  ModbusHoldingValues v = holding_values_from_settings(before);
  v.node_id = 5;
  v.diagnostic_id = 0x490;  // written with the node id
  const Expected<Settings> moved = settings_with_holding(before, v);
  ASSERT_TRUE(moved.ok()) << moved.error().message();
  const CanSettings& c = moved.value().can;
  EXPECT_EQ(c.node_id, 5);
  EXPECT_EQ(c.rate_id, 0x185U);
  EXPECT_EQ(c.rate_z_id, 0x385U);
  EXPECT_EQ(c.heartbeat_id, 0x705U);
  EXPECT_EQ(c.error_id, 0x085U);
  EXPECT_EQ(c.aux_id, 0x300U);
  EXPECT_EQ(c.diagnostic_id, 0x490U);
  EXPECT_EQ(holding_values_from_settings(moved.value()).rate_z_id, 0x385U);
}

TEST(ModbusSettingsTest, BiasTrimStepsOfOneTenThousandth) {
  // Every register value comes back from the setting it gives.
  for (int lsb = -32767; lsb <= 32767; ++lsb) {
    ModbusHoldingValues v;
    v.bias_trim_x_lsb = static_cast<std::int16_t>(lsb);
    const Expected<Settings> s = settings_with_holding(Settings{}, v);
    ASSERT_TRUE(s.ok()) << lsb << ": " << s.error().message();
    ASSERT_EQ(holding_values_from_settings(s.value()).bias_trim_x_lsb, lsb);
  }
  // The setting is register / 10000, so the TOML file shows the decimal as a user writes it,
  // without exponent (toml++ alone writes 17 significant digits: -0.00050000000000000001), and
  // reads back exactly.
  ModbusHoldingValues v;
  v.bias_trim_x_lsb = 123;
  v.bias_trim_y_lsb = -5;
  const Settings s = settings_with_holding(Settings{}, v).value();
  EXPECT_EQ(s.model.bias_trim_x_dps, 0.0123);
  EXPECT_EQ(s.model.bias_trim_y_dps, -0.0005);
  const std::string text = to_toml(s);
  EXPECT_THAT(text, HasSubstr("\nbias_trim_x_dps = 0.0123\n"));
  EXPECT_THAT(text, HasSubstr("\nbias_trim_y_dps = -0.0005\n"));
  EXPECT_EQ(text.find("e-"), std::string::npos) << text;
  const Expected<Settings> back = load_settings(text, "saved.toml");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back.value().model, s.model);
  // A setting between steps rounds to the nearest step.
  Settings t;
  t.model.bias_trim_x_dps = 0.000149;
  t.model.bias_trim_y_dps = -0.000151;
  EXPECT_EQ(holding_values_from_settings(t).bias_trim_x_lsb, 1);
  EXPECT_EQ(holding_values_from_settings(t).bias_trim_y_lsb, -2);
  t.model.bias_trim_x_dps = kBiasTrimMaxDps;
  t.model.bias_trim_y_dps = -kBiasTrimMaxDps;
  EXPECT_EQ(holding_values_from_settings(t).bias_trim_x_lsb, 32767);
  EXPECT_EQ(holding_values_from_settings(t).bias_trim_y_lsb, -32767);
}

// The register table's ranges are the settings' ranges.
TEST(ModbusSettingsTest, RegisterRangesAreTheSettingsRanges) {
  auto reg = [](std::string_view name) {
    const protocol::ModbusRegister* r =
        protocol::find_modbus_register(ModbusTable::kHoldingRegisters, name);
    EXPECT_NE(r, nullptr) << name;
    return r == nullptr ? protocol::ModbusRegister{} : *r;
  };
  auto expect_range = [&](std::string_view name, const IntRange& range) {
    const protocol::ModbusRegister r = reg(name);
    EXPECT_EQ(r.min, range.min) << name;
    EXPECT_EQ(r.max, range.max) << name;
  };
  expect_range("decimation", kDecimationRange);
  expect_range("aux_period_ms", kPeriodMsRange);
  expect_range("heartbeat_period_ms", kPeriodMsRange);
  expect_range("unit_id", kUnitIdRange);
  expect_range("sync_id", kStandardIdRange);
  for (const std::string_view id : {"rate_id", "aux_id", "heartbeat_id", "error_id"}) {
    expect_range(id, kExtendedIdRange);  // the 11-bit limit is the cross-field rule
  }
  const protocol::ModbusRegister trim = reg("bias_trim_x_dps");
  EXPECT_EQ(trim.max / protocol::kModbusBiasTrimLsbPerDps, kBiasTrimMaxDps);
  EXPECT_EQ(trim.min / protocol::kModbusBiasTrimLsbPerDps, -kBiasTrimMaxDps);
  EXPECT_EQ(trim.scale, protocol::kModbusBiasTrimDpsPerLsb);
  expect_range("can_mode", IntRange{0, 3});
  expect_range("word_order", IntRange{0, 3});
}

// protocol::validate_holding_values() and validate_settings() agree on every case.
TEST(ModbusSettingsTest, SameRulesOnBothSides) {
  std::vector<std::pair<std::string, ModbusHoldingValues>> cases;
  auto add = [&](std::string name, auto change) {
    ModbusHoldingValues v;
    change(v);
    cases.emplace_back(std::move(name), v);
  };
  add("defaults", [](ModbusHoldingValues&) {});
  add("11-bit id too big", [](ModbusHoldingValues& v) { v.aux_id = 0x800; });
  add("29-bit id", [](ModbusHoldingValues& v) {
    v.extended_ids = true;
    v.aux_id = 0x1FFFFFFF;
  });
  add("29-bit id too big", [](ModbusHoldingValues& v) {
    v.extended_ids = true;
    v.aux_id = 0x20000000;
  });
  add("duplicate", [](ModbusHoldingValues& v) { v.error_id = v.heartbeat_id; });
  add("duplicate 29-bit", [](ModbusHoldingValues& v) {
    v.extended_ids = true;
    v.error_id = v.rate_id;
  });
  add("id is sync", [](ModbusHoldingValues& v) { v.sync_id = v.aux_id; });
  add("29-bit id is sync", [](ModbusHoldingValues& v) {
    v.extended_ids = true;
    v.sync_id = v.aux_id;
  });
  add("sync too big", [](ModbusHoldingValues& v) { v.sync_id = 0x800; });
  add("decimation 0", [](ModbusHoldingValues& v) { v.decimation = 0; });
  add("unit 0", [](ModbusHoldingValues& v) { v.unit_id = 0; });
  add("unit 248", [](ModbusHoldingValues& v) { v.unit_id = 248; });
  add("trim -32768", [](ModbusHoldingValues& v) { v.bias_trim_y_lsb = -32768; });
  add("trim 32767", [](ModbusHoldingValues& v) { v.bias_trim_y_lsb = 32767; });
  add("id 0", [](ModbusHoldingValues& v) { v.rate_id = 0; });
  for (const auto& [name, v] : cases) {
    const bool holding_ok = !protocol::validate_holding_values(v).has_value();
    const Expected<Settings> s = settings_with_holding(Settings{}, v);
    EXPECT_EQ(holding_ok, s.ok()) << name << ": "
                                  << (s.ok() ? protocol::validate_holding_values(v).value()
                                             : s.error().message());
  }
  ModbusHoldingValues v;
  v.aux_id = v.rate_id;
  EXPECT_EQ(settings_with_holding(Settings{}, v).error().message(),
            "can.aux_id: 0x181 is already used by can.rate_id");
  v = {};
  v.can_mode = 4;
  EXPECT_EQ(settings_with_holding(Settings{}, v).error().message(),
            "can.mode: 4 is out of range [0, 3]");
}

std::string example_text() {
  std::ifstream in(GYROGATE_SOURCE_DIR "/config/gyrogate.toml", std::ios::binary);
  EXPECT_TRUE(in.good());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What the daemon does with a Modbus write: settings -> registers -> validated write ->
// settings -> the saved file, and the file loads as the new settings.
TEST(ModbusSettingsTest, WriteCarriedThroughToTheFile) {
  const Expected<Settings> loaded = load_settings(example_text(), "gyrogate.toml");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  Settings running = loaded.value();
  running.modbus.word_order = ModbusWordOrder::kCDAB;
  const ModbusHoldingValues current = holding_values_from_settings(running);

  // One request: unlock, save, ..., rate_id = 0x190 (CDAB: low word first).
  std::array<std::uint16_t, protocol::kModbusHoldingRegisterCount> block =
      protocol::encode_holding_registers(current, ModbusUnlock{}, kT0);
  block[protocol::kModbusHoldingUnlock] = protocol::kModbusUnlockKey;
  block[protocol::kModbusHoldingCommand] = 1;
  const auto at = [](std::string_view name) {
    return protocol::find_modbus_register(ModbusTable::kHoldingRegisters, name)->address;
  };
  block[at("decimation")] = 25;
  block[at("can_mode")] = 1;
  block[at("bias_trim_y_dps")] = static_cast<std::uint16_t>(-42);
  block[at("rate_id")] = 0x0190;
  block[at("rate_id") + 1] = 0x0000;
  const protocol::ModbusWriteResult r =
      protocol::validate_holding_write(current, 0, block, ModbusUnlock{}, kT0);
  ASSERT_TRUE(r.ok()) << r.rejection().reason;
  EXPECT_EQ(r.accepted().command, protocol::ModbusCommand::kSaveConfiguration);

  const Expected<Settings> next = settings_with_holding(running, r.accepted().values);
  ASSERT_TRUE(next.ok()) << next.error().message();
  EXPECT_EQ(next.value().can.decimation, 25U);
  EXPECT_EQ(next.value().can.mode, CanTxMode::kDecimated);
  EXPECT_EQ(next.value().can.rate_id, 0x190U);
  EXPECT_EQ(next.value().model.bias_trim_y_dps, -0.0042);
  const Expected<Settings> saved = load_settings(to_toml(next.value()), "saved.toml");
  ASSERT_TRUE(saved.ok()) << saved.error().message();
  EXPECT_EQ(saved.value(), next.value());
}

// ---- IPv4 -----------------------------------------------------------------------------------

TEST(Ipv4NetworkTest, Addresses) {
  EXPECT_EQ(parse_ipv4_address("127.0.0.1"), 0x7F000001U);
  EXPECT_EQ(parse_ipv4_address("0.0.0.0"), 0U);
  EXPECT_EQ(parse_ipv4_address("255.255.255.255"), 0xFFFFFFFFU);
  EXPECT_EQ(parse_ipv4_address("10.1.20.200"), 0x0A0114C8U);
  for (const char* bad :
       {"",           "1",          "1.2.3",     "1.2.3.4.5", "1.2.3.4.", ".1.2.3",
        "1..2.3",     "256.0.0.1",  "1.2.3.256", "01.2.3.4",  "1.2.3.04", "1.2.3.00",
        " 1.2.3.4",   "1.2.3.4 ",   "1.2.3.-4",  "1.2.3.+4",  "a.b.c.d",  "0x7f.0.0.1",
        "1.2.3.4/32", "1000.2.3.4", "localhost"}) {
    EXPECT_EQ(parse_ipv4_address(bad), std::nullopt) << bad;
  }
  EXPECT_EQ(ipv4_to_string(0x0A0114C8U), "10.1.20.200");
  EXPECT_EQ(ipv4_to_string(0U), "0.0.0.0");
}

TEST(Ipv4NetworkTest, Networks) {
  EXPECT_EQ(parse_ipv4_network("192.168.1.20").value(), (Ipv4Network{0xC0A80114U, 32}));
  EXPECT_EQ(parse_ipv4_network("192.168.1.0/24").value(), (Ipv4Network{0xC0A80100U, 24}));
  EXPECT_EQ(parse_ipv4_network("0.0.0.0/0").value(), (Ipv4Network{0U, 0}));
  EXPECT_EQ(parse_ipv4_network("10.0.0.1/32").value(), (Ipv4Network{0x0A000001U, 32}));
  EXPECT_EQ(to_string(parse_ipv4_network("10.0.0.0/8").value()), "10.0.0.0/8");
  EXPECT_EQ(to_string(parse_ipv4_network("10.0.0.7").value()), "10.0.0.7/32");
  for (const char* bad : {"10.0.0.0/", "10.0.0.0/33", "10.0.0.0/08", "10.0.0.0/-1", "10.0.0.0/8/8",
                          "10.0.0/8", "/8", "10.0.0.0 /8", "10.0.0.0/ 8"}) {
    const Expected<Ipv4Network> n = parse_ipv4_network(bad);
    ASSERT_FALSE(n.ok()) << bad;
    EXPECT_EQ(n.error().where, "");
    EXPECT_EQ(n.error().what, "'" + std::string(bad) +
                                  "' is not an IPv4 address or network (a.b.c.d or a.b.c.d/n: "
                                  "numbers 0 to 255 without leading zeros, n 0 to 32)");
  }
  EXPECT_EQ(parse_ipv4_network("10.0.0.1/8").error().what,
            "'10.0.0.1/8' has host bits set (the network is 10.0.0.0/8)");
  EXPECT_EQ(parse_ipv4_network("1.2.3.4/0").error().what,
            "'1.2.3.4/0' has host bits set (the network is 0.0.0.0/0)");
}

TEST(Ipv4NetworkTest, AllowList) {
  const Ipv4Network lan = parse_ipv4_network("192.168.1.0/24").value();
  const Ipv4Network host = parse_ipv4_network("10.0.0.5").value();
  const Ipv4Network all = parse_ipv4_network("0.0.0.0/0").value();
  EXPECT_TRUE(lan.contains(0xC0A80100U));
  EXPECT_TRUE(lan.contains(0xC0A801FFU));
  EXPECT_FALSE(lan.contains(0xC0A80200U));
  EXPECT_FALSE(lan.contains(0xC0A800FFU));
  EXPECT_TRUE(host.contains(0x0A000005U));
  EXPECT_FALSE(host.contains(0x0A000004U));
  EXPECT_TRUE(all.contains(0xFFFFFFFFU));
  EXPECT_TRUE(all.contains(0U));

  const std::vector<Ipv4Network> list = {lan, host};
  EXPECT_TRUE(ipv4_allowed(list, 0xC0A8010AU));
  EXPECT_TRUE(ipv4_allowed(list, 0x0A000005U));
  EXPECT_FALSE(ipv4_allowed(list, 0x0A000006U));
  EXPECT_FALSE(ipv4_allowed(list, 0x7F000001U));  // not even loopback unless listed
  EXPECT_TRUE(ipv4_allowed({}, 0x7F000001U));     // no list: every client

  ModbusSettings m;
  m.allow = {"192.168.1.0/24", "10.0.0.5"};
  EXPECT_EQ(modbus_allow_list(m).value(), list);
  m.allow = {"10.0.0.5", "192.168.1.1/24"};
  const Expected<std::vector<Ipv4Network>> bad = modbus_allow_list(m);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(),
            "modbus.allow[1]: '192.168.1.1/24' has host bits set (the network is "
            "192.168.1.0/24)");
  EXPECT_TRUE(modbus_allow_list(ModbusSettings{}).value().empty());
}

}  // namespace
}  // namespace gyrogate::config
