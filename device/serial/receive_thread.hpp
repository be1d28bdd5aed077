// The receiving side of a line, read on a thread of its own into a lock-free ring, so that a
// real-time control thread never enters the tty layer's read path.
//
// Why a thread: a read() of a terminal that finds nothing buffered first waits for the kernel's
// flip-buffer worker (n_tty_read → tty_buffer_flush_work), an ordinary-priority kworker. On a
// loaded machine that wait lasted 130–760 ms for a SCHED_FIFO control thread (strace of
// `dorsa run --device` at load 8, docs/performance.md): a priority inversion that starved the
// master of references until its watchdog stopped the therapy. Here only this thread waits.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <thread>

#include <boost/lockfree/spsc_queue.hpp>

namespace dorsa::device {

class ReceiveThread {
 public:
  /// What a hangup means for the reader.
  enum class OnHangup : std::uint8_t {
    line_gone,  ///< a serial port: the far end is gone (a pulled adapter, a closed pty)
    wait,       ///< a pty's master side: no host at the moment; one may open the slave later
  };

  /// Starts reading `fd` (non-blocking, owned by the caller, open until this is destroyed).
  ReceiveThread(int fd, OnHangup on_hangup);
  ~ReceiveThread();  ///< stops and joins within one poll period (20 ms)
  ReceiveThread(const ReceiveThread&) = delete;
  ReceiveThread& operator=(const ReceiveThread&) = delete;

  /// What has arrived, without a system call: bytes copied, 0 when none, −1 when the line is
  /// gone and everything before that was taken.
  std::ptrdiff_t read_some(std::span<std::uint8_t> out);
  /// Waits up to timeout_ms for something to read (or for the line to go); false on timeout.
  bool wait_readable(int timeout_ms);
  /// Bytes the ring had no room for (its consumer fell 64 KiB behind), lost as on a real line.
  std::uint64_t overflowed_bytes() const { return overflowed_.load(std::memory_order_relaxed); }

 private:
  void run();

  static constexpr std::size_t kRingBytes = 1 << 16;  // 5.7 s of a 115 200-baud line
  int fd_;
  OnHangup on_hangup_;
  boost::lockfree::spsc_queue<std::uint8_t, boost::lockfree::capacity<kRingBytes>> ring_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> gone_{false};
  std::atomic<std::uint64_t> overflowed_{0};
  std::thread thread_;  // last: started once everything above exists
};

}  // namespace dorsa::device
