#include "calib/stream/frame_stream.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include "posix/descriptor_io.hpp"
#include "posix/errno_text.hpp"
#include "posix/raw_tty.hpp"

namespace gyrogate::calib {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::milliseconds kDrainCheckInterval{10};
constexpr std::chrono::milliseconds kDrainQuietPeriod{100};

Error call_failed(const std::string& where, const std::string& call, int error_number) {
  return Error{where, call + " failed: " + posix::describe_errno(error_number)};
}

bool stop_requested(const WaitOptions& wait) {
  return wait.stop != nullptr && wait.stop->load(std::memory_order_relaxed);
}

// Milliseconds for the next poll: one chunk, or less when the stall timeout ends sooner.
std::chrono::milliseconds poll_chunk(const WaitOptions& wait, Clock::time_point last_progress) {
  auto chunk = kWaitChunk;
  if (wait.stall_timeout) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(
        last_progress + *wait.stall_timeout - Clock::now());
    chunk = std::clamp(left, std::chrono::milliseconds{0}, chunk);
  }
  return chunk;
}

bool stalled(const WaitOptions& wait, Clock::time_point last_progress) {
  return wait.stall_timeout && Clock::now() - last_progress >= *wait.stall_timeout;
}

std::string seconds_text(std::chrono::milliseconds d) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%g", static_cast<double>(d.count()) / 1000.0);
  return text.data();
}

}  // namespace

Expected<FrameStream> FrameStream::open_tty(const std::string& path, std::uint32_t baud_bps) {
  auto fd = posix::open_raw_tty_for_writing(path, baud_bps);
  if (!fd) return fd.error();
  FrameStream s;
  s.tty_path_ = path;
  s.tty_ = std::move(fd).value();
  return s;
}

Expected<FrameStream> FrameStream::create_pty(const std::string& link_path) {
  const std::string where = link_path.empty() ? std::string("pseudo-terminal") : link_path;
  auto pair = posix::PtyPair::open(posix::PtyPairOptions{link_path});
  if (!pair) return Error{where, pair.error().what};
  FrameStream s;  // owns every descriptor from here on: an early return closes them
  s.pty_.emplace(std::move(pair).value());
  auto slave = posix::open_tty_for_watching(s.pty_->slave_path());
  if (!slave) return Error{where, slave.error().what};
  s.pty_slave_ = std::move(slave).value();
  return s;
}

int FrameStream::fd() const noexcept { return pty_ ? pty_->master_fd() : tty_.get(); }

const std::string& FrameStream::path() const noexcept {
  return pty_ ? pty_->device_path() : tty_path_;
}

const std::string& FrameStream::slave_path() const noexcept {
  static const std::string kNone;
  return pty_ ? pty_->slave_path() : kNone;
}

void FrameStream::close() noexcept {
  pty_slave_.reset();
  if (pty_) {
    pty_->close();  // removes the link if it still points to this pair's slave
    pty_.reset();
  }
  tty_.reset();
}

Expected<WriteProgress> FrameStream::write_all(std::span<const std::uint8_t> bytes,
                                               const WaitOptions& wait) {
  const std::string& where = path();
  const int fd = this->fd();
  if (fd < 0) return call_failed(where, "write", EBADF);
  WriteProgress progress;
  auto last_progress = Clock::now();
  while (progress.bytes_written < bytes.size()) {
    if (stop_requested(wait)) {
      progress.stopped = true;
      return progress;
    }
    const posix::WriteOutcome w = posix::write_some(fd, bytes.subspan(progress.bytes_written));
    if (w.bytes > 0) {
      progress.bytes_written += w.bytes;
      last_progress = Clock::now();
      continue;
    }
    const int e = w.error != 0 ? w.error : EAGAIN;
    if (e == EINTR) continue;
    if (e != EAGAIN && e != EWOULDBLOCK) return call_failed(where, "write", e);

    // The buffer is full: wait for room.
    if (stalled(wait, last_progress)) {
      return Error{where, "no byte taken for " + seconds_text(*wait.stall_timeout) + " s (wrote " +
                              std::to_string(progress.bytes_written) + " of " +
                              std::to_string(bytes.size()) +
                              " bytes of this batch): is a reader attached?"};
    }
    const posix::PollOutcome p = posix::poll_one(fd, POLLOUT, poll_chunk(wait, last_progress));
    if (p.ready < 0) {
      if (p.error == EINTR) continue;
      return call_failed(where, "poll(POLLOUT)", p.error);
    }
    if (p.ready == 0 || (p.revents & POLLOUT) != 0) continue;
    if ((p.revents & POLLNVAL) != 0) return call_failed(where, "poll(POLLOUT)", EBADF);
    // POLLHUP or POLLERR without room. A pty master says POLLHUP while no descriptor of the slave
    // is open (not while ours is, but should it be): the bytes stay and a reader may come, so
    // wait a chunk (poll would return at once). A tty that hung up is gone for good.
    if (is_pty()) {
      posix::pause_for(poll_chunk(wait, last_progress));
    } else {
      return Error{where, "the device hung up (poll: POLLHUP/POLLERR) with " +
                              std::to_string(bytes.size() - progress.bytes_written) +
                              " bytes of this batch unwritten"};
    }
  }
  return progress;
}

Expected<DrainEnd> FrameStream::drain(const WaitOptions& wait) {
  const std::string& where = path();
  const int fd = this->fd();
  if (fd < 0) return call_failed(where, "drain", EBADF);
  if (!is_pty()) {
    // A serial port: until the UART has sent the bytes. EINTR when a signal arrived.
    for (int e = posix::drain_output(fd); e != 0; e = posix::drain_output(fd)) {
      if (e != EINTR) return call_failed(where, "tcdrain", e);
      if (stop_requested(wait)) return DrainEnd::kStopped;
    }
    return DrainEnd::kDrained;
  }
  // A pty: the slave's input queue (one per tty, shared by every descriptor of the slave) is
  // empty when the reader has read everything. poll(POLLIN) on our own slave descriptor also
  // waits for bytes the kernel is moving from the master at that moment. But a reader's read()
  // empties the line discipline a moment before it restarts the move of the bytes still in the
  // tty's flip buffer (seen under load: the queue looked empty, data followed 5 ms later), so
  // the queue must stay empty for kDrainQuietPeriod: closing the master earlier would drop them.
  auto last_progress = Clock::now();
  int last_pending = -1;
  // Since when the queue has been empty; Clock::time_point::max() while it is not.
  auto empty_since = Clock::time_point::max();
  for (;;) {
    const posix::PollOutcome p = posix::poll_one(pty_slave_.get(), POLLIN, {});
    if (p.ready < 0 && p.error != EINTR) {
      return call_failed(where, "poll(slave, POLLIN)", p.error);
    }
    if (stop_requested(wait)) return DrainEnd::kStopped;
    if (p.ready == 0) {
      const auto now = Clock::now();
      if (empty_since == Clock::time_point::max()) empty_since = now;
      if (now - empty_since >= kDrainQuietPeriod) return DrainEnd::kDrained;
      last_progress = Clock::now();
    } else {
      empty_since = Clock::time_point::max();
      const posix::PendingOutcome queued = posix::pending_input(pty_slave_.get());
      if (queued.error != 0) return call_failed(where, "ioctl(slave, FIONREAD)", queued.error);
      const int pending = queued.bytes;
      if (pending != last_pending) {
        last_pending = pending;
        last_progress = Clock::now();
      } else if (stalled(wait, last_progress)) {
        return Error{where, "the reader took no byte for " + seconds_text(*wait.stall_timeout) +
                                " s (" + std::to_string(pending) + " bytes or more unread)"};
      }
    }
    posix::pause_for(kDrainCheckInterval);
  }
}

}  // namespace gyrogate::calib
