#include "models/io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "models/error.hpp"

namespace aakd {

std::string where(const std::string& file, int line) {
  if (line > 0) return file + ":" + std::to_string(line) + ": ";
  return file + ": ";
}

void fail_demand(const char* condition, const char* file, int line, const std::string& message) {
  throw InternalError(std::string(file) + ":" + std::to_string(line) + ": internal check failed (" + condition +
                      "): " + message);
}

std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(where(path.string()) + "no such file (or not a regular file)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(where(path.string()) + "cannot open for reading: " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(where(path.string()) + "read error");
  return buffer.str();
}

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::random_device entropy;
  std::string temp_name(".");
  temp_name.append(path.filename().string()).append(".tmp").append(std::to_string(::getpid()));
  temp_name.append("_").append(std::to_string(entropy()));
  const std::filesystem::path temp = dir / temp_name;
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(where(path.string()) + "cannot create temporary file: " + std::strerror(errno));
  auto fail = [&](const char* what) {
    const int saved = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    throw InputError(where(path.string()) + what + ": " + std::strerror(saved));
  };
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync failed");
  if (::close(fd) != 0) {
    const int saved = errno;
    ::unlink(temp.c_str());
    throw InputError(where(path.string()) + "close failed: " + std::strerror(saved));
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temp.c_str());
    throw InputError(where(path.string()) + "rename failed: " + std::strerror(saved));
  }
}

std::filesystem::path resolve_beside(const std::filesystem::path& anchor_file, const std::filesystem::path& relative) {
  if (relative.is_absolute()) return relative;
  return (anchor_file.has_parent_path() ? anchor_file.parent_path() : std::filesystem::path(".")) / relative;
}

}  // namespace aakd
