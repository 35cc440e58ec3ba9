#pragma once
/// Internals shared by the NLP layer's .cpp files: invariant checks and number formatting for messages.
/// The optimizer library does not link aakd_models, so it uses only the header-only part of models/error.hpp:
/// a failed check is a bug in a term or in the caller (InternalError).
#include <cstdio>
#include <string>

#include "models/error.hpp"

namespace aakd::nlp_detail {

[[noreturn]] inline void fail(const std::string& message) { throw InternalError("NLP: " + message); }

/// The message is built only on failure.
template <typename MakeMessage>
inline void demand(bool condition, MakeMessage&& make_message) {
  if (!condition) fail(make_message());
}

/// A number for messages: 6 significant digits, exponent when needed (std::to_string prints 1e-9 as 0.000000).
inline std::string number(double value) {
  constexpr int kMaxChars = 32;
  char text[kMaxChars];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

}  // namespace aakd::nlp_detail
