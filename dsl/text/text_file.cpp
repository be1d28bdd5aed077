#include "dsl/text/text_file.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dorsa {
namespace {

std::string size_words(std::size_t bytes) {
  return bytes >= (1u << 20) ? fmt::format("{} MiB", bytes >> 20)
                             : fmt::format("{} KiB", bytes >> 10);
}

}  // namespace

TextFile read_text_file(const std::filesystem::path& path, std::size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return TextFile{std::nullopt, std::strerror(errno)};
  TextFile file;
  struct stat status {};
  if (::fstat(fd, &status) != 0) {
    file.error = std::strerror(errno);
  } else if (S_ISDIR(status.st_mode)) {
    file.error = std::strerror(EISDIR);
  } else if (S_ISREG(status.st_mode) && static_cast<std::size_t>(status.st_size) > max_bytes) {
    file.error =
        fmt::format("the file is too large ({}); at most {} are read",
                    size_words(static_cast<std::size_t>(status.st_size)), size_words(max_bytes));
  } else {
    std::string text;
    char buffer[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        file.error = std::strerror(errno);
        break;
      }
      if (n == 0) {
        file.text = std::move(text);
        break;
      }
      if (text.size() + static_cast<std::size_t>(n) > max_bytes) {
        file.error =
            fmt::format("the file is too large; at most {} are read", size_words(max_bytes));
        break;
      }
      text.append(buffer, static_cast<std::size_t>(n));
    }
  }
  ::close(fd);
  return file;
}

}  // namespace dorsa
