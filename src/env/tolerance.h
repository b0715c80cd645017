// dm_control's reward shaping function (docs/tasks.md §3).
#pragma once

#include <limits>

namespace hrssm::env {

enum class Sigmoid { Gaussian, Hyperbolic, LongTail, Reciprocal, Cosine, Linear, Quadratic, TanhSquared };

constexpr double kInf = std::numeric_limits<double>::infinity();

// 1 inside [lo, hi] (inclusive); outside, 0 when margin == 0, else sigmoid(d) with
// d = distance / margin and value_at_margin the value at d = 1. Throws std::invalid_argument
// for lo > hi, margin < 0 or a value_at_margin outside the sigmoid's valid range.
double tolerance(double x, double lo, double hi, double margin = 0.0,
                 Sigmoid sigmoid = Sigmoid::Gaussian, double value_at_margin = 0.1);

}  // namespace hrssm::env
