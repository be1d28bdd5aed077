#include "app/console/text_fit.hpp"

#include <algorithm>
#include <cstddef>

namespace dorsa::app::console {
namespace {

bool continuation(char c) {
  return (static_cast<unsigned char>(c) & 0xC0) == 0x80;
}

int columns(std::string_view text) {
  return static_cast<int>(
      std::count_if(text.begin(), text.end(), [](char c) { return !continuation(c); }));
}

/// The byte offset after the first `n` code points of `text` (its size if it has fewer).
std::size_t after_points(std::string_view text, int n) {
  std::size_t i = 0;
  for (int seen = 0; i < text.size(); ++i) {
    if (!continuation(text[i]) && seen++ == n) break;
  }
  return i;
}

}  // namespace

std::string keep_end(std::string_view text, int width, std::string_view ellipsis) {
  const int total = columns(text);
  if (total <= width) return std::string(text);
  const int room = width - columns(ellipsis);
  if (room <= 0) return std::string(ellipsis.substr(0, after_points(ellipsis, std::max(width, 0))));
  return std::string(ellipsis) + std::string(text.substr(after_points(text, total - room)));
}

std::vector<std::string> wrap(std::string_view text, int width) {
  width = std::max(width, 1);
  std::vector<std::string> out;
  if (text.empty()) return out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::string_view line = text.substr(start, end - start);
    if (line.empty()) out.emplace_back();
    while (!line.empty()) {
      if (columns(line) <= width) {
        out.emplace_back(line);
        break;
      }
      const std::size_t cut = after_points(line, width);  // the first point that does not fit
      std::size_t space = line.rfind(' ', cut);
      if (space == std::string_view::npos || space == 0) {
        out.emplace_back(line.substr(0, cut));  // one word wider than the line
        line.remove_prefix(cut);
      } else {
        out.emplace_back(line.substr(0, space));
        line.remove_prefix(space + 1);
      }
    }
    if (end == text.size()) break;
    start = end + 1;
  }
  if (!out.empty() && out.back().empty() && !text.empty() && text.back() == '\n') out.pop_back();
  return out;
}

}  // namespace dorsa::app::console
