#include "device/serial/pseudo_terminal.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <fmt/format.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include "device/serial/serial_port.hpp"

namespace dorsa::device {

std::string PseudoTerminal::open(const std::filesystem::path& link,
                                 std::unique_ptr<PseudoTerminal>& pty) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status link_status = fs::symlink_status(link, ec);
  if (fs::exists(link_status)) {
    const bool stale_link = fs::is_symlink(link_status) && !fs::exists(link, ec) &&
                            fs::read_symlink(link, ec).string().starts_with("/dev/pts/");
    if (!stale_link)
      return fmt::format("'{}' exists already; choose another path or remove it", link.string());
    fs::remove(link, ec);
  }
  int master = -1;
  int slave = -1;
  std::array<char, 128> name{};
  if (::openpty(&master, &slave, name.data(), nullptr, nullptr) != 0)
    return fmt::format("cannot open a pseudo-terminal: {}", std::strerror(errno));
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  make_raw_8n1(slave, B115200);
  termios tio{};
  if (::tcgetattr(master, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::tcsetattr(master, TCSANOW, &tio);
  }
  if (::symlink(name.data(), link.c_str()) != 0) {
    const int e = errno;
    ::close(master);
    ::close(slave);
    return fmt::format("cannot create '{}': {}", link.string(), std::strerror(e));
  }
  pty.reset(new PseudoTerminal(master, slave, name.data(), link));
  return {};
}

PseudoTerminal::~PseudoTerminal() {
  receiver_.reset();  // its thread reads master_ until it is joined
  unlink();
  ::close(slave_);
  ::close(master_);
}

void PseudoTerminal::unlink() {
  if (!linked_) return;
  linked_ = false;
  std::error_code ec;
  if (std::filesystem::read_symlink(link_, ec) == slave_path_) std::filesystem::remove(link_, ec);
}

std::ptrdiff_t PseudoTerminal::read_some(std::span<std::uint8_t> out) {
  return receiver_->read_some(out);
}

std::ptrdiff_t PseudoTerminal::write_some(std::span<const std::uint8_t> bytes) {
  for (;;) {
    const ssize_t n = ::write(master_, bytes.data(), bytes.size());
    if (n >= 0) return n;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    return -1;
  }
}

std::uint32_t PseudoTerminal::host_baud() const {
  termios tio{};
  if (::tcgetattr(slave_, &tio) != 0) return 0;
  switch (::cfgetospeed(&tio)) {
    case B9600:
      return 9600;
    case B19200:
      return 19200;
    case B38400:
      return 38400;
    case B57600:
      return 57600;
    case B115200:
      return 115200;
    case B230400:
      return 230400;
    case B460800:
      return 460800;
    case B921600:
      return 921600;
    default:
      return 0;
  }
}

}  // namespace dorsa::device
