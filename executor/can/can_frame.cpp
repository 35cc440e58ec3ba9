#include "executor/can/can_frame.hpp"

#include <cstdio>

namespace aakd {

std::string to_string(const CanFrame& f) {
  char buffer[64];
  int n = std::snprintf(buffer, sizeof buffer, f.extended ? "0x%08X [%u]" : "0x%03X [%u]", static_cast<unsigned>(f.id),
                        static_cast<unsigned>(f.dlc));
  std::string out(buffer, static_cast<std::size_t>(n));
  if (f.remote) return out + " R";
  for (std::size_t i = 0; i < f.dlc && i < CanFrame::kMaxDataLength; ++i) {
    n = std::snprintf(buffer, sizeof buffer, " %02X", static_cast<unsigned>(f.data[i]));
    out.append(buffer, static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace aakd
