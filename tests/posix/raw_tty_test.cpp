// posix/raw_tty.hpp on real files: a pseudo-terminal's slave, a regular file, a missing path.
#include "posix/raw_tty.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "posix/pty_pair.hpp"

namespace {

using namespace gyrogate::posix;

TEST(RawTty, StandardRatesHaveTheirConstants) {
  EXPECT_EQ(termios_speed(921'600), B921600);
  EXPECT_EQ(termios_speed(9'600), B9600);
  EXPECT_FALSE(termios_speed(1'843'200).has_value());
}

TEST(RawTty, OpensAPseudoTerminalsSlaveRaw) {
  auto pair = PtyPair::open();
  ASSERT_TRUE(pair.ok()) << pair.error().message();
  auto fd = open_raw_tty_for_writing(pair.value().slave_path(), 115'200);
  ASSERT_TRUE(fd.ok()) << fd.error().message();
  termios t{};
  ASSERT_EQ(::tcgetattr(fd.value().get(), &t), 0);
  EXPECT_EQ(::cfgetospeed(&t), B115200);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO), 0u);
  EXPECT_TRUE(is_terminal(fd.value().get()));
  auto watched = open_tty_for_watching(pair.value().slave_path());
  ASSERT_TRUE(watched.ok()) << watched.error().message();
  EXPECT_TRUE(is_terminal(watched.value().get()));
}

TEST(RawTty, RefusesWhatIsNoTerminalOrNoStandardRate) {
  const std::filesystem::path file =
      std::filesystem::path(GYROGATE_BINARY_DIR) / "test-output" / "raw_tty_plain_file";
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << "not a tty\n";
  auto plain = open_raw_tty_for_writing(file.string(), 115'200);
  ASSERT_FALSE(plain.ok());
  EXPECT_EQ(plain.error().where, file.string());
  EXPECT_NE(plain.error().what.find("not a terminal (give a serial device or a pty slave)"),
            std::string::npos)
      << plain.error().what;

  std::FILE* plain_file = std::fopen(file.c_str(), "r");
  ASSERT_NE(plain_file, nullptr);
  EXPECT_FALSE(is_terminal(fileno(plain_file)));
  std::fclose(plain_file);
  EXPECT_FALSE(is_terminal(-1));

  auto rate = open_raw_tty_for_writing(file.string(), 123);
  ASSERT_FALSE(rate.ok());
  EXPECT_EQ(rate.error().what.rfind("baud rate 123 is not a standard termios rate", 0), 0u);

  auto missing = open_tty_for_watching("/nonexistent/tty");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().what.rfind("open('/nonexistent/tty', O_RDONLY | O_NOCTTY) failed: ", 0),
            0u)
      << missing.error().what;
}

}  // namespace
