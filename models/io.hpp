#pragma once
/// File helpers used by every reader and writer: whole-file reads with clear errors, atomic writes.
#include <filesystem>
#include <string>
#include <string_view>

namespace aakd {

/// Reads a whole file; throws InputError naming the path when it is missing or unreadable.
std::string read_text_file(const std::filesystem::path& path);

/// Writes `content` to a temporary file beside `path`, flushes it to disk, then renames it over `path`.
/// A failure (disk full, permission, interruption) leaves any previous file at `path` untouched and no temp file.
/// Throws InputError naming the path on failure.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Resolves `relative` against the folder of `anchor_file` (for paths written inside config files).
std::filesystem::path resolve_beside(const std::filesystem::path& anchor_file, const std::filesystem::path& relative);

}  // namespace aakd
