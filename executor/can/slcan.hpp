#pragma once
/// SLCAN, the Lawicel ASCII protocol USB-CAN adapters speak over a serial port (CANable, CANtact, CANUSB, …), in both
/// roles: SlcanHost talks to an adapter; SlcanDevice pretends to be one (for the motor emulator, so python-can,
/// slcand or our own host can be pointed at a pty). Syntax: ../shared/reference/can-protocol.md §9–11, docs/can.md.
///
///   auto bus = SlcanHost::open("/dev/ttyACM0", {.bitrate = 1'000'000});   // sends C, S8, O and checks the answer
///   bus->send(frame);  auto reply = bus->receive(std::chrono::microseconds(500));
///
/// Parsing is incremental and robust: lines may arrive split over reads; malformed or overlong lines are counted in
/// statistics().garbage and skipped; a BEL reply counts as an error.
#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <ostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "executor/can/serial_port.hpp"
#include "executor/can/transport.hpp"

namespace aakd {

// ---- the syntax, usable without I/O ----

inline constexpr char kSlcanOk = '\r';     ///< ends every line; alone it is the "OK" reply
inline constexpr char kSlcanError = '\a';  ///< BEL: the error reply
/// Longest valid line without its terminator: 'T', 8 id digits, DLC, 16 data digits, 4 timestamp digits.
inline constexpr std::size_t kSlcanMaxLineLength = 30;
/// SLCAN timestamps count milliseconds modulo this.
inline constexpr std::uint32_t kSlcanTimestampWrap_ms = 60000;

/// A line's text, at most kSlcanMaxLineLength characters and its terminator, stored in place: formatting and
/// splitting the 500 Hz loop's frames allocates nothing (a std::string keeps 15 characters inline; frames have 21+).
class SlcanText {
 public:
  static constexpr std::size_t kCapacity = kSlcanMaxLineLength + 1;
  /// Appends c; false (nothing appended) when full.
  bool push_back(char c) {
    if (size_ == kCapacity) return false;
    chars_[size_++] = c;
    return true;
  }
  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::string_view view() const { return {chars_.data(), size_}; }
  operator std::string_view() const { return view(); }  // NOLINT: a text is used where a view is
  friend bool operator==(const SlcanText& a, std::string_view b) { return a.view() == b; }
  friend std::ostream& operator<<(std::ostream& os, const SlcanText& t) { return os << t.view(); }

 private:
  std::array<char, kCapacity> chars_{};
  std::size_t size_ = 0;
};

/// "t00188A3C7C00A3199954\r" (uppercase hex; `timestamp_ms` appends 4 digits, modulo kSlcanTimestampWrap_ms).
SlcanText slcan_format_frame(const CanFrame& frame, std::optional<std::uint32_t> timestamp_ms = std::nullopt);
/// Parses one t/T/r/R line (without terminator). `allow_timestamp` accepts 4 trailing hex digits (adapter → host).
/// Nullopt for anything malformed: wrong length, non-hex digit, id out of range, DLC > 8.
std::optional<CanFrame> slcan_parse_frame(std::string_view line, bool allow_timestamp);

/// Lawicel 'Sn' code for a CAN bit rate (S0 10k … S8 1M; S7 is 800k). Throws InputError listing the valid rates.
int slcan_bitrate_code(int bitrate);
/// The bit rate of an 'Sn' code; nullopt for unknown codes. Accepts python-can's non-standard S9 (83.3k).
std::optional<int> slcan_bitrate_of_code(int code);

/// One line as received: its text and the byte that ended it.
struct SlcanLine {
  SlcanText text;
  char terminator = kSlcanOk;  ///< kSlcanOk or kSlcanError
  bool overlong = false;       ///< longer than kSlcanMaxLineLength: text is cut, the line is garbage
};

/// Splits a byte stream into lines ended by CR or BEL. Line feeds are ignored (some tools send CR LF). A line longer
/// than kSlcanMaxLineLength is returned once, marked overlong, when its terminator arrives; its excess is dropped.
class SlcanLineSplitter {
 public:
  SlcanLineSplitter() { lines_.reserve(kLineCapacity); }
  void feed(std::string_view bytes);
  std::optional<SlcanLine> next();
  /// Bytes held in an unfinished line.
  std::size_t pending() const { return current_.size(); }

  /// Complete lines held without allocating (a 500 Hz tick brings one reply per motor, 20-odd lines); more grow it.
  static constexpr std::size_t kLineCapacity = 256;

 private:
  std::vector<SlcanLine> lines_;  // a queue: lines_[next_] is the oldest unread
  std::size_t next_ = 0;
  SlcanText current_;
  bool current_overlong_ = false;
};

// ---- the channel both roles share ----

/// A serial port with line splitting and a bounded output buffer (output the device did not take yet is retried on
/// the next call instead of blocking).
class SlcanChannel {
 public:
  explicit SlcanChannel(SerialPort port) : port_(std::move(port)) {
    output_.reserve(kMaxPendingOutput + SlcanText::kCapacity);
    read_buffer_.reserve(kReadBufferReserve);
  }
  /// Queues text; false when the output buffer already holds more than kMaxPendingOutput bytes (nothing queued).
  bool write(std::string_view text);
  /// The next complete line, reading the port for at most `timeout`.
  std::optional<SlcanLine> next_line(std::chrono::microseconds timeout);
  const SerialPort& port() const { return port_; }

  static constexpr std::size_t kMaxPendingOutput = 4096;  ///< bytes (about 130 frames)
  static constexpr std::size_t kReadBufferReserve = 4096;  ///< bytes read from the port at once without allocating

 private:
  void flush();
  SerialPort port_;
  SlcanLineSplitter splitter_;
  std::string output_;
  std::string read_buffer_;  // the last read's bytes
};

// ---- host role: we talk to an adapter ----

struct SlcanHostOptions {
  int bitrate = 1'000'000;     ///< CAN bit rate, sent as 'Sn'; 1 Mbit/s for SPIne and the Katz drivers
  int serial_baud = 115200;    ///< UART speed; ignored by USB CDC adapters and ptys
  std::chrono::milliseconds open_timeout{500};  ///< wait for the adapter's answer to S and O
  /// False for a peer that never answers commands (python-can on the other end of a pty): C, S and O are sent and
  /// not checked.
  bool require_open_ack = true;
};

class SlcanHost final : public CanTransport {
 public:
  /// Opens the serial device and the CAN channel (C, Sn, O). Throws InputError when the device is missing, when the
  /// adapter answers BEL, or (require_open_ack) when it does not answer within open_timeout.
  static std::unique_ptr<SlcanHost> open(const std::string& device_path, const SlcanHostOptions& options = {});
  /// The same over an already open port.
  SlcanHost(SerialPort port, const SlcanHostOptions& options);
  /// Closes the channel (C), best effort.
  ~SlcanHost() override;

  bool send(const CanFrame& frame) override;
  /// The next frame pushed by the adapter. Acknowledgements (CR, z, Z) and status replies are consumed on the way.
  std::optional<CanFrame> receive(std::chrono::microseconds timeout) override;
  std::string name() const override { return "slcan:" + channel_.port().name(); }
  int wait_descriptor() const override { return channel_.port().fd(); }

  /// The last 'F' status byte the adapter reported (request one with request_status()).
  std::optional<std::uint8_t> last_status() const { return last_status_; }
  void request_status();

 private:
  /// Sends one command and waits for its CR or BEL (frames arriving meanwhile are kept). Nullopt on timeout.
  std::optional<char> command(std::string_view text, std::chrono::microseconds timeout);
  /// Handles a line; returns a frame when it is one.
  std::optional<CanFrame> handle(const SlcanLine& line);

  SlcanChannel channel_;
  std::deque<CanFrame> received_;  // frames that arrived while waiting for a command's answer
  std::optional<std::uint8_t> last_status_;
};

// ---- device role: we pretend to be an adapter ----

/// Answers a host the way a Lawicel adapter does, with the leniency real clients need: a repeated 'O' and a 'C' while
/// closed are answered CR (python-can sends C, Sn, O, O); 'O' without a prior 'S' opens at 1 Mbit/s. Frames the host
/// transmits come out of receive(); send() pushes a frame to the host as if it came from the bus.
class SlcanDevice final : public CanTransport {
 public:
  explicit SlcanDevice(SerialPort port);

  /// Pushes a frame to the host (with a timestamp when the host enabled them with Z1). False while the channel is
  /// closed (an adapter forwards nothing then) or when the host is not reading.
  bool send(const CanFrame& frame) override;
  /// Serves the host's commands for at most `timeout`; returns the first frame it transmits.
  std::optional<CanFrame> receive(std::chrono::microseconds timeout) override;
  std::string name() const override { return "slcan-device:" + channel_.port().name(); }
  int wait_descriptor() const override { return channel_.port().fd(); }

  bool is_open() const { return open_; }
  bool listen_only() const { return listen_only_; }
  int bitrate() const { return bitrate_; }

  static constexpr int kDefaultBitrate = 1'000'000;
  static constexpr std::string_view kVersionReply = "V0101";  ///< hardware 01, software 01
  static constexpr std::string_view kSerialReply = "NAKD1";

 private:
  std::optional<CanFrame> handle(const SlcanLine& line);
  void reply(std::string_view text) { channel_.write(text); }

  SlcanChannel channel_;
  bool open_ = false;
  bool listen_only_ = false;
  bool timestamps_ = false;
  bool overrun_ = false;  // a push was refused since the last 'F'
  int bitrate_ = kDefaultBitrate;
  std::chrono::steady_clock::time_point opened_at_{};
};

}  // namespace aakd
