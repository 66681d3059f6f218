#include "gateway/path_handover.hpp"

namespace gyrogate::gateway {

PathHandover::PathHandover(std::size_t slots)
    : slots_(slots), to_serial_(slots), from_serial_(slots) {}

PathCommand& PathHandover::pending() {
  if (!pending_) pending_ = std::make_unique<PathCommand>();
  return *pending_;
}

bool PathHandover::push() {
  collect();
  if (!pending_ || in_flight_ >= slots_) return false;
  if (!to_serial_.try_push(pending_)) return false;
  pending_.reset();
  ++in_flight_;
  return true;
}

void PathHandover::collect() {
  CommandPtr c;
  while (from_serial_.try_pop(c)) {
    c.reset();
    --in_flight_;
  }
}

}  // namespace gyrogate::gateway
