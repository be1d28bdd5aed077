#include "device/serial/receive_thread.hpp"

#include <array>
#include <cerrno>
#include <chrono>

#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

namespace dorsa::device {

ReceiveThread::ReceiveThread(int fd, OnHangup on_hangup) : fd_(fd), on_hangup_(on_hangup) {
  // The reader takes no signal: they stay with the threads that wait for them (dorsa's
  // SignalWatch, master-sim's tick). Blocked around the start so the new thread inherits it.
  sigset_t all, previous;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, &previous);
  thread_ = std::thread([this] { run(); });
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

ReceiveThread::~ReceiveThread() {
  stop_.store(true, std::memory_order_release);
  thread_.join();
}

void ReceiveThread::run() {
  std::array<std::uint8_t, 512> chunk{};
  const auto rest = [] { ::usleep(10'000); };  // a hung-up pty polls ready at once: no spinning
  while (!stop_.load(std::memory_order_acquire)) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;  // timeout, or EINTR
    if ((p.revents & POLLIN) == 0) {
      if (on_hangup_ == OnHangup::line_gone) break;
      rest();
      continue;
    }
    const ssize_t n = ::read(fd_, chunk.data(), chunk.size());
    if (n > 0) {
      const std::size_t pushed = ring_.push(chunk.data(), static_cast<std::size_t>(n));
      if (pushed < static_cast<std::size_t>(n))
        overflowed_.fetch_add(static_cast<std::size_t>(n) - pushed, std::memory_order_relaxed);
      continue;
    }
    if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    // 0 with POLLIN, or EIO: the far end hung up.
    if (on_hangup_ == OnHangup::line_gone) break;
    rest();
  }
  gone_.store(true, std::memory_order_release);
}

std::ptrdiff_t ReceiveThread::read_some(std::span<std::uint8_t> out) {
  if (const std::size_t n = ring_.pop(out.data(), out.size()); n > 0)
    return static_cast<std::ptrdiff_t>(n);
  // Gone is set after the last push: looked at first, then the ring once more, no byte is lost.
  if (!gone_.load(std::memory_order_acquire) || stop_.load(std::memory_order_relaxed)) return 0;
  const std::size_t last = ring_.pop(out.data(), out.size());
  return last > 0 ? static_cast<std::ptrdiff_t>(last) : -1;
}

bool ReceiveThread::wait_readable(int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    if (ring_.read_available() > 0 || gone_.load(std::memory_order_acquire)) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    ::usleep(1'000);
  }
}

}  // namespace dorsa::device
