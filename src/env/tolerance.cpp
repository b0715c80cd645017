#include "env/tolerance.h"

#include <cmath>
#include <stdexcept>

namespace hrssm::env {

static double sigmoid_value(double d, Sigmoid kind, double v) {
  auto need_open = [&] {
    if (!(v > 0.0 && v < 1.0)) throw std::invalid_argument("tolerance: value_at_margin must be in (0, 1)");
  };
  auto need_half_open = [&] {
    if (!(v >= 0.0 && v < 1.0)) throw std::invalid_argument("tolerance: value_at_margin must be in [0, 1)");
  };
  switch (kind) {
    case Sigmoid::Gaussian: {
      need_open();
      const double s = std::sqrt(-2.0 * std::log(v));
      return std::exp(-0.5 * (d * s) * (d * s));
    }
    case Sigmoid::Hyperbolic: {
      need_open();
      const double s = std::acosh(1.0 / v);
      return 1.0 / std::cosh(d * s);
    }
    case Sigmoid::LongTail: {
      need_open();
      const double s = std::sqrt(1.0 / v - 1.0);
      return 1.0 / ((d * s) * (d * s) + 1.0);
    }
    case Sigmoid::Reciprocal: {
      need_open();
      const double s = 1.0 / v - 1.0;
      return 1.0 / (std::abs(d) * s + 1.0);
    }
    case Sigmoid::Cosine: {
      need_half_open();
      const double s = std::acos(2.0 * v - 1.0) / M_PI;
      const double x = d * s;
      return std::abs(x) < 1.0 ? (1.0 + std::cos(M_PI * x)) / 2.0 : 0.0;
    }
    case Sigmoid::Linear: {
      need_half_open();
      const double x = d * (1.0 - v);
      return std::abs(x) < 1.0 ? 1.0 - x : 0.0;
    }
    case Sigmoid::Quadratic: {
      need_half_open();
      const double x = d * std::sqrt(1.0 - v);
      return std::abs(x) < 1.0 ? 1.0 - x * x : 0.0;
    }
    case Sigmoid::TanhSquared: {
      need_open();
      const double s = std::atanh(std::sqrt(1.0 - v));
      const double t = std::tanh(d * s);
      return 1.0 - t * t;
    }
  }
  throw std::invalid_argument("tolerance: unknown sigmoid");
}

double tolerance(double x, double lo, double hi, double margin, Sigmoid sigmoid, double v) {
  if (lo > hi) throw std::invalid_argument("tolerance: lower bound must be <= upper bound");
  if (margin < 0.0) throw std::invalid_argument("tolerance: margin must be non-negative");
  if (margin > 0.0) sigmoid_value(1.0, sigmoid, v);  // as dm_control: a bad v throws even in bounds
  if (x >= lo && x <= hi) return 1.0;
  if (margin == 0.0) return 0.0;
  const double d = (x < lo ? lo - x : x - hi) / margin;
  return sigmoid_value(d, sigmoid, v);
}

}  // namespace hrssm::env
