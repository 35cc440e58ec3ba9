#include "executor/can/slcan.hpp"

#include <array>
#include <system_error>

#include "models/error.hpp"

namespace aakd {
namespace {

constexpr char kHexDigits[] = "0123456789ABCDEF";
constexpr std::size_t kStandardIdDigits = 3;
constexpr std::size_t kExtendedIdDigits = 8;
constexpr std::size_t kTimestampDigits = 4;
constexpr char kLineFeed = '\n';
constexpr std::string_view kCloseCommand = "C\r";
constexpr std::string_view kOpenCommand = "O\r";
constexpr std::string_view kStatusCommand = "F\r";
constexpr std::string_view kOkReply = "\r";
constexpr std::string_view kErrorReply = "\a";

/// Lawicel S0…S8; index = code.
constexpr std::array kLawicelBitrates{10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000};
/// python-can's extra code S9 (83.3 kbit/s, not in the Lawicel manual).
constexpr int kPythonCanS9Code = 9;
constexpr int kPythonCanS9Bitrate = 83300;

std::optional<std::uint32_t> parse_hex(std::string_view digits) {
  std::uint32_t value = 0;
  for (char c : digits) {
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    if (d < 0) return std::nullopt;
    value = value << 4 | static_cast<std::uint32_t>(d);
  }
  return value;
}

void append_hex(SlcanText& out, std::uint32_t value, std::size_t digits) {
  for (std::size_t i = digits; i-- > 0;) out.push_back(kHexDigits[(value >> (4 * i)) & 0xF]);
}

}  // namespace

// ---- syntax ----

SlcanText slcan_format_frame(const CanFrame& frame, std::optional<std::uint32_t> timestamp_ms) {
  AAKD_DEMAND(is_valid(frame), "slcan_format_frame: invalid frame " + to_string(frame));
  SlcanText out;
  out.push_back(frame.remote ? (frame.extended ? 'R' : 'r') : (frame.extended ? 'T' : 't'));
  append_hex(out, frame.id, frame.extended ? kExtendedIdDigits : kStandardIdDigits);
  out.push_back(static_cast<char>('0' + frame.dlc));
  if (!frame.remote)
    for (std::size_t i = 0; i < frame.dlc; ++i) append_hex(out, frame.data[i], 2);
  if (timestamp_ms) append_hex(out, *timestamp_ms % kSlcanTimestampWrap_ms, kTimestampDigits);
  out.push_back(kSlcanOk);
  return out;
}

std::optional<CanFrame> slcan_parse_frame(std::string_view line, bool allow_timestamp) {
  if (line.empty()) return std::nullopt;
  CanFrame f;
  switch (line[0]) {
    case 't': break;
    case 'T': f.extended = true; break;
    case 'r': f.remote = true; break;
    case 'R': f.extended = f.remote = true; break;
    default: return std::nullopt;
  }
  const std::size_t id_digits = f.extended ? kExtendedIdDigits : kStandardIdDigits;
  if (line.size() < 1 + id_digits + 1) return std::nullopt;
  const auto id = parse_hex(line.substr(1, id_digits));
  const char dlc_char = line[1 + id_digits];
  if (!id || dlc_char < '0' || dlc_char > '8') return std::nullopt;
  f.id = *id;
  f.dlc = static_cast<std::uint8_t>(dlc_char - '0');
  if (!is_valid(f)) return std::nullopt;
  const std::size_t data_start = 2 + id_digits;
  const std::size_t data_digits = f.remote ? 0 : 2u * f.dlc;
  const std::size_t rest = line.size() - data_start;
  const bool length_ok = rest == data_digits || (allow_timestamp && rest == data_digits + kTimestampDigits);
  if (!length_ok) return std::nullopt;
  for (std::size_t i = 0; i < data_digits / 2; ++i) {
    const auto byte = parse_hex(line.substr(data_start + 2 * i, 2));
    if (!byte) return std::nullopt;
    f.data[i] = static_cast<std::uint8_t>(*byte);
  }
  if (rest > data_digits && !parse_hex(line.substr(data_start + data_digits))) return std::nullopt;
  return f;
}

int slcan_bitrate_code(int bitrate) {
  for (std::size_t code = 0; code < kLawicelBitrates.size(); ++code)
    if (kLawicelBitrates[code] == bitrate) return static_cast<int>(code);
  std::string list;
  for (int b : kLawicelBitrates) list += (list.empty() ? "" : ", ") + std::to_string(b);
  throw InputError("SLCAN bitrate: expected one of " + list + " bit/s, got " + std::to_string(bitrate));
}

std::optional<int> slcan_bitrate_of_code(int code) {
  if (code >= 0 && code < static_cast<int>(kLawicelBitrates.size())) return kLawicelBitrates[static_cast<std::size_t>(code)];
  if (code == kPythonCanS9Code) return kPythonCanS9Bitrate;
  return std::nullopt;
}

// ---- line splitting ----

void SlcanLineSplitter::feed(std::string_view bytes) {
  for (char c : bytes) {
    if (c == kLineFeed) continue;
    if (c == kSlcanOk || c == kSlcanError) {
      if (lines_.size() == lines_.capacity() && next_ > 0) {  // make room from the lines already read
        lines_.erase(lines_.begin(), lines_.begin() + static_cast<std::ptrdiff_t>(next_));
        next_ = 0;
      }
      lines_.push_back(SlcanLine{current_, c, current_overlong_});
      current_.clear();
      current_overlong_ = false;
    } else if (current_.size() < kSlcanMaxLineLength) {
      current_.push_back(c);
    } else {
      current_overlong_ = true;  // keep the line bounded; it is garbage anyway
    }
  }
}

std::optional<SlcanLine> SlcanLineSplitter::next() {
  if (next_ == lines_.size()) {
    lines_.clear();  // keeps the capacity
    next_ = 0;
    return std::nullopt;
  }
  return lines_[next_++];
}

// ---- channel ----

bool SlcanChannel::write(std::string_view text) {
  flush();
  if (output_.size() > kMaxPendingOutput) return false;
  output_.append(text);
  flush();
  return true;
}

void SlcanChannel::flush() {
  if (output_.empty()) return;
  output_.erase(0, port_.write_some(output_));
}

std::optional<SlcanLine> SlcanChannel::next_line(std::chrono::microseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + timeout;
  while (true) {
    flush();
    if (auto line = splitter_.next()) return line;
    read_buffer_.clear();
    if (port_.read_available(read_buffer_) > 0) {
      splitter_.feed(read_buffer_);
      continue;
    }
    const auto now = Clock::now();
    if (now >= deadline) return std::nullopt;
    port_.wait_readable(std::chrono::ceil<std::chrono::microseconds>(deadline - now));
  }
}

// ---- host ----

std::unique_ptr<SlcanHost> SlcanHost::open(const std::string& device_path, const SlcanHostOptions& options) {
  slcan_bitrate_code(options.bitrate);  // reject a bad bit rate before touching the device
  return std::make_unique<SlcanHost>(SerialPort::open(device_path, options.serial_baud), options);
}

SlcanHost::SlcanHost(SerialPort port, const SlcanHostOptions& options) : channel_(std::move(port)) {
  std::string bitrate(1, 'S');
  bitrate += std::to_string(slcan_bitrate_code(options.bitrate));
  bitrate += kSlcanOk;
  if (!options.require_open_ack) {
    std::string all(kCloseCommand);
    all += bitrate;
    all += kOpenCommand;
    channel_.write(all);
    return;
  }
  const auto timeout = std::chrono::duration_cast<std::chrono::microseconds>(options.open_timeout);
  // 'C' first: the adapter may have been left open by an earlier run; a closed adapter answers it with BEL.
  if (!command(kCloseCommand, timeout))
    throw InputError(name() + ": no answer from an SLCAN adapter within " + std::to_string(options.open_timeout.count()) +
                     " ms (is it an SLCAN device? a CANable needs slcan firmware, not candleLight)");
  const auto s = command(bitrate, timeout);
  if (s != kSlcanOk)
    throw InputError(name() + ": adapter refused bitrate " + std::to_string(options.bitrate) + " (" +
                     (s ? "BEL" : "no answer") + " to S" + std::to_string(slcan_bitrate_code(options.bitrate)) + ")");
  const auto o = command(kOpenCommand, timeout);
  if (o != kSlcanOk)
    throw InputError(name() + ": adapter refused to open the CAN channel (" + (o ? "BEL" : "no answer") + " to O)");
}

SlcanHost::~SlcanHost() {
  try {
    channel_.write(kCloseCommand);
  } catch (const std::system_error&) {
    // the device is gone; nothing to close
  }
}

std::optional<char> SlcanHost::command(std::string_view text, std::chrono::microseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + timeout;
  channel_.write(text);
  while (true) {
    const auto now = Clock::now();
    if (now >= deadline) return std::nullopt;
    auto line = channel_.next_line(std::chrono::ceil<std::chrono::microseconds>(deadline - now));
    if (!line) return std::nullopt;
    if (line->terminator == kSlcanError) return kSlcanError;
    if (line->text.empty()) return kSlcanOk;
    if (auto frame = handle(*line)) received_.push_back(*frame);
  }
}

void SlcanHost::request_status() { channel_.write(kStatusCommand); }

std::optional<CanFrame> SlcanHost::handle(const SlcanLine& line) {
  if (line.terminator == kSlcanError) {
    ++statistics_.errors;
    if (!line.text.empty()) ++statistics_.garbage;
    return std::nullopt;
  }
  if (line.overlong) {
    ++statistics_.garbage;
    return std::nullopt;
  }
  const std::string_view text = line.text;
  if (text.empty() || text == "z" || text == "Z") return std::nullopt;  // acknowledgements
  if (auto frame = slcan_parse_frame(text, true)) {
    ++statistics_.frames_received;
    return frame;
  }
  if (text.size() == 3 && text[0] == 'F') {
    if (const auto flags = parse_hex(text.substr(1))) {
      last_status_ = static_cast<std::uint8_t>(*flags);
      return std::nullopt;
    }
  }
  const bool info_reply = text.size() == 5 && (text[0] == 'V' || text[0] == 'v' || text[0] == 'N');
  if (!info_reply) ++statistics_.garbage;
  return std::nullopt;
}

bool SlcanHost::send(const CanFrame& frame) {
  if (!is_valid(frame) || !channel_.write(slcan_format_frame(frame))) {
    ++statistics_.errors;
    return false;
  }
  ++statistics_.frames_sent;
  return true;
}

std::optional<CanFrame> SlcanHost::receive(std::chrono::microseconds timeout) {
  using Clock = std::chrono::steady_clock;
  if (!received_.empty()) {
    const CanFrame f = received_.front();
    received_.pop_front();
    return f;
  }
  const auto deadline = Clock::now() + timeout;
  while (true) {
    const auto now = Clock::now();
    const auto left = now >= deadline ? std::chrono::microseconds::zero()
                                      : std::chrono::ceil<std::chrono::microseconds>(deadline - now);
    auto line = channel_.next_line(left);
    if (!line) return std::nullopt;
    if (auto frame = handle(*line)) return frame;
  }
}

// ---- device ----

SlcanDevice::SlcanDevice(SerialPort port) : channel_(std::move(port)) {}

bool SlcanDevice::send(const CanFrame& frame) {
  if (!open_ || !is_valid(frame)) {
    ++statistics_.errors;
    return false;
  }
  std::optional<std::uint32_t> stamp;
  if (timestamps_) {
    const auto elapsed = std::chrono::steady_clock::now() - opened_at_;
    stamp = static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::milliseconds>(elapsed).count() %
                                       kSlcanTimestampWrap_ms);
  }
  if (!channel_.write(slcan_format_frame(frame, stamp))) {
    overrun_ = true;
    ++statistics_.errors;
    return false;
  }
  ++statistics_.frames_sent;
  return true;
}

std::optional<CanFrame> SlcanDevice::receive(std::chrono::microseconds timeout) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + timeout;
  while (true) {
    const auto now = Clock::now();
    const auto left = now >= deadline ? std::chrono::microseconds::zero()
                                      : std::chrono::ceil<std::chrono::microseconds>(deadline - now);
    auto line = channel_.next_line(left);
    if (!line) return std::nullopt;
    if (auto frame = handle(*line)) return frame;
  }
}

std::optional<CanFrame> SlcanDevice::handle(const SlcanLine& line) {
  const std::string_view ok = kOkReply, error = kErrorReply;
  const std::string_view text = line.text;
  if (line.overlong || line.terminator == kSlcanError) {
    ++statistics_.garbage;
    reply(error);
    return std::nullopt;
  }
  if (text.empty()) {
    reply(ok);
    return std::nullopt;
  }
  const char c = text[0];
  const std::string_view arg = text.substr(1);
  switch (c) {
    case 't': case 'T': case 'r': case 'R': {
      const auto frame = slcan_parse_frame(text, false);
      if (!frame) {
        ++statistics_.garbage;
        reply(error);
        return std::nullopt;
      }
      if (!open_ || listen_only_) {
        ++statistics_.errors;
        reply(error);
        return std::nullopt;
      }
      reply(frame->extended ? "Z\r" : "z\r");  // Lawicel's transmit acknowledgement (t → z, T → Z)
      ++statistics_.frames_received;
      return frame;
    }
    case 'S': {
      const auto code = arg.size() == 1 ? parse_hex(arg) : std::nullopt;
      const auto rate = code ? slcan_bitrate_of_code(static_cast<int>(*code)) : std::nullopt;
      if (open_ || !rate) break;
      bitrate_ = *rate;
      reply(ok);
      return std::nullopt;
    }
    case 's':  // BTR0/BTR1 register values: accepted, the emulated bus has no bit timing
      if (open_ || arg.size() != 4 || !parse_hex(arg)) break;
      reply(ok);
      return std::nullopt;
    case 'O': case 'L':
      if (!arg.empty()) break;
      if (!open_) opened_at_ = std::chrono::steady_clock::now();
      open_ = true;  // a repeated O is answered CR: python-can always sends it twice
      listen_only_ = (c == 'L');
      reply(ok);
      return std::nullopt;
    case 'C':
      if (!arg.empty()) break;
      open_ = false;
      listen_only_ = false;
      reply(ok);
      return std::nullopt;
    case 'F': {
      if (!open_ || !arg.empty()) break;
      constexpr std::uint32_t kDataOverrunBit = 1u << 3;
      SlcanText status;
      status.push_back('F');
      append_hex(status, overrun_ ? kDataOverrunBit : 0u, 2);
      overrun_ = false;
      status.push_back(kSlcanOk);
      reply(status);
      return std::nullopt;
    }
    case 'V': case 'v': {
      if (!arg.empty()) break;
      std::string version(kVersionReply);
      version[0] = c;  // 'v' asks the same, in the CanHacker dialect
      version += kSlcanOk;
      reply(version);
      return std::nullopt;
    }
    case 'N': {
      if (!arg.empty()) break;
      std::string serial(kSerialReply);
      serial += kSlcanOk;
      reply(serial);
      return std::nullopt;
    }
    case 'Z':
      if (open_ || (arg != "0" && arg != "1")) break;
      timestamps_ = (arg == "1");
      reply(ok);
      return std::nullopt;
    case 'M': case 'm':  // acceptance code / mask: accepted, every frame is passed on
      if (open_ || arg.size() != 8 || !parse_hex(arg)) break;
      reply(ok);
      return std::nullopt;
    default:
      ++statistics_.garbage;
      break;
  }
  reply(error);
  return std::nullopt;
}

}  // namespace aakd
