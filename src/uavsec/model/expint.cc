#include "uavsec/model/expint.h"

#include <cmath>
#include <limits>

namespace uavsec {
namespace {

constexpr double kEulerGamma = 0.57721566490153286060651209008240243;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// E1(x) = -gamma - ln x - sum_{k>=1} (-x)^k / (k k!), for 0 < x <= 1 (terms fall like 1/k!).
double Expint1Series(double x) {
  double sum = 0.0;
  double power_over_factorial = 1.0;  // (-x)^k / k!
  for (int k = 1; k < 100; ++k) {
    power_over_factorial *= -x / k;
    const double term = power_over_factorial / k;
    sum += term;
    if (std::abs(term) < kEps * std::abs(sum)) break;
  }
  return -kEulerGamma - std::log(x) - sum;
}

// The tail C_1(x) of the continued fraction e^x E1(x) = C_0(x), where
// C_k(x) = 1 / (x + 2k + 1 - (k+1)^2 C_{k+1}(x)), by the modified Lentz method. It converges for
// every x > 0 and within a few dozen terms for x > 1.
double ContinuedFractionTail(double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 3.0;
  double c = 1.0 / kTiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 10000; ++i) {
    const double a = -static_cast<double>(i + 1) * (i + 1);
    b += 2.0;
    d = 1.0 / (a * d + b);
    c = b + a / c;
    const double delta = c * d;
    h *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return h;
}

}  // namespace

double ScaledExpint1(double x) {
  if (x <= 0.0) return std::numeric_limits<double>::infinity();
  if (std::isinf(x)) return 0.0;
  if (x <= 1.0) return std::exp(x) * Expint1Series(x);
  return 1.0 / (x + 1.0 - ContinuedFractionTail(x));
}

double OneMinusXScaledExpint1(double x) {
  if (x <= 1.0) return 1.0 - x * ScaledExpint1(x);
  if (std::isinf(x)) return 0.0;
  const double tail = ContinuedFractionTail(x);
  return (1.0 - tail) / (x + 1.0 - tail);
}

double ScaledExpint1Derivative(double x) {
  if (x <= 1.0) return ScaledExpint1(x) - 1.0 / x;
  // g - 1/x cancels for large x; with g = 1/(x + 1 - C_1), 1 - x g = (1 - C_1) g exactly.
  if (std::isinf(x)) return 0.0;
  const double tail = ContinuedFractionTail(x);
  const double g = 1.0 / (x + 1.0 - tail);
  return -(1.0 - tail) * g / x;
}

}  // namespace uavsec
