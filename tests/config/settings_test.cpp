// Settings: defaults, the annotated example file, every validation message, unknown keys, a
// declarative frame layout equal to the STIM300 preset, and the TOML round trip.
#include "config/settings.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "base/hex_text.hpp"
#include "config/canopen_objects.hpp"
#include "config/identity.hpp"
#include "protocol/frame_decoder.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::config {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string example_text() { return read_file(GYROGATE_SOURCE_DIR "/config/gyrogate.toml"); }

// The message of the error load_settings() gives for `text`, or "loaded" when it loads.
std::string load_error(const std::string& text) {
  const Expected<Settings> r = load_settings(text, "t.toml");
  return r.ok() ? std::string("loaded") : r.error().message();
}

Settings load_ok(const std::string& text) {
  Expected<Settings> r = load_settings(text, "t.toml");
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message()) << "\n" << text;
  return r.ok() ? std::move(r).value() : Settings{};
}

TEST(SettingsTest, DefaultsAreTheDocumentedOnes) {
  const Settings s;
  EXPECT_EQ(s.serial.device, "/dev/ttyUSB0");
  EXPECT_EQ(s.serial.baud, 921600U);
  EXPECT_EQ(s.serial.parity, Parity::kNone);
  EXPECT_EQ(s.serial.stop_bits, 1);
  EXPECT_EQ(s.serial.data_bits, 8);
  EXPECT_EQ(s.frame.preset, "stim300_rate");
  EXPECT_FALSE(s.frame.layout.has_value());
  EXPECT_EQ(s.model.path, "");
  EXPECT_TRUE(s.model.compensation);
  EXPECT_EQ(s.model.bias_trim_x_dps, 0.0);
  EXPECT_EQ(s.model.bias_trim_y_dps, 0.0);
  EXPECT_EQ(s.can.interface, "can0");
  EXPECT_EQ(s.can.node_id, 1);
  EXPECT_EQ(s.can.rate_id, 0x181U);
  EXPECT_EQ(s.can.aux_id, 0x281U);
  EXPECT_EQ(s.can.heartbeat_id, 0x701U);
  EXPECT_EQ(s.can.error_id, 0x081U);
  EXPECT_FALSE(s.can.extended_ids);
  EXPECT_EQ(s.can.sync_id, 0x080U);
  EXPECT_EQ(s.can.mode, CanTxMode::kEverySample);
  EXPECT_EQ(s.can.decimation, 10U);
  EXPECT_EQ(s.can.aux_period_ms, 100U);
  EXPECT_EQ(s.can.heartbeat_period_ms, 1000U);
  EXPECT_FALSE(s.can.fd);
  EXPECT_TRUE(s.modbus.tcp_enabled);
  EXPECT_EQ(s.modbus.tcp_bind, "127.0.0.1");
  EXPECT_EQ(s.modbus.tcp_port, 1502);
  EXPECT_EQ(s.modbus.max_clients, 16);
  EXPECT_TRUE(s.modbus.allow.empty());
  EXPECT_EQ(s.modbus.rtu.device, "");
  EXPECT_EQ(s.modbus.rtu.baud, 19200U);
  EXPECT_EQ(s.modbus.rtu.parity, Parity::kEven);
  EXPECT_EQ(s.modbus.rtu.stop_bits, 1);
  EXPECT_EQ(s.modbus.unit_id, 1);
  EXPECT_EQ(s.modbus.word_order, protocol::ModbusWordOrder::kABCD);
  EXPECT_EQ(s.record.path, "");
  EXPECT_EQ(s.log.level, LogLevel::kInfo);
  EXPECT_TRUE(validate_settings(s).ok());
  EXPECT_TRUE(resolved_frame_layout(s.frame) == protocol::stim300_rate_layout());
}

TEST(SettingsTest, EmptyFileAndEmptyTablesGiveTheDefaults) {
  EXPECT_EQ(load_ok(""), Settings{});
  EXPECT_EQ(load_ok("# nothing\n[serial]\n[frame]\n[model]\n[can]\n[modbus]\n[record]\n[log]\n"),
            Settings{});
}

TEST(SettingsTest, MissingKeysTakeDefaults) {
  Settings expected;
  expected.serial.baud = 460800;
  expected.can.mode = CanTxMode::kSync;
  EXPECT_EQ(load_ok("[serial]\nbaud = 460800\n[can]\nmode = \"sync\"\n"), expected);
}

TEST(SettingsTest, ExampleFileLoadsAsTheDefaults) {
  const Expected<Settings> r = load_settings(example_text(), "config/gyrogate.toml");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r.value(), Settings{});
}

// The example documents every key: each key of to_toml()'s output appears in it, uncommented,
// except the six CAN ids, which it leaves out (commented) so that they follow can.node_id.
TEST(SettingsTest, ExampleFileListsEveryKey) {
  const std::string example = example_text();
  std::istringstream written(to_toml(Settings{}));
  std::string line;
  int keys = 0;
  const std::vector<std::string> node_ids = {"rate_id",      "rate_z_id", "aux_id",
                                             "heartbeat_id", "error_id",  "diagnostic_id"};
  while (std::getline(written, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::string head = line[0] == '[' ? line : line.substr(0, line.find(" = ") + 3);
    const bool left_out = std::find(node_ids.begin(), node_ids.end(),
                                    line.substr(0, line.find(" = "))) != node_ids.end();
    EXPECT_THAT(example, HasSubstr(left_out ? "\n# " + head : "\n" + head)) << head;
    if (left_out) {
      EXPECT_THAT(example, Not(HasSubstr("\n" + head))) << head;
    }
    ++keys;
  }
  // tables + serial, frame, model, can, modbus, record, log, identity
  EXPECT_EQ(keys, 8 + 5 + 1 + 7 + 23 + 11 + 2 + 1 + 10);
}

// The commented-out [frame.layout] block of the example, uncommented in place of the preset,
// is the STIM300 preset.
TEST(SettingsTest, ExampleLayoutBlockIsTheStim300Preset) {
  std::istringstream in(example_text());
  std::string out;
  std::string line;
  bool in_block = false;
  while (std::getline(in, line)) {
    if (line == "preset = \"stim300_rate\"") continue;
    if (line == "# [frame.layout]") in_block = true;
    if (in_block && (line.empty() || line[0] != '#')) in_block = false;
    if (in_block) line = line.size() >= 2 && line[1] == ' ' ? line.substr(2) : line.substr(1);
    out += line + "\n";
  }
  const Settings s = load_ok(out);
  ASSERT_TRUE(s.frame.layout.has_value());
  EXPECT_EQ(s.frame.preset, "");
  EXPECT_TRUE(*s.frame.layout == protocol::stim300_rate_layout());
}

constexpr const char* kStim300Toml = R"(
[frame.layout]
name = "stim300_rate"
sync = [0x90]
length = 18
optional_suffix = [0x0D, 0x0A]

[frame.layout.checksum]
kind = "crc32_mpeg2"
begin = 0
end = 14
position = 14
order = "big"
pad_to_multiple = 4

[[frame.layout.fields]]
name = "rate_x"
role = "rate_x"
offset = 1
type = "int24"
scale = 6.103515625e-05

[[frame.layout.fields]]
name = "rate_y"
role = "rate_y"
offset = 4
type = "int24"
scale = 6.103515625e-05

[[frame.layout.fields]]
name = "rate_z"
role = "rate_z"
offset = 7
type = "int24"
scale = 6.103515625e-05

[[frame.layout.fields]]
name = "gyro_status"
role = "status"
offset = 10
type = "uint8"

[[frame.layout.fields]]
name = "counter"
role = "counter"
offset = 11
type = "uint8"
counter_modulus = 256

[[frame.layout.fields]]
name = "latency"
role = "latency"
offset = 12
type = "uint16"
order = "big"
)";

// Every preset, written as a declarative layout and read back, is the same layout: the STIM300
// datagrams with several status fields and several temperature fields too.
TEST(SettingsTest, EveryPresetSurvivesTheTomlRoundTripAsALayout) {
  for (const std::string_view name : protocol::frame_preset_names()) {
    SCOPED_TRACE(std::string(name));
    Settings s;
    s.frame.preset = "";
    s.frame.layout = protocol::find_frame_preset(name);
    ASSERT_TRUE(s.frame.layout.has_value());
    const Settings back = load_ok(to_toml(s));
    ASSERT_TRUE(back.frame.layout.has_value());
    EXPECT_TRUE(*back.frame.layout == *s.frame.layout);
  }
}

TEST(SettingsTest, DeclarativeLayoutEqualsTheStim300Preset) {
  const Settings s = load_ok(kStim300Toml);
  ASSERT_TRUE(s.frame.layout.has_value());
  const protocol::FrameLayout preset = protocol::stim300_rate_layout();
  EXPECT_TRUE(*s.frame.layout == preset);
  EXPECT_TRUE(resolved_frame_layout(s.frame) == preset);

  // And it decodes what the preset's encoder writes, value for value.
  protocol::GyroSample in;
  in.rate_x_dps = 1.0;
  in.rate_y_dps = -0.5;
  in.rate_z_dps = 300.25;
  in.counter = 42;
  in.latency_us = 500;
  std::vector<std::uint8_t> bytes;
  const protocol::FrameEncoder encoder(preset, /*append_optional_suffix=*/true);
  (void)encoder.append(in, bytes);
  std::vector<protocol::GyroSample> out;
  protocol::FrameDecoder decoder(*s.frame.layout);
  decoder.feed(bytes, [&](const protocol::GyroSample& g) { out.push_back(g); });
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].rate_x_dps, 1.0);
  EXPECT_EQ(out[0].rate_y_dps, -0.5);
  EXPECT_EQ(out[0].rate_z_dps, 300.25);
  EXPECT_EQ(out[0].counter, 42U);
  EXPECT_EQ(out[0].latency_us, 500U);
}

TEST(SettingsTest, NodeIdGivesTheDefaultIds) {
  const Settings s = load_ok("[can]\nnode_id = 5\n");
  EXPECT_EQ(s.can.node_id, 5);
  EXPECT_EQ(s.can.rate_id, 0x185U);
  EXPECT_EQ(s.can.aux_id, 0x285U);
  EXPECT_EQ(s.can.heartbeat_id, 0x705U);
  EXPECT_EQ(s.can.error_id, 0x085U);
  // An id that is given wins; the others still follow the node id.
  const Settings t = load_ok("[can]\nnode_id = 5\nrate_id = 0x200\n");
  EXPECT_EQ(t.can.rate_id, 0x200U);
  EXPECT_EQ(t.can.aux_id, 0x285U);
}

// The shipped file leaves the ids out: editing only node_id moves all six (the heartbeat too).
TEST(SettingsTest, ShippedFileLeavesTheIdsToTheNodeId) {
  std::string text = example_text();
  const std::size_t at = text.find("\nnode_id = 1\n");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 13, "\nnode_id = 5\n");
  const Expected<Settings> r = load_settings(text, "gyrogate.toml");
  ASSERT_TRUE(r.ok()) << r.error().message();
  const CanSettings& c = r.value().can;
  EXPECT_EQ(c.heartbeat_id, 0x705U);
  EXPECT_EQ(c.rate_id, 0x185U);
  EXPECT_EQ(c.rate_z_id, 0x385U);
  EXPECT_EQ(c.aux_id, 0x285U);
  EXPECT_EQ(c.error_id, 0x085U);
  EXPECT_EQ(c.diagnostic_id, 0x485U);
}

// set_node_id (--node-id): every id at the previous node's default moves, rate_z included; the
// others stay.
TEST(SettingsTest, SetNodeIdMovesEveryIdAtItsDefault) {
  Settings s;
  s.can.aux_id = 0x300;
  set_node_id(s, 9);
  EXPECT_EQ(s.can.node_id, 9);
  EXPECT_EQ(s.can.rate_id, 0x189U);
  EXPECT_EQ(s.can.rate_z_id, 0x389U);
  EXPECT_EQ(s.can.heartbeat_id, 0x709U);
  EXPECT_EQ(s.can.error_id, 0x089U);
  EXPECT_EQ(s.can.diagnostic_id, 0x489U);
  EXPECT_EQ(s.can.aux_id, 0x300U);
  set_node_id(s, 1);
  Settings back;
  back.can.aux_id = 0x300;
  EXPECT_EQ(s, back);
}

TEST(SettingsTest, IdentityFromTheSettings) {
  const Settings s = load_ok(
      "[identity]\nvendor_id = 0x000001AB\nserial_number = 4711\nproduct_name = \"rate unit\"\n"
      "vendor_url = \"https://example.com/unit\"\nrevision_number = 0x00020003\n"
      "product_number = 0x00010001\nhardware_version = \"rev B\"\nvendor_name = \"ACME\"\n"
      "model_name = \"RU-1\"\nproduct_code = \"RU1\"\n");
  const protocol::DeviceIdentity id = device_identity(s.identity);
  EXPECT_EQ(id.vendor_id, 0x1ABU);
  EXPECT_EQ(id.serial, 4711U);
  EXPECT_EQ(id.product_name, "rate unit");
  EXPECT_EQ(id.vendor_url, "https://example.com/unit");
  EXPECT_EQ(id.revision_number(), 0x00020003U);
  EXPECT_EQ(id.product_number, 0x00010001U);
  EXPECT_EQ(id.hardware_version, "rev B");
  EXPECT_EQ(id.vendor_name, "ACME");
  EXPECT_EQ(id.model_name, "RU-1");
  EXPECT_EQ(id.product_code, "RU1");
  EXPECT_EQ(id.version(), protocol::gyrogate_identity().version());  // always the build's
  EXPECT_TRUE(identity_warnings(s.identity).empty());
  // The defaults: the build's revision, and three warnings (vendor id, serial, URL).
  const IdentitySettings d;
  EXPECT_EQ(device_identity(d).revision_number(), protocol::gyrogate_identity().revision_number());
  EXPECT_EQ(d.vendor_url, kIdentityNotSetUrl);
  const std::vector<std::string> w = identity_warnings(d);
  ASSERT_EQ(w.size(), 3U);
  EXPECT_THAT(w[0], HasSubstr("identity.vendor_id is 0"));
  EXPECT_THAT(w[1], HasSubstr("identity.serial_number is 0"));
  EXPECT_THAT(w[2], HasSubstr("identity.vendor_url is not set"));
  // Round trip through the writer.
  EXPECT_EQ(load_ok(to_toml(s)), s);
}

TEST(SettingsTest, CanopenKeysAndIdentityAreChecked) {
  EXPECT_EQ(load_error("[can]\nsync_every = 0\n"),
            "t.toml:2: can.sync_every: 0 is out of range [1, 240]");
  EXPECT_EQ(load_error("[can]\nsync_every = 241\n"),
            "t.toml:2: can.sync_every: 241 is out of range [1, 240]");
  EXPECT_EQ(load_error("[can]\ninhibit_time_100us = 65536\n"),
            "t.toml:2: can.inhibit_time_100us: 65536 is out of range [0, 65535]");
  EXPECT_EQ(load_error("[identity]\nproduct_name = \"\"\n"),
            "t.toml:2: identity.product_name: '' must have 1 to 100 characters (it has 0)");
  EXPECT_EQ(load_error("[identity]\nvendor_name = \"caf\u00e9\"\n"),
            "t.toml:2: identity.vendor_name: 'caf\xc3\xa9' has a character outside printable "
            "ASCII (0x20 to 0x7E)");
  EXPECT_EQ(load_error("[identity]\nserial_number = -1\n"),
            "t.toml:2: identity.serial_number: -1 is out of range [0, 4294967295]");
  const Settings s = load_ok("[can]\nmode = \"sync\"\nsync_every = 10\ninhibit_time_100us = 5\n");
  EXPECT_EQ(s.can.sync_every, 10U);
  EXPECT_EQ(s.can.inhibit_time_100us, 5U);
  EXPECT_EQ(canopen_object_params(s).rate_transmission, 10);
  EXPECT_EQ(canopen_object_params(s).rate_inhibit_time_100us, 5);
}

// SDO writes of 0x1005 / 0x1014: the id into the settings, the flag bits the gateway cannot
// obey refused, and the settings' own rules.
TEST(SettingsTest, CobIdObjectsWriteTheIds) {
  const Settings d;
  const Expected<Settings> sync = settings_with_cob_id(d, protocol::kOdSyncCobId, 0x090);
  ASSERT_TRUE(sync.ok()) << sync.error().message();
  EXPECT_EQ(sync.value().can.sync_id, 0x090U);
  const Expected<Settings> emcy = settings_with_cob_id(d, protocol::kOdEmcyCobId, 0x0A1);
  ASSERT_TRUE(emcy.ok()) << emcy.error().message();
  EXPECT_EQ(emcy.value().can.error_id, 0x0A1U);
  for (const std::uint32_t bad : {0x40000080U, 0x80000080U, 0x20000080U}) {
    const Expected<Settings> r = settings_with_cob_id(d, protocol::kOdSyncCobId, bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().where, "can.sync_id");
  }
  EXPECT_FALSE(settings_with_cob_id(d, protocol::kOdEmcyCobId, 0x80000081U).ok());  // EMCY off
  EXPECT_EQ(settings_with_cob_id(d, protocol::kOdEmcyCobId, 0x20000081U).error().message(),
            "can.error_id: 0x20000081: bit 29 must be clear (can.extended_ids)");
  // The rate id's value: refused by validate_settings.
  EXPECT_EQ(settings_with_cob_id(d, protocol::kOdEmcyCobId, 0x181).error().message(),
            "can.error_id: 0x181 is already used by can.rate_id");
  EXPECT_FALSE(settings_with_cob_id(d, protocol::kOdSyncCobId, 0x181).ok());  // rate id
  Settings ext = d;
  ext.can.extended_ids = true;
  const Expected<Settings> e29 =
      settings_with_cob_id(ext, protocol::kOdEmcyCobId, 0x1ABCDEF | protocol::kCobIdExtended);
  ASSERT_TRUE(e29.ok()) << e29.error().message();
  EXPECT_EQ(e29.value().can.error_id, 0x1ABCDEFU);
}

TEST(SettingsTest, CanLayoutFollowsTheSettings) {
  const Settings s = load_ok(
      "[can]\nextended_ids = true\nrate_id = 0x18FF0001\naux_period_ms = 20\n"
      "heartbeat_period_ms = 0\n");
  const protocol::CanLayout l = can_layout(s.can);
  EXPECT_EQ(l.validate(), std::nullopt);
  EXPECT_EQ(l.rate.id, 0x18FF0001U);
  EXPECT_TRUE(l.rate.extended);
  EXPECT_EQ(l.aux.id, 0x281U);
  EXPECT_TRUE(l.aux.extended);
  EXPECT_EQ(l.aux.period_ms, 20U);
  EXPECT_EQ(l.heartbeat.period_ms, 0U);
  EXPECT_EQ(can_layout(Settings{}.can), protocol::default_can_layout());
}

struct Case {
  const char* toml;
  const char* message;
};

TEST(SettingsTest, EachValidationMessageExactly) {
  const std::vector<Case> cases = {
      // serial
      {"[serial]\nbaud = 0\n", "t.toml:2: serial.baud: 0 is out of range [1, 4000000]"},
      {"[serial]\nbaud = 4000001\n", "t.toml:2: serial.baud: 4000001 is out of range [1, 4000000]"},
      {"[serial]\nbaud = \"fast\"\n", "t.toml:2: serial.baud: expected an integer, got a string"},
      {"[serial]\nbaud = 9600.0\n", "t.toml:2: serial.baud: expected an integer, got a float"},
      {"[serial]\ndevice = \"\"\n", "t.toml:2: serial.device: must not be empty"},
      {"[serial]\ndevice = 3\n", "t.toml:2: serial.device: expected a string, got an integer"},
      {"[serial]\nparity = \"mark\"\n",
       "t.toml:2: serial.parity: 'mark' is not one of none, even, odd"},
      {"[serial]\nstop_bits = 3\n", "t.toml:2: serial.stop_bits: 3 is out of range [1, 2]"},
      {"[record]\nsample_rate_hz = 0.5\n",
       "t.toml:2: record.sample_rate_hz: 0.5 is out of range: 0 (off) or 1 to 100000 Hz"},
      {"[serial]\ndata_bits = 7\n", "t.toml:2: serial.data_bits: 7 is out of range [8, 8]"},
      // frame
      {"[frame]\npreset = \"stim301\"\n",
       "t.toml:2: frame.preset: 'stim301' is not one of stim300_rate, stim300_rate_acc, "
       "stim300_rate_incl, stim300_rate_acc_incl, stim300_rate_temp, stim300_rate_acc_temp, "
       "stim300_rate_incl_temp, stim300_rate_acc_incl_temp, kvh_dsp1760, epson_g370pdf1_burst, "
       "epson_g370pdf1_burst32"},
      {"[frame]\npreset = \"stim300_rate\"\n[frame.layout]\nsync = [1]\n",
       "t.toml:1: frame: set either frame.preset or frame.layout, not both"},
      {"[frame.layout]\nsync = [0x90]\nfields = []\n",
       "t.toml:1: frame.layout.length: required key is missing"},
      {"[frame.layout]\nlength = 4\nfields = []\n",
       "t.toml:1: frame.layout.sync: required key is missing"},
      {"[frame.layout]\nsync = [0x190]\nlength = 4\nfields = []\n",
       "t.toml:2: frame.layout.sync[0]: 400 is out of range [0, 255]"},
      {"[frame.layout]\nsync = [0x90]\nlength = 0\nfields = []\n",
       "t.toml:3: frame.layout.length: 0 is out of range [1, 1024]"},
      {"[frame.layout]\nsync = [0x90]\nlength = 8\n[[frame.layout.fields]]\nname = \"x\"\n"
       "role = \"rate_x\"\noffset = 1\ntype = \"int12\"\n",
       "t.toml:8: frame.layout.fields[0].type: 'int12' is not one of int8, uint8, int16, uint16, "
       "int24, uint24, int32, uint32, float32"},
      {"[frame.layout]\nsync = [0x90]\nlength = 8\n[[frame.layout.fields]]\nname = \"x\"\n"
       "role = \"rate_w\"\noffset = 1\ntype = \"int16\"\n",
       "t.toml:6: frame.layout.fields[0].role: 'rate_w' is not one of rate_x, rate_y, rate_z, "
       "temperature, counter, status, latency, other, acc_x, acc_y, acc_z"},
      {"[frame.layout]\nsync = [0x90]\nlength = 8\n[[frame.layout.fields]]\nname = \"x\"\n"
       "role = \"rate_x\"\ntype = \"int16\"\n",
       "t.toml:4: frame.layout.fields[0].offset: required key is missing"},
      {"[frame.layout]\nsync = [0x90]\nlength = 8\n[[frame.layout.fields]]\nname = \"x\"\n"
       "role = \"rate_x\"\noffset = 1\ntype = \"int16\"\norder = \"middle\"\n",
       "t.toml:9: frame.layout.fields[0].order: 'middle' is not one of big, little"},
      {"[frame.layout]\nsync = [0x90]\nlength = 8\n[[frame.layout.fields]]\nname = \"x\"\n"
       "role = \"rate_x\"\noffset = 1\ntype = \"int16\"\nscale = \"2^-14\"\n",
       "t.toml:9: frame.layout.fields[0].scale: expected a number, got a string"},
      {"[frame.layout]\nsync = [0x90]\nlength = 8\nfields = []\n[frame.layout.checksum]\n"
       "kind = \"crc32\"\n",
       "t.toml:6: frame.layout.checksum.kind: 'crc32' is not one of none, sum8, xor8, crc8, "
       "crc16_ccitt, crc16_modbus, crc32_mpeg2, sum16_be"},
      {"[frame.layout]\nsync = [0x90]\nlength = 8\nfields = []\n[frame.layout.checksum]\n"
       "kind = \"sum8\"\nbegin = 0\nend = 7\n",
       "t.toml:5: frame.layout.checksum.position: required key is missing"},
      // model
      {"[model]\ncompensation = \"yes\"\n",
       "t.toml:2: model.compensation: expected a boolean, got a string"},
      {"[model]\nbias_trim_x_dps = 3.5\n",
       "t.toml:2: model.bias_trim_x_dps: 3.5 is out of range [-3.2767, 3.2767]"},
      {"[model]\nbias_trim_y_dps = -4\n",
       "t.toml:2: model.bias_trim_y_dps: -4 is out of range [-3.2767, 3.2767]"},
      {"[model]\nbias_trim_y_dps = -3.27671\n",
       "t.toml:2: model.bias_trim_y_dps: -3.27671 is out of range [-3.2767, 3.2767]"},
      {"[model]\nbias_trim_x_dps = nan\n",
       "t.toml:2: model.bias_trim_x_dps: nan is out of range [-3.2767, 3.2767]"},
      {"[model]\nbias_trim_x_dps = \"0.1\"\n",
       "t.toml:2: model.bias_trim_x_dps: expected a number, got a string"},
      // can
      {"[can]\nmode = \"often\"\n",
       "t.toml:2: can.mode: 'often' is not one of every_sample, decimated, averaged, sync"},
      {"[can]\ninterface = \"\"\n", "t.toml:2: can.interface: must not be empty"},
      {"[can]\ninterface = \"averyveryverylong0\"\n",
       "t.toml:2: can.interface: 'averyveryverylong0' is longer than 15 characters"},
      {"[can]\nnode_id = 0\n", "t.toml:2: can.node_id: 0 is out of range [1, 127]"},
      {"[can]\nnode_id = 128\n", "t.toml:2: can.node_id: 128 is out of range [1, 127]"},
      {"[can]\nrate_id = 0x800\n", "t.toml:2: can.rate_id: 0x800 is out of range [0x000, 0x7FF]"},
      {"[can]\nheartbeat_id = -1\n",
       "t.toml:2: can.heartbeat_id: -1 is out of range [0x000, 0x7FF]"},
      {"[can]\nextended_ids = true\nerror_id = 0x20000000\n",
       "t.toml:3: can.error_id: 0x20000000 is out of range [0x000, 0x1FFFFFFF]"},
      {"[can]\naux_id = 0x181\n", "t.toml:2: can.aux_id: 0x181 is already used by can.rate_id"},
      {"[can]\nerror_id = 0x080\n", "t.toml:2: can.error_id: 0x080 is the SYNC id (can.sync_id)"},
      {"[can]\nsync_id = 0x081\n", "t.toml:1: can.error_id: 0x081 is the SYNC id (can.sync_id)"},
      {"[can]\nsync_id = 0x800\n", "t.toml:2: can.sync_id: 0x800 is out of range [0x000, 0x7FF]"},
      {"[can]\ndecimation = 0\n", "t.toml:2: can.decimation: 0 is out of range [1, 65535]"},
      {"[can]\naux_period_ms = -1\n", "t.toml:2: can.aux_period_ms: -1 is out of range [0, 65535]"},
      {"[can]\nheartbeat_period_ms = 70000\n",
       "t.toml:2: can.heartbeat_period_ms: 70000 is out of range [0, 65535]"},
      {"[can]\nfd = 1\n", "t.toml:2: can.fd: expected a boolean, got an integer"},
      // modbus
      {"[modbus]\ntcp_enabled = 1\n",
       "t.toml:2: modbus.tcp_enabled: expected a boolean, got an integer"},
      {"[modbus]\ntcp_bind = \"localhost\"\n",
       "t.toml:2: modbus.tcp_bind: 'localhost' is not an IPv4 address (a.b.c.d: numbers 0 to "
       "255 without leading zeros; 0.0.0.0 = every interface)"},
      {"[modbus]\ntcp_bind = \"127.0.0.01\"\n",
       "t.toml:2: modbus.tcp_bind: '127.0.0.01' is not an IPv4 address (a.b.c.d: numbers 0 to "
       "255 without leading zeros; 0.0.0.0 = every interface)"},
      {"[modbus]\ntcp_bind = \"192.168.1.256\"\n",
       "t.toml:2: modbus.tcp_bind: '192.168.1.256' is not an IPv4 address (a.b.c.d: numbers 0 "
       "to 255 without leading zeros; 0.0.0.0 = every interface)"},
      {"[modbus]\ntcp_bind = \"0.0.0.1\"\n",
       "t.toml:2: modbus.tcp_bind: '0.0.0.1' starts with 0, which libmodbus 3.1.6 binds to "
       "every interface; write 0.0.0.0 for that"},
      {"[modbus]\ntcp_port = 0\n", "t.toml:2: modbus.tcp_port: 0 is out of range [1, 65535]"},
      {"[modbus]\ntcp_port = 65536\n",
       "t.toml:2: modbus.tcp_port: 65536 is out of range [1, 65535]"},
      {"[modbus]\nmax_clients = 0\n", "t.toml:2: modbus.max_clients: 0 is out of range [1, 64]"},
      {"[serial]\ndevice = \"/dev/ttyUSB1\\u0000x\"\n",
       "t.toml:2: serial.device: contains a NUL character (\\u0000)"},
      {"[modbus]\nmax_clients = 65\n", "t.toml:2: modbus.max_clients: 65 is out of range [1, 64]"},
      {"[modbus]\nallow = \"10.0.0.0/8\"\n",
       "t.toml:2: modbus.allow: expected an array, got a string"},
      {"[modbus]\nallow = [\"10.0.0.0/8\", 5]\n",
       "t.toml:2: modbus.allow[1]: expected a string, got an integer"},
      {"[modbus]\nallow = [\"10.0.0.0/8\",\n  \"10.0.0.1/33\"]\n",
       "t.toml:3: modbus.allow[1]: '10.0.0.1/33' is not an IPv4 address or network (a.b.c.d or "
       "a.b.c.d/n: numbers 0 to 255 without leading zeros, n 0 to 32)"},
      {"[modbus]\nallow = [\"192.168.1.5/24\"]\n",
       "t.toml:2: modbus.allow[0]: '192.168.1.5/24' has host bits set (the network is "
       "192.168.1.0/24)"},
      {"[modbus]\nrtu_device = \"/dev/ttyUSB0\"\n",
       "t.toml:2: modbus.rtu_device: '/dev/ttyUSB0' is serial.device, the gyro's port"},
      {"[modbus]\nrtu_baud = 14400\n",
       "t.toml:2: modbus.rtu_baud: 14400 is not one of 110, 300, 600, 1200, 2400, 4800, 9600, "
       "19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000, 1152000, "
       "1500000, 2500000, 3000000, 3500000, 4000000 (the rates libmodbus 3.1.6 can set)"},
      {"[modbus]\nrtu_baud = 0\n", "t.toml:2: modbus.rtu_baud: 0 is out of range [1, 4000000]"},
      {"[modbus]\nrtu_parity = \"mark\"\n",
       "t.toml:2: modbus.rtu_parity: 'mark' is not one of none, even, odd"},
      {"[modbus]\nrtu_stop_bits = 0\n", "t.toml:2: modbus.rtu_stop_bits: 0 is out of range [1, 2]"},
      {"[modbus]\nunit_id = 0\n", "t.toml:2: modbus.unit_id: 0 is out of range [1, 247]"},
      {"[modbus]\nunit_id = 248\n", "t.toml:2: modbus.unit_id: 248 is out of range [1, 247]"},
      {"[modbus]\nword_order = \"abcd\"\n",
       "t.toml:2: modbus.word_order: 'abcd' is not one of ABCD, BADC, CDAB, DCBA"},
      {"modbus = []\n", "t.toml:1: modbus: expected a table, got an array"},
      // record, log
      {"[record]\npath = false\n", "t.toml:2: record.path: expected a string, got a boolean"},
      {"[log]\nlevel = \"verbose\"\n",
       "t.toml:2: log.level: 'verbose' is not one of trace, debug, info, warn, error, critical, "
       "off"},
      // tables of the wrong type
      {"serial = 5\n", "t.toml:1: serial: expected a table, got an integer"},
      {"[frame]\nlayout = []\n", "t.toml:2: frame.layout: expected a table, got an array"},
  };
  for (const Case& c : cases) EXPECT_EQ(load_error(c.toml), c.message) << c.toml;
}

TEST(SettingsTest, UnknownKeysAreErrors) {
  EXPECT_EQ(load_error("[serial]\nbuad = 460800\n"),
            "t.toml:2: serial.buad: unknown key (known keys here: device, baud, parity, "
            "stop_bits, data_bits)");
  EXPECT_EQ(load_error("# top\n[seriall]\nbaud = 460800\n"),
            "t.toml:2: seriall: unknown key (known keys here: serial, frame, model, can, modbus, "
            "record, log, identity)");
  EXPECT_EQ(load_error("baud = 460800\n"),
            "t.toml:1: baud: unknown key (known keys here: serial, frame, model, can, modbus, "
            "record, log, identity)");
  EXPECT_EQ(load_error("[can]\nnode = 3\n"),
            "t.toml:2: can.node: unknown key (known keys here: interface, node_id, rate_id, "
            "z_frame, rate_z_id, aux_id, heartbeat_id, error_id, diagnostic_id, "
            "start_operational, extended_ids, sync_id, mode, decimation, "
            "aux_period_ms, heartbeat_period_ms, fd, sync_every, inhibit_time_100us, bitrate_bps, "
            "gyro_rate_hz, sync_rate_hz, allow_bus_load_over_90_percent)");
  EXPECT_EQ(load_error("[model]\npath = \"\"\ncompensate = false\n"),
            "t.toml:3: model.compensate: unknown key (known keys here: path, compensation, "
            "bias_trim_x_dps, bias_trim_y_dps, bias_trim_z_dps, bias_capture_s, "
            "bias_capture_noise_dps_per_sqrt_hz)");
  EXPECT_EQ(load_error("[modbus]\nport = 502\n"),
            "t.toml:2: modbus.port: unknown key (known keys here: tcp_enabled, tcp_bind, "
            "tcp_port, max_clients, allow, rtu_device, rtu_baud, rtu_parity, rtu_stop_bits, "
            "unit_id, word_order)");
  std::string with_typo = kStim300Toml;
  with_typo += "scal = 2.0\n";  // in the last field table
  EXPECT_EQ(load_error(with_typo),
            "t.toml:56: frame.layout.fields[5].scal: unknown key (known keys here: name, role, "
            "offset, type, order, scale, physical_offset, counter_modulus, counter_step, "
            "status_ok_mask, status_ok_value)");
}

TEST(SettingsTest, LayoutRuleViolationsComeFromFrameLayoutValidate) {
  // rate_y overlaps rate_x: the message is the layout's own, under the key frame.layout.
  const std::string text =
      "[frame.layout]\nsync = [0xAA]\nlength = 8\n"
      "[[frame.layout.fields]]\nname = \"rate_x\"\nrole = \"rate_x\"\noffset = 1\ntype = "
      "\"int16\"\n"
      "[[frame.layout.fields]]\nname = \"rate_y\"\nrole = \"rate_y\"\noffset = 2\ntype = "
      "\"int16\"\n";
  protocol::FrameLayout same;
  same.name = "custom";
  same.sync = {0xAA};
  same.length = 8;
  protocol::FrameField x;
  x.name = "rate_x";
  x.role = protocol::FrameFieldRole::kRateX;
  x.offset = 1;
  x.type = protocol::FrameFieldType::kInt16;
  protocol::FrameField y = x;
  y.name = "rate_y";
  y.role = protocol::FrameFieldRole::kRateY;
  y.offset = 2;
  same.fields = {x, y};
  const std::optional<std::string> why = same.validate();
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(load_error(text), "t.toml:1: frame.layout: " + *why);
}

TEST(SettingsTest, SyntaxErrorsNameLineAndColumn) {
  const std::string m = load_error("[serial]\nbaud = 9600\n[can\n");
  EXPECT_THAT(m, StartsWith("t.toml:3:"));
  EXPECT_THAT(m, HasSubstr(": TOML syntax error: "));
  EXPECT_THAT(load_error("[serial]\nbaud = 1\nbaud = 2\n"), StartsWith("t.toml:3:"));
}

TEST(SettingsTest, ValidateSettingsNamesTheKeyWithoutFileOrLine) {
  Settings s;
  s.serial.baud = 0;
  Status st = validate_settings(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(), "serial.baud: 0 is out of range [1, 4000000]");
  s = Settings{};
  s.frame.preset = "";
  st = validate_settings(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(), "frame: set exactly one of frame.preset and frame.layout");
  s = Settings{};
  s.can.heartbeat_id = s.can.rate_id;
  st = validate_settings(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(), "can.heartbeat_id: 0x181 is already used by can.rate_id");
  s = Settings{};
  s.can.extended_ids = true;
  s.can.rate_id = 0x080;  // a 29-bit id 0x080 does not collide with the 11-bit SYNC
  EXPECT_TRUE(validate_settings(s).ok());
  s = Settings{};
  s.modbus.allow = {"10.0.0.0/8", "10.0.0.0/"};
  st = validate_settings(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(),
            "modbus.allow[1]: '10.0.0.0/' is not an IPv4 address or network (a.b.c.d or "
            "a.b.c.d/n: numbers 0 to 255 without leading zeros, n 0 to 32)");
  s = Settings{};
  s.model.bias_trim_y_dps = std::numeric_limits<double>::infinity();
  st = validate_settings(s);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(), "model.bias_trim_y_dps: inf is out of range [-3.2767, 3.2767]");
  s = Settings{};
  s.modbus.rtu.baud = 2000000;  // B2000000 exists, but libmodbus 3.1.6 would set 9600
  st = validate_settings(s);
  ASSERT_FALSE(st.ok());
  EXPECT_THAT(st.error().message(), StartsWith("modbus.rtu_baud: 2000000 is not one of "));
}

TEST(SettingsTest, ModbusValuesThatLoad) {
  const Settings s = load_ok(
      "[model]\nbias_trim_x_dps = 3.2767\nbias_trim_y_dps = -3.2767\n"
      "[modbus]\ntcp_enabled = false\ntcp_bind = \"0.0.0.0\"\ntcp_port = 65535\n"
      "max_clients = 64\nallow = [\"192.168.1.20\", \"10.0.0.0/8\", \"0.0.0.0/0\", "
      "\"255.255.255.255/32\"]\nrtu_device = \"/dev/ttyUSB1\"\nrtu_baud = 4000000\n"
      "rtu_parity = \"none\"\nrtu_stop_bits = 2\nunit_id = 247\nword_order = \"DCBA\"\n");
  EXPECT_EQ(s.model.bias_trim_x_dps, 3.2767);
  EXPECT_EQ(s.model.bias_trim_y_dps, -3.2767);
  EXPECT_FALSE(s.modbus.tcp_enabled);
  EXPECT_EQ(s.modbus.tcp_bind, "0.0.0.0");
  EXPECT_EQ(s.modbus.tcp_port, 65535);
  EXPECT_EQ(s.modbus.max_clients, 64);
  EXPECT_EQ(s.modbus.allow, (std::vector<std::string>{"192.168.1.20", "10.0.0.0/8", "0.0.0.0/0",
                                                      "255.255.255.255/32"}));
  EXPECT_EQ(s.modbus.rtu.device, "/dev/ttyUSB1");
  EXPECT_EQ(s.modbus.rtu.baud, 4000000U);
  EXPECT_EQ(s.modbus.rtu.parity, Parity::kNone);
  EXPECT_EQ(s.modbus.rtu.stop_bits, 2);
  EXPECT_EQ(s.modbus.unit_id, 247);
  EXPECT_EQ(s.modbus.word_order, protocol::ModbusWordOrder::kDCBA);
  // Integers are accepted for the trims.
  EXPECT_EQ(load_ok("[model]\nbias_trim_x_dps = 1\n").model.bias_trim_x_dps, 1.0);
  // Every rate libmodbus can set loads.
  for (const std::uint32_t baud : kModbusRtuBauds) {
    EXPECT_EQ(load_ok("[modbus]\nrtu_baud = " + std::to_string(baud) + "\n").modbus.rtu.baud, baud);
  }
}

Settings every_value_changed() {
  Settings s;
  s.serial.device = "/dev/serial/by-id/usb-FTDI \"quoted\" \\ name";
  s.serial.baud = 1843200;
  s.serial.parity = Parity::kOdd;
  s.serial.stop_bits = 2;
  s.frame.preset = "";
  s.frame.layout = protocol::epson_g370pdf1_burst_layout();  // scales like -0.0037918
  s.model.path = "/var/lib/gyrogate/model.json";
  s.model.compensation = false;
  s.can.interface = "vcan0";
  s.can.node_id = 9;
  s.can.rate_id = 0x18FF0001;
  s.can.aux_id = 0x18FF0002;
  s.can.heartbeat_id = 0x709;
  s.can.error_id = 0x089;
  s.can.extended_ids = true;
  s.can.sync_id = 0x100;
  s.can.mode = CanTxMode::kAveraged;
  s.can.decimation = 4;
  s.can.aux_period_ms = 0;
  s.can.heartbeat_period_ms = 65535;
  s.can.fd = true;
  s.model.bias_trim_x_dps = -0.0123;
  s.model.bias_trim_y_dps = 3.2767;
  s.modbus.tcp_enabled = false;
  s.modbus.tcp_bind = "0.0.0.0";
  s.modbus.tcp_port = 502;
  s.modbus.max_clients = 1;
  s.modbus.allow = {"192.168.10.0/24", "172.16.5.9"};
  s.modbus.rtu.device = "/dev/ttyRS485-\"1\"";
  s.modbus.rtu.baud = 115200;
  s.modbus.rtu.parity = Parity::kOdd;
  s.modbus.rtu.stop_bits = 2;
  s.modbus.unit_id = 200;
  s.modbus.word_order = protocol::ModbusWordOrder::kCDAB;
  s.record.path = "/var/lib/gyrogate/run1.csv";
  s.log.level = LogLevel::kTrace;
  return s;
}

TEST(SettingsTest, RoundTripThroughToml) {
  EXPECT_EQ(load_ok(to_toml(Settings{})), Settings{});
  const Settings changed = every_value_changed();
  ASSERT_TRUE(validate_settings(changed).ok()) << validate_settings(changed).error().message();
  const Settings back = load_ok(to_toml(changed));
  EXPECT_EQ(back, changed) << to_toml(changed);
  EXPECT_NE(back, Settings{});
  EXPECT_EQ(to_toml(back), to_toml(changed));

  // Every preset written out as a declarative layout reads back equal.
  for (const std::string_view name : protocol::frame_preset_names()) {
    Settings s;
    s.frame.preset = "";
    s.frame.layout = protocol::find_frame_preset(name);
    ASSERT_TRUE(s.frame.layout.has_value());
    EXPECT_EQ(load_ok(to_toml(s)), s) << name;
  }
  // And each preset by name, with each enum value.
  for (const std::string_view name : protocol::frame_preset_names()) {
    for (const CanTxMode mode :
         {CanTxMode::kEverySample, CanTxMode::kDecimated, CanTxMode::kAveraged, CanTxMode::kSync}) {
      Settings s;
      s.frame.preset = std::string(name);
      s.can.mode = mode;
      s.serial.parity = Parity::kEven;
      s.log.level = LogLevel::kOff;
      EXPECT_EQ(load_ok(to_toml(s)), s) << name << " " << to_string(mode);
    }
  }
  // Each word order and RTU parity.
  for (const protocol::ModbusWordOrder order : protocol::kModbusWordOrders) {
    for (const Parity parity : {Parity::kNone, Parity::kEven, Parity::kOdd}) {
      Settings s;
      s.modbus.word_order = order;
      s.modbus.rtu.parity = parity;
      EXPECT_EQ(load_ok(to_toml(s)), s) << protocol::to_string(order) << to_string(parity);
    }
  }
  // A trim that is not a multiple of 1e-4 keeps its value in the file (the register rounds it).
  Settings t;
  t.model.bias_trim_x_dps = 0.000123456789;
  EXPECT_EQ(load_ok(to_toml(t)), t);
}

// Floats are written as a user writes them (toml++ alone writes 17 significant digits), in fixed
// notation for a settings file's magnitudes, and read back as the same double; integers, hex ids,
// strings with digits and the header comment stay as they are.
TEST(SettingsTest, FloatsAreWrittenShortestAndReadBackExactly) {
  Settings s;
  s.model.bias_trim_x_dps = -0.0005;
  s.model.bias_trim_y_dps = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  s.serial.device = "/dev/ttyUSB0.5e3";
  s.frame.preset = "";
  s.frame.layout = protocol::stim300_rate_layout();
  s.frame.layout->fields[2].scale = 6.103515625e-05;
  const std::string text = to_toml(s);
  EXPECT_THAT(text, HasSubstr("\nbias_trim_x_dps = -0.0005\n"));
  EXPECT_THAT(text, HasSubstr("\nbias_trim_y_dps = 0.30000000000000004\n"));
  EXPECT_THAT(text, HasSubstr("0.00006103515625"));
  EXPECT_THAT(text, HasSubstr("\"/dev/ttyUSB0.5e3\""));
  EXPECT_THAT(text, HasSubstr("= " + format_hex(s.can.rate_id) + "\n"));
  EXPECT_EQ(text.rfind("# gyrogate settings", 0), 0U);
  EXPECT_EQ(text.find("00000000001"), std::string::npos) << text;
  EXPECT_EQ(load_ok(text), s) << text;
}

TEST(SettingsTest, EqualityLooksAtTheLayout) {
  Settings a;
  a.frame.preset = "";
  a.frame.layout = protocol::stim300_rate_layout();
  Settings b = a;
  EXPECT_EQ(a, b);
  b.frame.layout->fields[2].scale = 1.0;
  EXPECT_NE(a, b);
  b = a;
  b.frame.layout->checksum.pad_to_multiple = 1;
  EXPECT_NE(a, b);
}

// Every preset's status rule survives to_toml() -> load_settings() as a declarative layout:
// the status field of the layout read back judges every status value as the preset does, and
// the decoder of the layout read back reports the same status for the preset's frames.
TEST(SettingsTest, PresetStatusRuleSurvivesTheTomlRoundTrip) {
  struct PresetRule {
    std::string_view preset;
    std::uint16_t mask;
    std::uint16_t value;
  };
  const std::vector<PresetRule> expected = {
      {"stim300_rate", 0xFFFF, 0x0000},          // 0 = all OK
      {"kvh_dsp1760", 0x0003, 0x0003},           // bits 0 and 1 (X, Y valid) set
      {"epson_g370pdf1_burst", 0x0001, 0x0000},  // EA (error all) clear
  };
  for (const PresetRule& e : expected) {
    SCOPED_TRACE(std::string(e.preset));
    Settings s;
    s.frame.preset = "";
    s.frame.layout = protocol::find_frame_preset(e.preset);
    ASSERT_TRUE(s.frame.layout.has_value());
    const std::string text = to_toml(s);
    const Settings back = load_ok(text);
    ASSERT_TRUE(back.frame.layout.has_value());
    const protocol::FrameField* before =
        s.frame.layout->field_for(protocol::FrameFieldRole::kStatus);
    const protocol::FrameField* after =
        back.frame.layout->field_for(protocol::FrameFieldRole::kStatus);
    ASSERT_NE(before, nullptr);
    ASSERT_NE(after, nullptr);
    EXPECT_EQ(after->status_ok_mask, e.mask);
    EXPECT_EQ(after->status_ok_value, e.value);
    EXPECT_EQ(before->status_ok_mask, e.mask);
    EXPECT_EQ(before->status_ok_value, e.value);
    int ok_count = 0;
    for (std::uint32_t v = 0; v <= 0xFFFF; ++v) {
      const auto status = static_cast<std::uint16_t>(v);
      ASSERT_EQ(after->status_ok(status), before->status_ok(status)) << "status " << v;
      ok_count += after->status_ok(status) ? 1 : 0;
    }
    // How many of the 65536 values are "all OK": 1 for STIM300 (only 0), 2^14 for KVH (bits
    // 0-1 fixed), 2^15 for Epson (bit 0 fixed).
    EXPECT_EQ(ok_count, e.preset == "stim300_rate" ? 1 : e.preset == "kvh_dsp1760" ? 16384 : 32768);
    // A writer that dropped the rule would have made the default one (every bit clear) out of it:
    // for KVH that judges the healthy 0x03 as a fault.
    if (e.preset == "kvh_dsp1760") {
      EXPECT_TRUE(after->status_ok(0x03));
    }

    // The status line of the written text, in hexadecimal, on the status field only.
    EXPECT_THAT(text, HasSubstr("status_ok_mask = " + format_hex(e.mask) + "\n"));
    EXPECT_THAT(text, HasSubstr("status_ok_value = " + format_hex(e.value) + "\n"));
    std::size_t count = 0;
    for (std::size_t at = text.find("status_ok_mask"); at != std::string::npos;
         at = text.find("status_ok_mask", at + 1)) {
      ++count;
    }
    EXPECT_EQ(count, 1U);

    // The decoders of the preset and of the layout read back see the same samples.
    const protocol::FrameEncoder encoder(*s.frame.layout, false);
    std::vector<std::uint8_t> stream;
    protocol::GyroSample sample;
    sample.rate_x_dps = 1.0;
    for (const std::uint16_t status :
         {std::uint16_t{0x00}, std::uint16_t{0x03}, std::uint16_t{0x01}}) {
      sample.status = status;
      sample.counter += 1;
      (void)encoder.append(sample, stream);
    }
    std::vector<protocol::GyroSample> from_preset, from_back;
    protocol::FrameDecoder d1(*s.frame.layout);
    protocol::FrameDecoder d2(*back.frame.layout);
    d1.feed(std::span<const std::uint8_t>(stream),
            [&](const protocol::GyroSample& g) { from_preset.push_back(g); });
    d2.feed(std::span<const std::uint8_t>(stream),
            [&](const protocol::GyroSample& g) { from_back.push_back(g); });
    ASSERT_EQ(from_preset.size(), 3U);
    ASSERT_EQ(from_back.size(), 3U);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(from_back[i].status, from_preset[i].status);
      EXPECT_EQ(after->status_ok(from_back[i].status), before->status_ok(from_preset[i].status));
    }
  }
}

TEST(SettingsTest, StatusRuleKeysAreCheckedWithFileLineKeyAndValue) {
  const std::string head =
      "[frame.layout]\nsync = [0x90]\nlength = 4\n"
      "[[frame.layout.fields]]\nname = \"x\"\nrole = \"rate_x\"\noffset = 1\ntype = \"uint8\"\n"
      "[[frame.layout.fields]]\nname = \"st\"\nrole = \"status\"\noffset = 2\n"
      "type = \"uint8\"\n";  // lines 1-13
  // Accepted: read as given.
  const Settings s = load_ok(head + "status_ok_mask = 0x81\nstatus_ok_value = 0x80\n");
  ASSERT_TRUE(s.frame.layout.has_value());
  EXPECT_EQ(s.frame.layout->fields[1].status_ok_mask, 0x81);
  EXPECT_EQ(s.frame.layout->fields[1].status_ok_value, 0x80);
  EXPECT_TRUE(s.frame.layout->fields[1].status_ok(0x80));
  EXPECT_TRUE(s.frame.layout->fields[1].status_ok(0xFE));
  EXPECT_FALSE(s.frame.layout->fields[1].status_ok(0x00));
  EXPECT_FALSE(s.frame.layout->fields[1].status_ok(0x81));
  // Only the mask: the value stays 0 (bits of the mask clear).
  EXPECT_EQ(load_ok(head + "status_ok_mask = 0x01\n").frame.layout->fields[1].status_ok_value, 0);

  EXPECT_EQ(load_error(head + "status_ok_mask = 0x0F\nstatus_ok_value = 0x10\n"),
            "t.toml:15: frame.layout.fields[1].status_ok_value: 0x010 has bits outside "
            "status_ok_mask 0x00F: (status & mask) == value could never hold");
  EXPECT_EQ(load_error(head + "status_ok_value = 0x10\nstatus_ok_mask = 0x0F\n"),
            "t.toml:14: frame.layout.fields[1].status_ok_value: 0x010 has bits outside "
            "status_ok_mask 0x00F: (status & mask) == value could never hold");
  EXPECT_EQ(load_error(head + "status_ok_mask = 0x10000\n"),
            "t.toml:14: frame.layout.fields[1].status_ok_mask: 0x10000 is out of range [0x000, "
            "0xFFFF]");
  EXPECT_EQ(load_error(head + "status_ok_value = -1\n"),
            "t.toml:14: frame.layout.fields[1].status_ok_value: -1 is out of range [0x000, "
            "0xFFFF]");
  EXPECT_EQ(load_error(head + "status_ok_value = \"ok\"\n"),
            "t.toml:14: frame.layout.fields[1].status_ok_value: expected an integer, got a string");
  // A value beyond the uint8 field's 8 bits: refused by the layout's rules.
  EXPECT_EQ(load_error(head + "status_ok_value = 0x100\n"),
            "t.toml:1: frame.layout: field 'st': status_ok_value 256 does not fit the 8-bit field "
            "(the status rule could never hold)");
  // On another role.
  EXPECT_EQ(load_error("[frame.layout]\nsync = [0x90]\nlength = 4\n"
                       "[[frame.layout.fields]]\nname = \"x\"\nrole = \"rate_x\"\noffset = 1\n"
                       "type = \"uint8\"\nstatus_ok_mask = 0x01\n"),
            "t.toml:9: frame.layout.fields[0].status_ok_mask: applies to role status only (role is "
            "rate_x)");
}

}  // namespace
}  // namespace gyrogate::config
