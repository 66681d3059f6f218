#include "gateway/log_throttle.hpp"

#include <algorithm>

namespace gyrogate::gateway {

LogThrottle::Decision LogThrottle::allow(Clock::time_point now) {
  if (started_ && now > last_) {
    tokens_ = std::min(burst_,
                       tokens_ + std::chrono::duration<double>(now - last_).count() * per_second_);
  }
  if (!started_ || now > last_) last_ = now;
  started_ = true;
  if (tokens_ < 1.0) {
    ++suppressed_;
    return {};
  }
  tokens_ -= 1.0;
  Decision d{true, suppressed_};
  suppressed_ = 0;
  return d;
}

}  // namespace gyrogate::gateway
