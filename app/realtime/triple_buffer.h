// A lock-free triple buffer: one writer publishes whole values at its rate, one reader takes the
// newest at its own, neither ever waits for the other (the sim thread at 1 kHz, the render
// thread at 60 Hz). Three slots: the writer's back, the reader's front and a middle one they
// swap with through one atomic byte (index and a "new" bit). The reader never sees a torn value
// and the writer never blocks, whatever the reader does (DESIGN.md, Threads).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

namespace app::rt {

template <class T>
class TripleBuffer {
 public:
  TripleBuffer() : slots_(new T[3]) {}
  /// Before the threads start: `f` on each of the three slots (sizing them, so that writes later
  /// reuse their storage).
  template <class F>
  void Prepare(F&& f) {
    for (int i = 0; i < 3; ++i) f(slots_[i]);
  }
  /// The value the writer fills (valid until Publish).
  T& back() { return slots_[back_]; }
  /// Makes back() the newest value; the writer gets another slot to fill.
  void Publish() {
    const uint8_t old = middle_.exchange(static_cast<uint8_t>(back_ | kNew), std::memory_order_acq_rel);
    back_ = old & kIndex;
  }
  /// True when a value newer than front() was published; it becomes front().
  bool Update() {
    if (!(middle_.load(std::memory_order_relaxed) & kNew)) return false;
    const uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndex;
    return true;
  }
  /// The reader's value (the newest at the last Update).
  const T& front() const { return slots_[front_]; }

 private:
  static constexpr uint8_t kIndex = 3, kNew = 4;
  std::unique_ptr<T[]> slots_;
  uint8_t back_ = 0, front_ = 1;
  std::atomic<uint8_t> middle_{2};
};

}  // namespace app::rt
