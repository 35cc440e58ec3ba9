#pragma once
/// A serial device or pseudo-terminal opened in raw, non-blocking mode (the byte pipe under SLCAN).
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

namespace aakd {

class SerialPort {
 public:
  /// Opens `path` (e.g. /dev/ttyACM0, /dev/pts/3) raw (termios cfmakeraw, 8N1, no flow control) at `baud` bit/s.
  /// Throws InputError naming the path for a missing device, no permission, not a terminal or an unsupported baud.
  static SerialPort open(const std::string& path, int baud);
  /// Takes ownership of an open descriptor (a pty master, one end of a socketpair) and makes it non-blocking.
  static SerialPort adopt(int fd, std::string name);

  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  int fd() const { return fd_; }
  const std::string& name() const { return name_; }

  /// Appends whatever bytes are available now to `out`, without blocking; returns how many.
  /// Throws std::system_error when the device has failed or hung up (EIO: adapter unplugged, pty peer gone).
  std::size_t read_available(std::string& out);
  /// Waits until input is available or `timeout` passes; true when readable.
  bool wait_readable(std::chrono::microseconds timeout) const;
  /// Writes as much of `data` as the device takes now, without blocking; returns how many bytes.
  std::size_t write_some(std::string_view data);

 private:
  SerialPort(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  int fd_ = -1;
  std::string name_;
};

/// A pseudo-terminal pair for an emulated adapter: the emulator speaks on `master`, a client (python-can, slcand, our
/// SlcanHost) opens `slave_path`. The slave is opened raw here and kept open, so clients may come and go without the
/// master seeing a hang-up.
struct PseudoTerminal {
  SerialPort master;
  SerialPort slave_keeper;  ///< held open only so the pair stays connected; do not read from it
  std::string slave_path;   ///< e.g. /dev/pts/7
};

/// Creates a raw pseudo-terminal pair. Throws std::system_error when the system has none left.
PseudoTerminal open_pseudo_terminal();

}  // namespace aakd
