#include "device/serial/serial_port.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

namespace dorsa::device {

unsigned baud_constant(std::uint32_t baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      return 0;
  }
}

bool make_raw_8n1(int fd, unsigned speed) {
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return false;
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) return false;
  return ::tcsetattr(fd, TCSANOW, &tio) == 0;
}

PortStatus SerialPort::open(const std::filesystem::path& path, std::uint32_t baud,
                            std::unique_ptr<SerialPort>& port) {
  const std::string where = fmt::format("'{}'", path.string());
  const unsigned speed = baud_constant(baud);
  if (speed == 0)
    return {PortError::unsupported_baud,
            fmt::format("{} baud is not a standard rate (9600, 19200, 38400, 57600, 115200, "
                        "230400, 460800, 921600)",
                        baud)};
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    switch (e) {
      case ENOENT:
      case ENXIO:
      case ENODEV:
        return {
            PortError::missing,
            fmt::format("{}: no such device (is the orthosis connected and switched on?)", where)};
      case EACCES:
      case EPERM:
        return {PortError::permission,
                fmt::format("{}: permission denied (the user needs read and write access, "
                            "usually the 'dialout' group)",
                            where)};
      case EBUSY:
        return {PortError::busy, fmt::format("{}: busy, another program holds it", where)};
      default:
        return {PortError::io, fmt::format("{}: {}", where, std::strerror(e))};
    }
  }
  if (!::isatty(fd)) {
    ::close(fd);
    return {PortError::not_a_tty, fmt::format("{}: not a serial device (not a terminal)", where)};
  }
  // flock is how serial tools (and two dorsa's) keep off each other's port; TIOCEXCL makes the
  // kernel refuse any further open() by an ordinary user while we hold it.
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return {PortError::busy, fmt::format("{}: busy, another program holds it", where)};
  }
  ::ioctl(fd, TIOCEXCL);
  if (!make_raw_8n1(fd, speed)) {
    const int e = errno;
    ::close(fd);
    return {PortError::io,
            fmt::format("{}: cannot set raw 8N1 at {} baud: {}", where, baud, std::strerror(e))};
  }
  ::tcflush(fd, TCIOFLUSH);
  port.reset(new SerialPort(fd, path, baud));
  return {};
}

SerialPort::~SerialPort() {
  receiver_.reset();  // its thread reads fd_ until it is joined
  ::ioctl(fd_, TIOCNXCL);
  ::close(fd_);
}

std::ptrdiff_t SerialPort::read_some(std::span<std::uint8_t> out) {
  return receiver_->read_some(out);
}

std::ptrdiff_t SerialPort::write_some(std::span<const std::uint8_t> bytes) {
  for (;;) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n >= 0) return n;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    return -1;
  }
}

bool SerialPort::wait_readable(int timeout_ms) {
  return receiver_->wait_readable(timeout_ms);
}

}  // namespace dorsa::device
