#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "report/plot.h"

namespace hrssm::report {
namespace {

double round_step(double raw) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  const double round = fraction < 1.5 ? 1.0 : fraction < 3.0 ? 2.0 : fraction < 7.0 ? 5.0 : 10.0;
  return round * magnitude;
}

std::string without_trailing_zeros(std::string number) {
  if (number.find('.') == std::string::npos) return number;
  number.erase(number.find_last_not_of('0') + 1);
  if (number.back() == '.') number.pop_back();
  return number;
}

std::string tick_label(double value, double step, double scale, const char* unit) {
  if (std::abs(value) < step * 1e-6) return "0";
  const double scaled_step = step / scale;
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(scaled_step) - 1e-9)));
  return without_trailing_zeros(fmt::format("{:.{}f}", value / scale, decimals)) + unit;
}

}  // namespace

AxisTicks nice_axis(double lo, double hi, int target_ticks) {
  if (!(hi > lo)) {
    const double pad = lo == 0.0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= pad;
    hi += pad;
  }
  AxisTicks axis;
  axis.step = round_step((hi - lo) / std::max(target_ticks, 1));
  const auto first = static_cast<long long>(std::floor(lo / axis.step + 1e-9));
  const auto last = static_cast<long long>(std::ceil(hi / axis.step - 1e-9));
  axis.lo = first * axis.step;
  axis.hi = last * axis.step;
  const double largest = std::max(std::abs(axis.lo), std::abs(axis.hi));
  const double scale = largest >= 1e6 ? 1e6 : largest >= 1e4 ? 1e3 : 1.0;
  const char* unit = largest >= 1e6 ? "M" : largest >= 1e4 ? "k" : "";
  for (long long k = first; k <= last; ++k) {
    axis.values.push_back(k * axis.step);
    axis.labels.push_back(tick_label(k * axis.step, axis.step, scale, unit));
  }
  return axis;
}

}  // namespace hrssm::report
