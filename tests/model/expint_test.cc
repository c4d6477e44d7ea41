#include "uavsec/model/expint.h"

#include <gtest/gtest.h>

#include <boost/math/special_functions/expint.hpp>
#include <cmath>

namespace uavsec {
namespace {

// Independent reference 1: Boost.Math's E1 in long double (64-bit mantissa), scaled by e^x.
// Usable while e^x and E1(x) stay inside long double's range (x up to ~1e4).
long double BoostScaled(long double x) { return std::exp(x) * boost::math::expint(1, x); }

// Independent reference 2: the asymptotic series e^x E1(x) ~ sum_k (-1)^k k! / x^(k+1), in long
// double; for x >= 1e4 its first terms give far below 1e-18 relative error.
long double AsymptoticScaled(long double x) {
  long double term = 1.0L / x, sum = 0.0L;
  for (int k = 0; k < 8; ++k) {
    sum += term;
    term *= -(k + 1) / x;
  }
  return sum;
}

// d/dx of the series above, term by term.
long double AsymptoticScaledDerivative(long double x) {
  long double sum = 0.0L, factorial = 1.0L;  // (k+1)!
  for (int k = 0; k < 8; ++k) {
    factorial *= (k + 1);
    sum += ((k % 2 == 0) ? -1.0L : 1.0L) * factorial / std::pow(x, k + 2);
  }
  return sum;
}

TEST(ScaledExpint1, MatchesBoostLongDoubleFrom1em300To1e4) {
  int checked = 0;
  for (double log10x = -300.0; log10x <= 4.0; log10x += 0.01) {
    const double x = std::pow(10.0, log10x);
    const long double ref = BoostScaled(x);
    EXPECT_NEAR(ScaledExpint1(x) / static_cast<double>(ref), 1.0, 1e-12) << "x = " << x;
    ++checked;
  }
  EXPECT_GT(checked, 30000);
}

TEST(ScaledExpint1, DenseAroundTheSeriesToFractionSwitch) {
  for (double x = 0.5; x <= 3.0; x += 1e-3) {
    EXPECT_NEAR(ScaledExpint1(x) / static_cast<double>(BoostScaled(x)), 1.0, 1e-13) << x;
  }
}

TEST(ScaledExpint1, MatchesAsymptoticSeriesFrom1e4To1e300) {
  for (double log10x = 4.0; log10x <= 300.0; log10x += 0.05) {
    const double x = std::pow(10.0, log10x);
    EXPECT_NEAR(ScaledExpint1(x) / static_cast<double>(AsymptoticScaled(x)), 1.0, 1e-12) << x;
  }
}

TEST(ScaledExpint1, KnownValuesAndLimits) {
  // E1(1) = 0.219383934395520273677163775460 (Abramowitz & Stegun 5.1), times e.
  EXPECT_NEAR(ScaledExpint1(1.0), 0.219383934395520273677 * std::exp(1.0), 1e-15);
  EXPECT_TRUE(std::isinf(ScaledExpint1(0.0)));
  EXPECT_EQ(ScaledExpint1(std::numeric_limits<double>::infinity()), 0.0);
  // Small x: e^x E1(x) -> -gamma - ln x.
  EXPECT_NEAR(ScaledExpint1(1e-300), -0.5772156649015329 + 300 * std::log(10.0), 1e-12);
}

// Beyond x ~ 1e154 the derivative (about -1/x^2) underflows double, so the check stops at 1e150.
TEST(ScaledExpint1Derivative, MatchesReferencesWhereverItIsRepresentable) {
  for (double log10x = -300.0; log10x <= 150.0; log10x += 0.05) {
    const double x = std::pow(10.0, log10x);
    long double ref;
    if (x < 1e4) {
      ref = BoostScaled(x) - 1.0L / x;  // no cancellation below 1e4 in long double worth 1e-12
    } else {
      ref = AsymptoticScaledDerivative(x);
    }
    const double tol = x < 1e4 && x > 10 ? 1e-10 : 1e-12;  // long double cancels ~x/1e19 there
    EXPECT_NEAR(ScaledExpint1Derivative(x) / static_cast<double>(ref), 1.0, tol) << "x = " << x;
  }
}

}  // namespace
}  // namespace uavsec
