// A triple buffer: one writer publishes whole values, one reader takes the latest, neither ever
// waits for the other (wait-free, no lock, no data race). The control thread publishes a
// snapshot every tick; the console takes the newest one when it draws, skipping the ones between.
//
// Why not a seqlock: its reader copies while the writer may write, which is a data race in C++'s
// memory model unless every word is an atomic; three buffers cost 2 × sizeof(T) and race nothing.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace dorsa::app::console {

template <class T>
class TripleBuffer {
 public:
  /// The writer's buffer: fill it completely (it holds a value two publishes old), then publish.
  T& back() { return slots_[back_].value; }
  /// Writer: hands the back buffer over as the newest value.
  void publish() {
    back_ = static_cast<std::uint8_t>(middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) &
                                      kIndex);
  }

  /// Reader: takes the newest published value, if one came since the last take.
  bool take() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ =
        static_cast<std::uint8_t>(middle_.exchange(front_, std::memory_order_acq_rel) & kIndex);
    return true;
  }
  /// Reader: the value taken last (a default T before the first).
  const T& front() const { return slots_[front_].value; }

 private:
  static constexpr std::uint8_t kIndex = 3, kFresh = 4;
  struct alignas(64) Slot {  // one cache line apart: no false sharing between the threads
    T value{};
  };
  std::array<Slot, 3> slots_{};
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_ = 0;   // the writer's alone
  std::uint8_t front_ = 2;  // the reader's alone
};

}  // namespace dorsa::app::console
