// The host's end of the RS-232 line: a tty opened raw 8N1 at a chosen baud (termios), held
// exclusively (TIOCEXCL and flock, the way modem tools agree on a port), read and written without
// blocking so that the control thread never waits on the line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "device/serial/receive_thread.hpp"

namespace dorsa::device {

enum class PortError : std::uint8_t {
  none,
  missing,           ///< no such file (or a dangling link: the emulator is gone)
  not_a_tty,         ///< a file that is not a terminal device
  busy,              ///< another program holds the port
  permission,        ///< not allowed to open it (the dialout group)
  unsupported_baud,  ///< not one of the standard rates
  io,                ///< anything else the system said
};

struct PortStatus {
  PortError error = PortError::none;
  std::string message;  ///< "'/dev/ttyUSB0': no such device" — says where and why
  bool ok() const { return error == PortError::none; }
};

class SerialPort {
 public:
  /// Opens `path` raw 8N1 at `baud`, without flow control, and takes it exclusively.
  static PortStatus open(const std::filesystem::path& path, std::uint32_t baud,
                         std::unique_ptr<SerialPort>& port);

  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// What is there to read, without waiting and without a system call (a ReceiveThread reads
  /// the line): bytes read, 0 when none, −1 when the line is gone (the far end closed a
  /// pseudo-terminal, a USB adapter was pulled).
  std::ptrdiff_t read_some(std::span<std::uint8_t> out);
  /// Writes what the line takes now: bytes written (maybe fewer), −1 when the line is gone.
  std::ptrdiff_t write_some(std::span<const std::uint8_t> bytes);
  /// Waits up to timeout_ms for something to read; false on timeout.
  bool wait_readable(int timeout_ms);

  const std::filesystem::path& path() const { return path_; }
  std::uint32_t baud() const { return baud_; }

 private:
  SerialPort(int fd, std::filesystem::path path, std::uint32_t baud)
      : fd_(fd),
        path_(std::move(path)),
        baud_(baud),
        receiver_(std::make_unique<ReceiveThread>(fd, ReceiveThread::OnHangup::line_gone)) {}
  int fd_;
  std::filesystem::path path_;
  std::uint32_t baud_;
  std::unique_ptr<ReceiveThread> receiver_;  ///< the only reader of fd_
};

/// termios speed for a baud rate, or 0 when it is not a standard one.
unsigned baud_constant(std::uint32_t baud);

/// Puts a terminal into raw 8N1 at `speed` (a termios constant). False with errno on failure.
bool make_raw_8n1(int fd, unsigned speed);

}  // namespace dorsa::device
