// Reading a script, profile or settings file from disk, bounded: a directory, a device that never
// ends or a file of gigabytes is refused with the reason, never read into memory.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace dorsa {

struct TextFile {
  std::optional<std::string> text;  ///< the bytes, if they could be read
  std::string error;                ///< why not, e.g. "No such file or directory"
};

/// Reads at most max_bytes; a larger file gives an error that says so.
TextFile read_text_file(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace dorsa
