// Human-readable durations for progress lines.
#pragma once

#include <string>

namespace hrssm {

// "1h02m03s", "4m05s", "12s"; "?" for negative or non-finite input.
std::string format_duration(double seconds);

}  // namespace hrssm
