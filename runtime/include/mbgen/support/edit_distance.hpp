// The Levenshtein distance between two words, for "did you mean" suggestions: a misspelt JSON
// key in a topology (docs/topology.md) and a mistyped command on the command line (docs/cli.md).
#pragma once

#include <cstddef>
#include <string>

namespace mbgen {

/// The fewest single-byte insertions, deletions and substitutions that turn `a` into `b`.
/// O(|a| |b|) time, O(|b|) memory: callers bound the lengths of what they compare.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace mbgen
