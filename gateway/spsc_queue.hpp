// A bounded, lock-free queue between exactly one producer thread and one consumer thread: the
// gateway's hand-overs that must never wait (raw samples from the serial thread to the recording
// writer; prepared data-path changes from the control thread to the serial thread and the old
// objects back).
//
// Contract:
// - try_push() only from the producer thread, try_pop() only from the consumer thread; both
//   are wait-free (two atomic loads and one store, a move of one T, no allocation, no system
//   call). try_push() on a full queue returns false and leaves `value` as it was: the caller
//   drops and counts, or keeps the value for later.
// - A value pushed is popped whole, in order, exactly once.
// - size_approx() may be called from any thread; it is exact only when neither side is active.
// Ownership: the queue owns the values it holds (destroyed with it, on the thread that destroys
// the queue). Not movable or copyable (both threads hold references to it). The slots are
// allocated once, by the constructor.
#pragma once

#include <atomic>
#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace gyrogate::gateway {

template <typename T>
class SpscQueue {
 public:
  // Holds at most `capacity` values (>= 1).
  explicit SpscQueue(std::size_t capacity) : slots_(capacity + 1) {}
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  [[nodiscard]] bool try_push(T& value) noexcept(std::is_nothrow_move_assignable_v<T>) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t next = advance(tail);
    if (next == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (next == head_cache_) return false;
    }
    slots_[tail] = std::move(value);
    tail_.store(next, std::memory_order_release);
    return true;
  }
  [[nodiscard]] bool try_push(T&& value) noexcept(std::is_nothrow_move_assignable_v<T>) {
    return try_push(value);
  }

  [[nodiscard]] bool try_pop(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    out = std::move(slots_[head]);
    slots_[head] = T{};  // the queue keeps nothing that was handed out
    head_.store(advance(head), std::memory_order_release);
    return true;
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return slots_.size() - 1; }
  [[nodiscard]] std::size_t size_approx() const noexcept {
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    return tail >= head ? tail - head : tail + slots_.size() - head;
  }

 private:
  [[nodiscard]] std::size_t advance(std::size_t i) const noexcept {
    return i + 1 == slots_.size() ? 0 : i + 1;
  }

  static constexpr std::size_t kLine = 64;
  std::vector<T> slots_;
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the consumer
  std::size_t tail_cache_ = 0;                       // consumer's copy of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the producer
  std::size_t head_cache_ = 0;                       // producer's copy of head_
};

}  // namespace gyrogate::gateway
