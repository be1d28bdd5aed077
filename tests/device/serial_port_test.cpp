// The serial port and the pseudo-terminal on the real kernel objects: errors that say where and
// why for a missing device, a file that is not a terminal, a busy or forbidden one; bytes both
// ways through a real pseudo-terminal; the emulator's link made and removed.
#include "device/serial/serial_port.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "device/serial/pseudo_terminal.hpp"

namespace dorsa::device {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("dorsa-port-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  return p;
}

TEST(SerialPort, MissingDeviceSaysSo) {
  std::unique_ptr<SerialPort> port;
  const PortStatus s = SerialPort::open("/dev/ttyDORSA-none", 115200, port);
  EXPECT_EQ(s.error, PortError::missing);
  EXPECT_NE(s.message.find("/dev/ttyDORSA-none"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("no such device"), std::string::npos) << s.message;
  EXPECT_FALSE(port);
}

TEST(SerialPort, RegularFileIsNotATerminal) {
  const fs::path file = scratch("plain");
  std::ofstream(file) << "not a tty";
  std::unique_ptr<SerialPort> port;
  const PortStatus s = SerialPort::open(file, 115200, port);
  EXPECT_EQ(s.error, PortError::not_a_tty);
  EXPECT_NE(s.message.find("not a serial device"), std::string::npos) << s.message;
}

TEST(SerialPort, NonStandardBaudIsRefused) {
  std::unique_ptr<SerialPort> port;
  const PortStatus s = SerialPort::open("/dev/null", 12345, port);
  EXPECT_EQ(s.error, PortError::unsupported_baud);
  EXPECT_NE(s.message.find("12345"), std::string::npos);
}

TEST(SerialPort, PermissionDeniedNamesTheGroup) {
  if (::geteuid() == 0) GTEST_SKIP() << "root opens any file: permission cannot be denied";
  const fs::path link = scratch("forbidden");
  std::unique_ptr<PseudoTerminal> pty;
  ASSERT_EQ(PseudoTerminal::open(link, pty), "");
  ASSERT_EQ(::chmod(pty->slave_path().c_str(), 0), 0);
  std::unique_ptr<SerialPort> port;
  const PortStatus s = SerialPort::open(link, 115200, port);
  EXPECT_EQ(s.error, PortError::permission);
  EXPECT_NE(s.message.find("dialout"), std::string::npos) << s.message;
}

TEST(SerialPort, ASecondOpenFindsItBusy) {
  const fs::path link = scratch("busy");
  std::unique_ptr<PseudoTerminal> pty;
  ASSERT_EQ(PseudoTerminal::open(link, pty), "");
  std::unique_ptr<SerialPort> first;
  ASSERT_TRUE(SerialPort::open(link, 115200, first).ok());
  std::unique_ptr<SerialPort> second;
  const PortStatus s = SerialPort::open(link, 115200, second);
  EXPECT_EQ(s.error, PortError::busy) << s.message;
  EXPECT_NE(s.message.find("busy"), std::string::npos) << s.message;
  first.reset();
  EXPECT_TRUE(SerialPort::open(link, 115200, second).ok());  // free again once closed
}

TEST(PseudoTerminal, CarriesBytesBothWaysAndRemovesItsLink) {
  const fs::path link = scratch("line");
  std::unique_ptr<PseudoTerminal> pty;
  ASSERT_EQ(PseudoTerminal::open(link, pty), "");
  ASSERT_TRUE(fs::is_symlink(link));
  std::unique_ptr<SerialPort> port;
  ASSERT_TRUE(SerialPort::open(link, 57600, port).ok());
  EXPECT_EQ(pty->host_baud(), 57600u);

  // Every byte value, including the ones a cooked terminal would eat (^C, ^S, CR, 0).
  std::array<std::uint8_t, 256> all{};
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(port->write_some(all), 256);
  std::array<std::uint8_t, 512> got{};
  std::size_t n = 0;
  for (int tries = 0; tries < 100 && n < 256; ++tries) {
    const std::ptrdiff_t r = pty->read_some({got.data() + n, got.size() - n});
    if (r > 0) n += static_cast<std::size_t>(r);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(n, 256u);
  EXPECT_TRUE(std::equal(all.begin(), all.end(), got.begin()));

  ASSERT_EQ(pty->write_some(all), 256);
  n = 0;
  for (int tries = 0; tries < 100 && n < 256; ++tries) {
    port->wait_readable(10);
    const std::ptrdiff_t r = port->read_some({got.data() + n, got.size() - n});
    if (r > 0) n += static_cast<std::size_t>(r);
  }
  ASSERT_EQ(n, 256u);
  EXPECT_TRUE(std::equal(all.begin(), all.end(), got.begin()));

  port.reset();
  pty.reset();
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
}

TEST(PseudoTerminal, RefusesAnExistingPathButReplacesAStaleLink) {
  const fs::path taken = scratch("taken");
  std::ofstream(taken) << "mine";
  std::unique_ptr<PseudoTerminal> pty;
  const std::string e = PseudoTerminal::open(taken, pty);
  EXPECT_NE(e.find("exists"), std::string::npos) << e;
  EXPECT_TRUE(fs::is_regular_file(taken));

  const fs::path stale = scratch("stale");
  fs::create_symlink("/dev/pts/987654", stale);  // left by a killed emulator
  EXPECT_EQ(PseudoTerminal::open(stale, pty), "");
  EXPECT_EQ(fs::read_symlink(stale), pty->slave_path());
}

TEST(SerialPort, FarEndGoneReadsAsLineGone) {
  const fs::path link = scratch("hangup");
  std::unique_ptr<PseudoTerminal> pty;
  ASSERT_EQ(PseudoTerminal::open(link, pty), "");
  std::unique_ptr<SerialPort> port;
  ASSERT_TRUE(SerialPort::open(link, 115200, port).ok());
  // What the master sent before it went is all read first, then the line reads as gone.
  const std::array<std::uint8_t, 5> last{1, 2, 3, 4, 5};
  ASSERT_EQ(pty->write_some(last), 5);
  pty.reset();  // the master side closes: a pulled cable on a USB adapter looks the same
  std::array<std::uint8_t, 16> buf{};
  std::size_t got = 0;
  std::ptrdiff_t r = 0;
  // The port's reader thread sees the hangup within its poll period (20 ms).
  for (int tries = 0; tries < 200 && r >= 0; ++tries) {
    port->wait_readable(10);
    r = port->read_some({buf.data() + got, buf.size() - got});
    if (r > 0) got += static_cast<std::size_t>(r);
  }
  EXPECT_EQ(got, 5u);
  EXPECT_TRUE(std::equal(last.begin(), last.end(), buf.begin()));
  EXPECT_EQ(r, -1);
  EXPECT_EQ(port->read_some(buf), -1) << "gone stays gone";
}

}  // namespace
}  // namespace dorsa::device
