// The DBC file of the CAN layout (protocol/can_dbc.cpp): the signal lines written by hand, the
// signal lines parsed back against the table, and the committed config/gyrogate.dbc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "protocol/can_layout.hpp"
#include "tests/support/committed_file.hpp"

namespace gyrogate::protocol {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// The SG_ lines of a DBC, parsed back: name -> "start|length@order sign (factor,offset)
// [min|max] unit".
struct ParsedSignal {
  int start = -1;
  int length = -1;
  char order = '?';
  char sign = '?';
  double factor = 0;
  double offset = 0;
  double min = 0;
  double max = 0;
  std::string unit;
  std::string receiver;
};

// The SG_ lines by "message.signal" (signal names repeat across messages: counter, status).
std::map<std::string, ParsedSignal> parse_sg_lines(const std::string& dbc) {
  std::map<std::string, ParsedSignal> out;
  std::istringstream in(dbc);
  std::string line;
  std::string message;
  while (std::getline(in, line)) {
    if (line.rfind("BO_ ", 0) == 0) {
      char name[64] = {};
      unsigned id = 0;
      EXPECT_EQ(std::sscanf(line.c_str(), "BO_ %u %63[^:]", &id, name), 2) << line;
      message = name;
      continue;
    }
    if (line.rfind(" SG_ ", 0) != 0) continue;
    ParsedSignal p;
    char name[64] = {};
    char unit[64] = {};
    char receiver[64] = {};
    const int n =
        std::sscanf(line.c_str(), " SG_ %63s : %d|%d@%c%c (%lf,%lf) [%lf|%lf] \"%63[^\"]\" %63s",
                    name, &p.start, &p.length, &p.order, &p.sign, &p.factor, &p.offset, &p.min,
                    &p.max, unit, receiver);
    if (n == 11) {
      p.unit = unit;
      p.receiver = receiver;
    } else {
      // Empty unit: "" then the receiver.
      const int m = std::sscanf(
          line.c_str(), " SG_ %63s : %d|%d@%c%c (%lf,%lf) [%lf|%lf] \"\" %63s", name, &p.start,
          &p.length, &p.order, &p.sign, &p.factor, &p.offset, &p.min, &p.max, receiver);
      EXPECT_EQ(m, 10) << line;
      p.receiver = receiver;
    }
    out[message + "." + name] = p;
  }
  return out;
}

TEST(CanDbcTest, SignalLinesByHand) {
  const std::string dbc = generate_dbc(default_can_layout());
  EXPECT_THAT(dbc, StartsWith("VERSION \"\"\n"));
  EXPECT_THAT(dbc, HasSubstr("\nNS_ :\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBS_:\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBU_: GYROGATE SERVO\n"));
  EXPECT_THAT(dbc,
              HasSubstr("\nBO_ 385 gyro_rate: 8 GYROGATE\n"
                        " SG_ rate_x : 0|24@1- (0.00006103515625,0) [-512|511.99993896484375] "
                        "\"deg/s\" SERVO\n"
                        " SG_ rate_y : 24|24@1- (0.00006103515625,0) [-512|511.99993896484375] "
                        "\"deg/s\" SERVO\n"
                        " SG_ counter : 48|8@1+ (1,0) [0|255] \"\" SERVO\n"
                        " SG_ status : 56|8@1+ (1,0) [0|255] \"\" SERVO\n"));
  EXPECT_THAT(dbc,
              HasSubstr("\nBO_ 897 gyro_rate_z: 8 GYROGATE\n"
                        " SG_ rate_z : 0|24@1- (0.00006103515625,0) [-512|511.99993896484375] "
                        "\"deg/s\" SERVO\n"
                        " SG_ raw_rate_z : 24|24@1- (0.00006103515625,0) [-512|511.99993896484375] "
                        "\"deg/s\" SERVO\n"
                        " SG_ counter : 48|8@1+ (1,0) [0|255] \"\" SERVO\n"
                        " SG_ status : 56|8@1+ (1,0) [0|255] \"\" SERVO\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBO_ 641 gyro_aux: 8 GYROGATE\n"
                             " SG_ temperature : 0|16@1- (0.01,0) [-327.68|327.67] \"degC\" SERVO\n"
                             " SG_ raw_rate_x : 16|24@1- (0.00006103515625,0) "
                             "[-512|511.99993896484375] \"deg/s\" SERVO\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBO_ 1793 gyro_heartbeat: 1 GYROGATE\n"
                             " SG_ state : 0|8@1+ (1,0) [0|255] \"\" SERVO\n\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBO_ 1153 gyro_diagnostic: 8 GYROGATE\n"
                             " SG_ device_status : 0|8@1+ (1,0) [0|255] \"\" SERVO\n"
                             " SG_ uptime : 8|32@1+ (1,0) [0|4294967295] \"s\" SERVO\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBO_ 129 gyro_error: 8 GYROGATE\n"
                             " SG_ fault_code : 0|16@1+ (1,0) [0|65535] \"\" SERVO\n"));
  EXPECT_THAT(dbc, HasSubstr("\nCM_ SG_ 385 status \"bit 0: a model file is in use;"));
  EXPECT_THAT(dbc, HasSubstr("\nBA_ \"GenMsgCycleTime\" BO_ 641 100;\n"));
  EXPECT_THAT(dbc, HasSubstr("\nBA_ \"GenMsgCycleTime\" BO_ 1793 1000;\n"));
  EXPECT_THAT(dbc, HasSubstr("\nVAL_ 1793 state 127 \"pre_operational\" 5 \"operational\" 4 "
                             "\"stopped\" 0 \"boot_up\" ;\n"));
  EXPECT_THAT(dbc, HasSubstr(" 65281 \"gyro_device_lost\" "));
  EXPECT_EQ(dbc, generate_dbc(default_can_layout()));  // deterministic
}

TEST(CanDbcTest, SignalLinesParseBackToTheTable) {
  const CanLayout l = default_can_layout();
  const auto parsed = parse_sg_lines(generate_dbc(l));
  std::size_t expected = 0;
  for (const CanFrameLayout* f : l.frames()) {
    for (const CanSignal& s : f->signals) {
      ++expected;
      const auto it = parsed.find(f->name + "." + s.name);
      ASSERT_NE(it, parsed.end()) << f->name << "." << s.name;
      const ParsedSignal& p = it->second;
      EXPECT_EQ(p.start, s.start_bit) << s.name;
      EXPECT_EQ(p.length, s.length) << s.name;
      EXPECT_EQ(p.order, s.little_endian ? '1' : '0') << s.name;
      EXPECT_EQ(p.sign, s.is_signed ? '-' : '+') << s.name;
      EXPECT_EQ(p.factor, s.factor) << s.name;  // exact: shortest round-trip text
      EXPECT_EQ(p.offset, s.offset) << s.name;
      EXPECT_EQ(p.min, s.min) << s.name;
      EXPECT_EQ(p.max, s.max) << s.name;
      EXPECT_EQ(p.unit, s.unit) << s.name;
      EXPECT_EQ(p.receiver, "SERVO") << s.name;
    }
  }
  EXPECT_EQ(parsed.size(), expected);  // signal names are unique within each message
}

// The committed DBC must be what the code generates. To regenerate after changing the table:
//   GYROGATE_WRITE_DBC=1 <build>/tests/protocol_tests --gtest_filter='*CommittedDbc*'
TEST(CanDbcTest, CommittedDbcEqualsGenerated) {
  gyrogate::testing::expect_committed_file(
      GYROGATE_SOURCE_DIR "/config/gyrogate.dbc", generate_dbc(default_can_layout()),
      "GYROGATE_WRITE_DBC", "<build>/tests/protocol_tests --gtest_filter='*CommittedDbc*'");
}

}  // namespace
}  // namespace gyrogate::protocol
