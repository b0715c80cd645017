#include "common/frames.h"

#include <cmath>
#include <exception>

#include "common/error.h"

namespace hrssm {
namespace {

// Below 2^53 = 9.007e15, where frame counts stay exact in a double; a count beyond is a typo.
constexpr double kMaxFrames = 9e15;

}  // namespace

int64_t whole_frames(double value, const std::string& text, const std::string& what) {
  if (!std::isfinite(value) || value < 0 || value > kMaxFrames || value != std::floor(value))
    throw UsageError(what + " '" + text + "' is not a whole number of frames >= 0 (e.g. 1e5 or 250000)");
  return static_cast<int64_t>(value);
}

int64_t parse_frames(const std::string& text, const std::string& what) {
  size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size()) whole_frames(-1.0, text, what);
  return whole_frames(value, text, what);
}

}  // namespace hrssm
