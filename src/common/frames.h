// Frame counts as users write them ("1e5", "250000", "2.5e5"), for command-line flags, sweep
// files and config lists alike.
#pragma once

#include <cstdint>
#include <string>

namespace hrssm {

// `value` as a whole number of frames >= 0 (below 2^53, where a double holds frame counts
// exactly), else a UsageError naming `what` and quoting `text`.
int64_t whole_frames(double value, const std::string& text, const std::string& what);

// `text` read as a whole number of frames >= 0, else a UsageError naming `what` (e.g. "--at").
int64_t parse_frames(const std::string& text, const std::string& what);

}  // namespace hrssm
