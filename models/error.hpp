#pragma once
/// Error kinds shared by every folder (Drake's three levels):
///  - InputError: the user gave a bad file, field or flag. The message names it ("FILE:LINE: FIELD: expected X, got Y").
///  - AAKD_DEMAND: an internal invariant, always checked; failing it is a bug (throws InternalError).
///  - assert(): hot-path checks, debug builds only.
#include <stdexcept>
#include <string>

namespace aakd {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// "file:line: " prefix for messages about user files; line <= 0 leaves the line out.
std::string where(const std::string& file, int line = 0);

[[noreturn]] void fail_demand(const char* condition, const char* file, int line, const std::string& message);

}  // namespace aakd

#define AAKD_DEMAND(condition, message)                                      \
  do {                                                                       \
    if (!(condition)) ::aakd::fail_demand(#condition, __FILE__, __LINE__, (message)); \
  } while (false)
