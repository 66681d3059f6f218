// The recording off the real-time path: a writer held up by its file makes push() drop and
// count, never wait; every row accepted reaches the file, in order, by stop().
#include "gateway/record_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "protocol/recording_csv.hpp"
#include "tests/gateway/scratch_dir.hpp"

namespace gyrogate::gateway {
namespace {

RecordRow row(std::uint64_t i) {
  return {1000.0 + 1e-3 * static_cast<double>(i), 0.5 * static_cast<double>(i), -1.0, 25.0};
}

TEST(RecordWriter, EveryRowPushedIsInTheFileInOrderAfterStop) {
  testing::ScratchDir dir;
  auto rec = Recorder::open(dir / "rec.csv");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  constexpr std::uint64_t kRows = 20'000;
  {
    RecordWriter w(std::move(rec).value(), kRows);
    w.start();
    for (std::uint64_t i = 0; i < kRows; ++i) ASSERT_TRUE(w.push(row(i)));
    w.stop();
    EXPECT_EQ(w.rows(), kRows);
    EXPECT_EQ(w.dropped(), 0U);
  }
  std::ifstream in(dir / "rec.csv");
  const auto r = protocol::read_recording(in, "rec.csv");
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r.value().size(), kRows);
  for (std::uint64_t i = 0; i < kRows; ++i) ASSERT_EQ(r.value().raw_x_dps[i], row(i).raw_x_dps);
}

// The file is a FIFO whose reader does not read: the writer thread blocks in write(2) once the
// pipe is full. push() goes on returning at once: what does not fit is dropped and counted.
// When the reader reads, stop() writes every row that was accepted.
TEST(RecordWriterUnderConcurrency, AWriterHeldUpByItsFileDropsAndCountsInsteadOfWaiting) {
  testing::ScratchDir dir;
  const auto path = dir / "rec.fifo";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  const int reader = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(reader, 0);
  auto rec = Recorder::open(path);
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  auto w = std::make_unique<RecordWriter>(std::move(rec).value(), 256);
  w->start();
  // The pipe (64 KiB) and the Recorder's buffer (64 KiB) hold some thousand rows: far fewer.
  constexpr std::uint64_t kPushes = 200'000;
  std::uint64_t accepted = 0;
  for (std::uint64_t i = 0; i < kPushes; ++i) accepted += w->push(row(i));
  EXPECT_EQ(accepted + w->dropped(), kPushes);
  EXPECT_GT(w->dropped(), kPushes / 2);
  // Now read it all.
  ASSERT_EQ(::fcntl(reader, F_SETFL, 0), 0);
  std::string text;
  std::thread drain([&] {
    char buf[65536];
    for (;;) {
      const ssize_t n = ::read(reader, buf, sizeof buf);
      if (n <= 0) break;
      text.append(buf, static_cast<std::size_t>(n));
    }
  });
  w->stop();
  EXPECT_EQ(w->rows(), accepted);
  const std::uint64_t dropped = w->dropped();
  w.reset();  // closes the file: the reader sees the end
  drain.join();
  ::close(reader);
  EXPECT_EQ(dropped, kPushes - accepted);
  std::size_t lines = 0;
  for (char c : text) lines += c == '\n';
  EXPECT_EQ(lines, accepted + 1);  // + the header
}

}  // namespace
}  // namespace gyrogate::gateway
