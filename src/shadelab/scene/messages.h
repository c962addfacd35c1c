// Pieces of input-error messages: "did you mean" suggestions for misspelt names (keys, enum
// values, materials, flags) and numbers printed as briefly as they round-trip.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::scene {

// Levenshtein distance (insertions, deletions, substitutions each cost 1), ASCII
// case-insensitive.
std::size_t editDistance(std::string_view a, std::string_view b);

// editDistance(a, b) when it is at most `limit`, else limit + 1, in O(limit * |a|) time
// (the diagonal band of the table that can hold values <= limit; Ukkonen 1985).
std::size_t editDistanceWithin(std::string_view a, std::string_view b, std::size_t limit);

// Words longer than this get no suggestion: no name the format knows is that long.
inline constexpr std::size_t kMaxSuggestedWord = 64;

// The candidate closest to `word` within edit distance 2 (ties: the first listed), or an
// empty string when none is that close or `word` is longer than kMaxSuggestedWord. Linear in
// the number of candidates: each costs O(|word|) (counted in core/work_count.h).
std::string closestName(std::string_view word, const std::vector<std::string_view>& candidates);

// What messages quote of a text from the input: at most `max` characters (default 40), a
// longer one cut to its start followed by "..." (on a UTF-8 character boundary).
inline constexpr std::size_t kMaxQuoted = 40;
std::string excerpt(std::string_view text, std::size_t max = kMaxQuoted);

// "'a', 'b', 'c'": for "expected one of ..." messages.
std::string quotedList(const std::vector<std::string_view>& names);

// Empty when `value` is one of `names`; otherwise "expected one of 'a', 'b', got 'x'", with
// "; did you mean 'a'?" when one is close (closestName). For names given by the user on a
// command line as well as in files.
std::string choiceError(std::string_view value, const std::vector<std::string_view>& names);

// The JSON path of member `key` of the value at `parent`: "camera.fov_y", "fov_y" at the
// root, materials["black plastic"] for a key that is not a plain word ([A-Za-z0-9_-]), the
// key shortened by excerpt() when it is longer than kMaxQuoted.
std::string memberPath(std::string_view parent, std::string_view key);

// The shortest text that reads back as the same float ("0.1", "-1", "1e+30", "nan").
std::string formatNumber(float x);

}  // namespace shadelab::scene
