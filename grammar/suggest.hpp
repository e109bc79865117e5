#pragma once
// suggest: the "did you mean" of every diagnostic that names a mistyped word
// (names in validate(), temporal operators in parse()).

#include <string>
#include <string_view>
#include <vector>

namespace hjc {

/// Levenshtein distance (insertions, deletions, substitutions of bytes).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` (a case-insensitive match first, then at
/// most 1 edit for words of up to 3 characters, 2 for longer ones; the first
/// of equally close ones), or "" when none is close.
std::string closest(std::string_view word, const std::vector<std::string_view>& candidates);

/// " (did you mean 'x'?)" for closest(word, candidates), or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string_view>& candidates);

}  // namespace hjc
