#include "uavsec/model/rates.h"

#include <gtest/gtest.h>

#include <boost/math/quadrature/exp_sinh.hpp>
#include <cmath>

namespace uavsec {
namespace {

// Independent reference: E_X[f(X)] for X ~ Exp(1) by exp-sinh quadrature on [0, inf) in long
// double, with no use of the exponential integral.
template <typename F>
double ExpectationOverExp1(F f) {
  boost::math::quadrature::exp_sinh<long double> integrator;
  const long double value =
      integrator.integrate([&](long double x) { return std::exp(-x) * f(x); }, 0.0L,
                           std::numeric_limits<long double>::infinity());
  return static_cast<double>(value);
}

TEST(ErgodicRateRsi, MatchesQuadratureOnAGrid) {
  for (double a : {1e-16, 1e-14, 1e-12, 1e-10}) {
    for (double b : {1e-18, 1e-15, 1e-13, 1e-11, 1e-9}) {
      const double c = 1e-14;
      const double quad = ExpectationOverExp1([&](long double x) {
        return std::log2(1.0L + static_cast<long double>(a) / (b * x + c));
      });
      EXPECT_NEAR(ErgodicRateRsi(a, b, c), quad, 1e-10 * std::max(1.0, quad))
          << "a=" << a << " b=" << b;
    }
  }
}

TEST(ErgodicRateRayleigh, MatchesQuadratureOnAGrid) {
  for (double log10t = -8.0; log10t <= 8.0; log10t += 0.25) {
    const double t = std::pow(10.0, log10t);
    const double quad = ExpectationOverExp1([&](long double z) { return std::log2(1.0L + t * z); });
    EXPECT_NEAR(ErgodicRateRayleigh(t), quad, 1e-10 * std::max(quad, 1e-6)) << "t=" << t;
  }
}

TEST(ErgodicRates, Limits) {
  EXPECT_EQ(ErgodicRateRsi(0.0, 1e-12, 1e-14), 0.0);                          // pS = 0
  EXPECT_NEAR(ErgodicRateRsi(1e-12, 0.0, 1e-14), std::log2(101.0), 1e-14);    // pU = 0: no RSI
  EXPECT_NEAR(ErgodicRateRsi(1e-12, 1e-40, 1e-14), std::log2(101.0), 1e-12);  // continuity
  EXPECT_EQ(ErgodicRateRayleigh(0.0), 0.0);
  EXPECT_NEAR(ErgodicRateRayleigh(1e-12) / (1e-12 / std::log(2.0)), 1.0, 1e-9);  // E[tZ]/ln2
}

// Jensen: E log2(1 + a/(bX+c)) >= log2(1 + a/(b+c)) (convex in X), E log2(1+tZ) <= log2(1+t).
TEST(ErgodicRates, JensenBoundsHoldOnADenseGrid) {
  int checked = 0;
  for (double la = -18; la <= -8; la += 0.5) {
    for (double lb = -20; lb <= -8; lb += 0.5) {
      const double a = std::pow(10.0, la), b = std::pow(10.0, lb), c = 1e-14;
      const SlotLink l{a, b, a * 1e-3, b * 1e3, c};
      EXPECT_GE(RateUavExact(l), RateUavBound(l) * (1 - 1e-13)) << a << " " << b;
      EXPECT_LE(RateEveExact(l), RateEveBound(l) * (1 + 1e-13)) << a << " " << b;
      ++checked;
    }
  }
  EXPECT_GT(checked, 400);
}

TEST(LosGain, FreeSpaceAtAltitude) {
  Scenario s = MakeScenario({});
  // Directly above S at H = 100 m: rho0 / H^2 = 1e-6 / 1e4.
  EXPECT_DOUBLE_EQ(LosGain(s, {0, 0}, {0, 0}), 1e-10);
  // 3-4-5 geometry: horizontal 100*sqrt(3) gives distance^2 = 4e4.
  EXPECT_DOUBLE_EQ(LosGain(s, {100 * std::sqrt(3.0), 0}, {0, 0}), 1e-6 / 4e4);
  // S-E mean gain with kappa = 2 and |wE| = 200 m.
  EXPECT_DOUBLE_EQ(s.SourceEveGain(), 1e-6 / 4e4);
}

// The sanity figures for kappa = 2: hovering above S with mean powers, jamming raises the
// slot secrecy rate (bound) from about 2.0 to 2.8 bps/Hz at LIL -80 dBm and is useless at -70.
TEST(SecrecyRateBound, JammingHelpsAtLil80ButNotAt70) {
  for (double lil : {-80.0, -70.0}) {
    const Scenario s = MakeScenario({{"sigma_rsi2_dbm", lil}});
    const double without = SecrecyRateBound(MakeSlotLink(s, {0, 0}, s.source_power_avg_w, 0.0));
    const double with =
        SecrecyRateBound(MakeSlotLink(s, {0, 0}, s.source_power_avg_w, s.jam_power_avg_w));
    EXPECT_NEAR(without, 2.0, 0.05);
    if (lil == -80.0) {
      EXPECT_NEAR(with, 2.8, 0.05);
    } else {
      EXPECT_LT(with, without);
    }
  }
  // With kappa = 3 jamming lowers it at both levels.
  for (double lil : {-80.0, -70.0}) {
    const Scenario s = MakeScenario({{"sigma_rsi2_dbm", lil}, {"kappa", 3.0}});
    EXPECT_LT(SecrecyRateBound(MakeSlotLink(s, {0, 0}, s.source_power_avg_w, s.jam_power_avg_w)),
              SecrecyRateBound(MakeSlotLink(s, {0, 0}, s.source_power_avg_w, 0.0)));
  }
}

}  // namespace
}  // namespace uavsec
