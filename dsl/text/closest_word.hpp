// "did you mean `flexion`?": the closest known word to an unknown one, for every reader's
// diagnostics (scripts, profiles, maps, settings, logs). Header-only, in dorsa_text (dsl/text/,
// plain-text helpers with no dependency), so that every library's readers share it without
// depending on dorsa_dsl.
//
// Written here rather than taken from a library: Boost's string algorithms have no edit
// distance, and the names compared are a few dozen short words, so a distance table on the
// stack (no allocation per candidate) is all it takes.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace dorsa {

/// A word folded for comparison: at most kMaxLetters code points, letters in lower case.
struct FoldedWord {
  static constexpr std::size_t kMaxLetters = 32;
  std::array<char32_t, kMaxLetters> letters{};
  std::size_t size = 0;
  bool fits = true;  ///< false when the word had more than kMaxLetters code points

  bool push(char32_t c) {
    if (size == kMaxLetters) return fits = false;
    letters[size++] = c >= U'A' && c <= U'Z' ? c - U'A' + U'a' : c;
    return true;
  }
};

/// Folds byte by byte: right for the ASCII names of keys, joints and columns.
inline FoldedWord fold_ascii(std::string_view word) {
  FoldedWord out;
  for (const char c : word)
    if (!out.push(static_cast<unsigned char>(c))) break;
  return out;
}

/// Edit distance with transpositions (optimal string alignment) between two folded words.
inline std::size_t osa_distance(const FoldedWord& a, const FoldedWord& b) {
  // Three rows of the dynamic programme: i−2, i−1, i.
  std::array<std::size_t, FoldedWord::kMaxLetters + 1> before{}, previous{}, current{};
  for (std::size_t j = 0; j <= b.size; ++j)
    previous[j] = j;
  for (std::size_t i = 1; i <= a.size; ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size; ++j) {
      const std::size_t cost = a.letters[i - 1] == b.letters[j - 1] ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && a.letters[i - 1] == b.letters[j - 2] &&
          a.letters[i - 2] == b.letters[j - 1])
        current[j] = std::min(current[j], before[j - 2] + 1);
    }
    before = previous;
    previous = current;
  }
  return previous[b.size];
}

/// The candidate closest to `word` when it is a likely typo of it: at most 1 edit for words of up
/// to 4 letters, 2 up to 8, 3 beyond; else the first candidate that `word` (4 letters or more)
/// begins (`speed_limit` for `speed_limit_deg_s`). Words longer than kMaxLetters get none.
/// `fold` turns a word into a FoldedWord (fold_ascii, or a UTF-8 decoder).
template <class Fold>
std::optional<std::string_view> closest_word(std::string_view word,
                                             std::span<const std::string_view> candidates,
                                             Fold fold) {
  const FoldedWord w = fold(word);
  if (w.size == 0 || !w.fits || word.size() > FoldedWord::kMaxLetters) return std::nullopt;
  const std::size_t allowed = w.size <= 4 ? 1 : w.size <= 8 ? 2 : 3;
  std::optional<std::string_view> best;
  std::size_t best_distance = allowed + 1;
  for (const std::string_view candidate : candidates) {
    const FoldedWord c = fold(candidate);
    if (!c.fits) continue;
    const std::size_t d = osa_distance(w, c);
    if (d < best_distance) best = candidate, best_distance = d;
  }
  if (best || w.size < 4) return best;
  for (const std::string_view candidate : candidates) {
    const FoldedWord c = fold(candidate);
    if (w.size <= c.size &&
        std::equal(w.letters.begin(), w.letters.begin() + w.size, c.letters.begin()))
      return candidate;
  }
  return std::nullopt;
}

/// closest_word for ASCII names.
inline std::optional<std::string_view> closest_name(std::string_view word,
                                                    std::span<const std::string_view> candidates) {
  return closest_word(word, candidates, fold_ascii);
}

/// "; did you mean `x`?" (quoted with `quote`) when closest_name finds one, else "".
inline std::string did_you_mean(std::string_view word, std::span<const std::string_view> candidates,
                                char quote = '`') {
  const std::optional<std::string_view> best = closest_name(word, candidates);
  if (!best) return {};
  std::string out = "; did you mean ";
  out += quote;
  out += *best;
  out += quote;
  out += '?';
  return out;
}

}  // namespace dorsa
