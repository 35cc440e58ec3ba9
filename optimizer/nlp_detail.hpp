#pragma once
/// Invariant checks of the NLP layer. The optimizer library does not link aakd_models, so it uses only the
/// header-only part of models/error.hpp: a failed check is a bug in a term or in the caller (InternalError).
#include <string>

#include "models/error.hpp"

namespace aakd::nlp_detail {

[[noreturn]] inline void fail(const std::string& message) { throw InternalError("NLP: " + message); }

/// The message is built only on failure.
template <typename MakeMessage>
inline void demand(bool condition, MakeMessage&& make_message) {
  if (!condition) fail(make_message());
}

}  // namespace aakd::nlp_detail
