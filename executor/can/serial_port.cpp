#include "executor/can/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <system_error>
#include <utility>

#include "models/error.hpp"

namespace aakd {
namespace {

struct BaudCode {
  int baud;
  speed_t code;
};

constexpr std::array kBaudRates{
    BaudCode{9600, B9600},       BaudCode{19200, B19200},     BaudCode{38400, B38400},
    BaudCode{57600, B57600},     BaudCode{115200, B115200},   BaudCode{230400, B230400},
    BaudCode{460800, B460800},   BaudCode{500000, B500000},   BaudCode{576000, B576000},
    BaudCode{921600, B921600},   BaudCode{1000000, B1000000}, BaudCode{1500000, B1500000},
    BaudCode{2000000, B2000000}, BaudCode{3000000, B3000000}, BaudCode{4000000, B4000000},
};

speed_t baud_code(int baud, const std::string& path) {
  for (const auto& b : kBaudRates)
    if (b.baud == baud) return b.code;
  std::string list;
  for (const auto& b : kBaudRates) list += (list.empty() ? "" : ", ") + std::to_string(b.baud);
  throw InputError(path + ": unsupported serial baud rate " + std::to_string(baud) + " (expected one of " + list + ")");
}

void make_raw(int fd, speed_t speed, const std::string& name) {
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0)
    throw InputError(name + ": not a serial device or terminal (" + std::strerror(errno) + ")");
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0)
    throw InputError(name + ": cannot configure the serial port (" + std::strerror(errno) + ")");
}

void set_nonblocking(int fd, const std::string& name) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0)
    throw std::system_error(errno, std::generic_category(), name + ": fcntl(O_NONBLOCK)");
}

}  // namespace

SerialPort SerialPort::open(const std::string& path, int baud) {
  const speed_t speed = baud_code(baud, path);
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot open serial port (" + std::strerror(errno) + ")");
  SerialPort port(fd, path);  // closes the descriptor if configuring throws
  make_raw(fd, speed, path);
  return port;
}

SerialPort SerialPort::adopt(int fd, std::string name) {
  AAKD_DEMAND(fd >= 0, "SerialPort::adopt: invalid descriptor");
  SerialPort port(fd, std::move(name));
  set_nonblocking(fd, port.name_);
  return port;
}

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), name_(std::move(other.name_)) {}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    name_ = std::move(other.name_);
  }
  return *this;
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t SerialPort::read_available(std::string& out) {
  constexpr std::size_t kChunk = 512;
  std::size_t total = 0;
  char buffer[kChunk];
  while (true) {
    const ssize_t n = ::read(fd_, buffer, kChunk);
    if (n > 0) {
      out.append(buffer, static_cast<std::size_t>(n));
      total += static_cast<std::size_t>(n);
      if (static_cast<std::size_t>(n) < kChunk) return total;
      continue;
    }
    if (n == 0) return total;  // no data on a non-blocking tty
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return total;
    throw std::system_error(errno, std::generic_category(), name_ + ": read");
  }
}

bool SerialPort::wait_readable(std::chrono::microseconds timeout) const {
  pollfd p{fd_, POLLIN, 0};
  const int ms = static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(timeout).count());
  const int r = ::poll(&p, 1, ms);
  if (r < 0 && errno != EINTR) throw std::system_error(errno, std::generic_category(), name_ + ": poll");
  return r > 0;
}

std::size_t SerialPort::write_some(std::string_view data) {
  std::size_t total = 0;
  while (total < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + total, data.size() - total);
    if (n > 0) {
      total += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return total;
    throw std::system_error(errno, std::generic_category(), name_ + ": write");
  }
  return total;
}

PseudoTerminal open_pseudo_terminal() {
  int master = -1;
  int slave = -1;
  termios raw{};
  ::cfmakeraw(&raw);
  raw.c_cflag |= CLOCAL | CREAD;
  if (::openpty(&master, &slave, nullptr, &raw, nullptr) != 0)
    throw std::system_error(errno, std::generic_category(), "openpty");
  char path[128] = {};
  if (::ttyname_r(slave, path, sizeof path) != 0) {
    const int e = errno;
    ::close(master);
    ::close(slave);
    throw std::system_error(e, std::generic_category(), "ttyname_r");
  }
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  return PseudoTerminal{SerialPort::adopt(master, std::string("pty-master:") + path),
                        SerialPort::adopt(slave, path), path};
}

}  // namespace aakd
