// A single-writer, many-reader sequence lock holding one value of a trivially copyable type: the
// gateway's threads publish the latest values without ever waiting, readers (the Modbus
// thread) take a consistent copy without ever blocking the writer.
//
// Contract:
// - Exactly one thread calls store() (or several, if the caller serialises them).
// - Any number of threads call load() at any time. load() returns a copy that some store()
//   wrote whole: never a mix of two stores. It retries while a store is in progress, so a reader
//   can be delayed by a writer that stores very often, but the writer is never delayed by
//   readers (no lock, no allocation, no system call). A reader that keeps finding a store in
//   progress yields its CPU (after kSpinsBeforeYield attempts): on one CPU (a User-Mode Linux
//   guest, a single-core board) a writer preempted in the middle of a store can finish only
//   when the reader stops spinning.
// - The value is copied 64-bit word by word through relaxed atomics, so there is no data race
//   in the C++ memory model (ThreadSanitizer has nothing to report) and no torn word.
// - stores() counts the constructor's store too.
//
// Move: not movable or copyable (readers hold references to it).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <thread>
#include <type_traits>

namespace gyrogate::gateway {

template <typename T>
requires std::is_trivially_copyable_v<T> && std::is_default_constructible_v<T>
class Seqlock {
 public:
  Seqlock() { store(T{}); }
  explicit Seqlock(const T& initial) { store(initial); }
  Seqlock(const Seqlock&) = delete;
  Seqlock& operator=(const Seqlock&) = delete;

  // Publishes `value`. Single writer; wait-free.
  void store(const T& value) noexcept {
    std::array<Word, kWords> words{};
    std::memcpy(words.data(), &value, sizeof(T));
    const std::uint64_t seq = sequence_.load(std::memory_order_relaxed);
    sequence_.store(seq + 1, std::memory_order_relaxed);  // odd: a store is in progress
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) data_[i].store(words[i], std::memory_order_relaxed);
    sequence_.store(seq + 2, std::memory_order_release);  // even: complete
  }

  // A copy of the value of the latest completed store().
  [[nodiscard]] T load() const noexcept {
    std::array<Word, kWords> words{};
    for (unsigned attempt = 1;; ++attempt) {
      if (attempt % kSpinsBeforeYield == 0) std::this_thread::yield();
      const std::uint64_t before = sequence_.load(std::memory_order_acquire);
      if ((before & 1U) != 0) continue;
      for (std::size_t i = 0; i < kWords; ++i) words[i] = data_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == before) break;
    }
    T value;
    std::memcpy(static_cast<void*>(&value), words.data(), sizeof(T));
    return value;
  }

  // Number of completed stores (for tests and diagnostics).
  [[nodiscard]] std::uint64_t stores() const noexcept {
    return sequence_.load(std::memory_order_acquire) / 2;
  }

 private:
  using Word = std::uint64_t;
  static constexpr unsigned kSpinsBeforeYield = 64;
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(Word) - 1) / sizeof(Word);

  std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<Word>, kWords> data_{};
};

}  // namespace gyrogate::gateway
