#include "dsl/suggest.hpp"

#include "dsl/text/closest_word.hpp"
#include "dsl/source_text.hpp"

namespace dorsa::dsl {
namespace {

/// Scripts are UTF-8: compare in code points, so that `°` or `é` is one letter.
FoldedWord folded(std::string_view word) {
  FoldedWord out;
  for (std::size_t i = 0; i < word.size();) {
    const CodePoint c = decode_utf8(word, i);
    if (!out.push(c.value)) break;
    i += c.length;
  }
  return out;
}

}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const FoldedWord fa = folded(a), fb = folded(b);
  if (!fa.fits || !fb.fits) return std::max(a.size(), b.size());
  return osa_distance(fa, fb);
}

std::optional<std::string_view> closest_word(std::string_view word,
                                             std::span<const std::string_view> candidates) {
  return dorsa::closest_word(word, candidates, folded);
}

}  // namespace dorsa::dsl
