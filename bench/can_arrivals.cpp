#include "bench/can_arrivals.hpp"

#include <linux/can.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <array>
#include <chrono>
#include <cstring>

#include "bench/clock_ns.hpp"

namespace gyrogate::bench {

namespace {
constexpr int kReceiveBufferBytes = 8 << 20;
constexpr int kCounterDataByte = 6;
}  // namespace

Expected<std::unique_ptr<CanArrivals>> CanArrivals::start(const std::string& ifname,
                                                          std::uint32_t can_id,
                                                          std::size_t capacity,
                                                          ArrivalStamp stamp) {
  gateway::CanSocketOptions o;
  o.non_blocking = stamp == ArrivalStamp::kKernel;
  o.filters = std::vector<gateway::CanFilter>{{can_id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  o.report_drops = true;
  o.receive_timestamps = stamp == ArrivalStamp::kKernel;
  o.receive_buffer_bytes = kReceiveBufferBytes;
  auto s = gateway::CanSocket::open(ifname, o);
  if (!s) return s.error();
  timeval timeout{0, 50'000};
  if (::setsockopt(s.value().fd(), SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout) != 0) {
    return Error{"CAN reader on " + ifname, "setsockopt(SO_RCVTIMEO) failed"};
  }
  std::unique_ptr<CanArrivals> r(new CanArrivals(std::move(s).value(), capacity));
  if (stamp == ArrivalStamp::kKernel) {
    r->thread_ = std::thread([p = r.get()] { p->loop_kernel(); });
  } else {
    r->thread_ = std::thread([p = r.get()] { p->loop_user(); });
  }
  return r;
}

CanArrivals::CanArrivals(gateway::CanSocket socket, std::size_t capacity)
    : socket_(std::move(socket)), capacity_(capacity) {
  arrivals_.reserve(capacity);
}

CanArrivals::~CanArrivals() { stop(); }

void CanArrivals::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void CanArrivals::keep(std::int64_t at_ns, std::uint8_t counter) {
  if (arrivals_.size() < capacity_) arrivals_.push_back({at_ns, counter});
  received_.fetch_add(1, std::memory_order_relaxed);
}

void CanArrivals::loop_user() {
  while (!stop_) {
    can_frame f{};
    const gateway::ReceiveResult r = socket_.receive(f);
    const std::int64_t at = monotonic_ns();
    if (!r.ok()) continue;  // the 50 ms timeout (kWouldBlock), or an error: look at stop_
    if (r.dropped_frames_total) drops_ = *r.dropped_frames_total;
    keep(at, f.data[kCounterDataByte]);
  }
}

void CanArrivals::loop_kernel() {
  constexpr int kBatch = 64;
  constexpr std::size_t kControlBytes =
      CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64;
  std::array<can_frame, kBatch> frames{};
  std::array<iovec, kBatch> iov{};
  std::array<std::array<unsigned char, kControlBytes>, kBatch> control{};
  std::array<mmsghdr, kBatch> messages{};
  for (bool last = false; !last;) {
    last = stop_;  // one more drain after stop()
    for (;;) {
      for (int i = 0; i < kBatch; ++i) {
        iov[i] = {&frames[i], sizeof(can_frame)};
        messages[i] = {};
        messages[i].msg_hdr.msg_iov = &iov[i];
        messages[i].msg_hdr.msg_iovlen = 1;
        messages[i].msg_hdr.msg_control = control[i].data();
        messages[i].msg_hdr.msg_controllen = control[i].size();
      }
      const int n = ::recvmmsg(socket_.fd(), messages.data(), kBatch, MSG_DONTWAIT, nullptr);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        msghdr& m = messages[i].msg_hdr;
        std::int64_t at = 0;
        for (cmsghdr* c = CMSG_FIRSTHDR(&m); c != nullptr; c = CMSG_NXTHDR(&m, c)) {
          if (c->cmsg_level != SOL_SOCKET) continue;
          if (c->cmsg_type == SCM_TIMESTAMPNS) {
            timespec ts{};
            std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
            at = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
          } else if (c->cmsg_type == SO_RXQ_OVFL) {
            std::memcpy(&drops_, CMSG_DATA(c), sizeof drops_);
          }
        }
        keep(at, frames[i].data[kCounterDataByte]);
      }
      if (n < kBatch) break;
    }
    if (!last) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

LatencyMatch match_arrivals(std::span<const std::int64_t> written_ns,
                            std::span<const Arrival> arrivals) {
  LatencyMatch m;
  m.latencies_ns.reserve(arrivals.size());
  std::size_t next = 0;
  for (const Arrival& a : arrivals) {
    const std::size_t j =
        next + static_cast<std::uint8_t>(a.counter - static_cast<std::uint8_t>(next));
    if (j >= written_ns.size()) {
      ++m.unexpected;
      continue;
    }
    const std::int64_t latency = a.at_ns - written_ns[j];
    if (latency < 0) ++m.negative;
    m.latencies_ns.push_back(latency);
    ++m.matched;
    next = j + 1;
  }
  m.missing = written_ns.size() - m.matched;
  return m;
}

}  // namespace gyrogate::bench
