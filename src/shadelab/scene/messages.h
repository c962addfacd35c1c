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

// The candidate closest to `word` within edit distance 2 (ties: the first listed), or an
// empty string when none is that close.
std::string closestName(std::string_view word, const std::vector<std::string_view>& candidates);

// "'a', 'b', 'c'": for "expected one of ..." messages.
std::string quotedList(const std::vector<std::string_view>& names);

// Empty when `value` is one of `names`; otherwise "expected one of 'a', 'b', got 'x'", with
// "; did you mean 'a'?" when one is close (closestName). For names given by the user on a
// command line as well as in files.
std::string choiceError(std::string_view value, const std::vector<std::string_view>& names);

// The JSON path of member `key` of the value at `parent`: "camera.fov_y", "fov_y" at the
// root, materials["black plastic"] for a key that is not a plain word ([A-Za-z0-9_-]).
std::string memberPath(std::string_view parent, std::string_view key);

// The shortest text that reads back as the same float ("0.1", "-1", "1e+30", "nan").
std::string formatNumber(float x);

}  // namespace shadelab::scene
