// The emulated master's end of the line: a pseudo-terminal (openpty) whose slave side a symlink
// makes look like a serial device to dorsa. The link is removed when this goes (and only if it
// still points at this terminal).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "device/serial/receive_thread.hpp"

namespace dorsa::device {

class PseudoTerminal {
 public:
  /// Opens a pseudo-terminal, raw 8N1, and links `link` to its slave side. Refuses a `link` that
  /// exists, unless it is a symlink to a terminal that is gone (left by a killed emulator).
  static std::string open(const std::filesystem::path& link, std::unique_ptr<PseudoTerminal>& pty);

  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  /// Non-blocking, no system call; as SerialPort's (never −1: a host may come back).
  std::ptrdiff_t read_some(std::span<std::uint8_t> out);
  std::ptrdiff_t write_some(std::span<const std::uint8_t> bytes);
  /// The baud rate the host set on its side (a pseudo-terminal carries it without using it).
  std::uint32_t host_baud() const;

  const std::filesystem::path& slave_path() const { return slave_path_; }
  const std::filesystem::path& link() const { return link_; }
  /// Removes the link now (for a signal's orderly exit); idempotent.
  void unlink();

 private:
  PseudoTerminal(int master, int slave, std::filesystem::path slave_path,
                 std::filesystem::path link)
      : master_(master),
        slave_(slave),
        slave_path_(std::move(slave_path)),
        link_(std::move(link)),
        receiver_(std::make_unique<ReceiveThread>(master, ReceiveThread::OnHangup::wait)) {}
  int master_;
  int slave_;  ///< kept open so the master side never reads EIO between two hosts
  std::filesystem::path slave_path_;
  std::filesystem::path link_;
  bool linked_ = true;
  std::unique_ptr<ReceiveThread> receiver_;  ///< the only reader of master_ (the emulator's tick
                                             ///< is real-time too)
};

}  // namespace dorsa::device
