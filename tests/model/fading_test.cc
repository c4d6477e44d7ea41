#include "uavsec/model/fading.h"

#include <gtest/gtest.h>

#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/quadrature/exp_sinh.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/math/special_functions/expint.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "uavsec/model/fading_reference.h"
#include "uavsec/model/rates.h"
#include "uavsec/sample/random.h"

namespace uavsec::fading {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// |value - expected| <= rel max(|expected|, floor): relative, with an absolute floor for rates
// near 0.
void ExpectClose(double value, double expected, double rel, const std::string& what,
                 double floor = 1e-6) {
  EXPECT_NEAR(value, expected, rel * std::max(std::abs(expected), floor)) << what;
}

std::vector<double> LogGrid(double lo_exp10, double hi_exp10, double step) {
  std::vector<double> out;
  for (double e = lo_exp10; e <= hi_exp10 + 1e-9; e += step) out.push_back(std::pow(10.0, e));
  return out;
}

// ---- The reference against the closed forms and the limits -----------------------------------

TEST(FadingReference, RayleighAndLosEqualTheClosedForms) {
  for (double snr : LogGrid(-6, 6, 0.5)) {
    const std::string at = "snr " + std::to_string(snr);
    ExpectClose(ErgodicRateReference(Rayleigh{}, snr), ErgodicRateRayleigh(snr), 1e-10, at);
    ExpectClose(ErgodicRateReference(LineOfSight{}, snr), std::log2(1.0 + snr), 1e-10, at);
  }
  // The paper's UAV rate: LoS signal over Rayleigh loop interference, and LoS over LoS. Where
  // b >> a + c the closed form is a difference of two nearly equal e^x E1(x), accurate to about
  // 1e-15 absolute, not relative: hence the absolute floor of 1 bps/Hz there (as rates_test).
  for (double a : {1e-16, 1e-14, 1e-12, 1e-10}) {
    for (double b : {1e-18, 1e-15, 1e-13, 1e-11, 1e-9}) {
      const double c = 1e-14;
      const std::string at = "a " + std::to_string(a / c) + " b " + std::to_string(b / c);
      ExpectClose(ErgodicRateReference(LineOfSight{}, a, Rayleigh{}, b, c), ErgodicRateRsi(a, b, c),
                  1e-10, at, 1.0);
      ExpectClose(ErgodicRateReference(LineOfSight{}, a, LineOfSight{}, b, c),
                  std::log2(1.0 + a / (b + c)), 1e-10, at);
    }
  }
}

// Rician K -> -inf dB and Nakagami m = 1 are Rayleigh, K -> +inf dB is LoS, on every link role:
// the signal's fading (S-E, S-U) and the interference's (RSI, U-E jamming).
TEST(FadingReference, LimitsEqualTheClosedForms) {
  const std::vector<Model> rayleighs = {Rician::FromDb(-kInf), Rician::FromDb(-200.0),
                                        Nakagami{1.0}};
  const std::vector<Model> loss = {Rician::FromDb(kInf), Rician::FromDb(200.0)};
  for (double snr : LogGrid(-5, 5, 1)) {
    for (const Model& m : rayleighs) {
      ExpectClose(ErgodicRateReference(m, snr), ErgodicRateRayleigh(snr), 1e-10, Describe(m));
    }
    for (const Model& m : loss) {
      ExpectClose(ErgodicRateReference(m, snr), std::log2(1.0 + snr), 1e-10, Describe(m));
    }
  }
  const double c = 1e-14;
  for (double a : {1e-15, 1e-13, 1e-11}) {
    for (double b : {1e-16, 1e-14, 1e-12}) {
      for (const Model& m : rayleighs) {  // Rayleigh interference under a LoS signal
        ExpectClose(ErgodicRateReference(LineOfSight{}, a, m, b, c), ErgodicRateRsi(a, b, c), 1e-10,
                    Describe(m));
      }
      for (const Model& m : loss) {  // LoS signal (S-U), LoS interference (U-E)
        ExpectClose(ErgodicRateReference(m, a, Rayleigh{}, b, c), ErgodicRateRsi(a, b, c), 1e-10,
                    Describe(m));
        ExpectClose(ErgodicRateReference(Rayleigh{}, a, m, b, c), ErgodicRateRayleigh(a / (b + c)),
                    1e-10, Describe(m));
      }
    }
  }
}

TEST(FadingReference, RejectsBadModelsAndPowers) {
  EXPECT_THROW(ErgodicRateReference(Nakagami{0.75}, 1.0), std::invalid_argument);
  EXPECT_THROW(ErgodicRateReference(Nakagami{0.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(ErgodicRateReference(Rician{-1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(ErgodicRateReference(Rayleigh{}, 1.0, Rayleigh{}, -1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(ErgodicRateReference(Rayleigh{}, 1.0, Rayleigh{}, 1.0, 0.0), std::invalid_argument);
  EXPECT_EQ(ErgodicRateReference(Rician{10.0}, 0.0), 0.0);
  for (const Model& m : {Model(Rician::FromDb(-kInf)), Model(Rician::FromDb(kInf)),
                         Model(Nakagami{0.5}), Model(Nakagami{7.5}), Model(LineOfSight{})}) {
    EXPECT_NO_THROW(Validate(m)) << Describe(m);
  }
  for (const Model& m : {Model(Rician{std::nan("")}), Model(Nakagami{kInf}),
                         Model(Nakagami{std::nan("")}), Model(Nakagami{1.25})}) {
    EXPECT_THROW(Validate(m), std::invalid_argument) << Describe(m);
  }
  try {
    Validate(Nakagami{0.75});
    ADD_FAILURE() << "m = 0.75 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Nakagami m = 0.75"), std::string::npos) << e.what();
  }
}

// ---- A second method: the survival function of G, and Nakagami's closed form ------------------

// P(G > g): 2 (K + 1) G is non-central chi-squared (2 degrees of freedom, non-centrality 2K);
// m G is Gamma(m, 1).
double Survival(const Model& model, double g) {
  if (const auto* r = std::get_if<Rician>(&model)) {
    const boost::math::non_central_chi_squared dist(2.0, 2.0 * r->k);
    return boost::math::cdf(boost::math::complement(dist, 2.0 * (r->k + 1.0) * g));
  }
  if (const auto* n = std::get_if<Nakagami>(&model)) return boost::math::gamma_q(n->m, n->m * g);
  ADD_FAILURE() << "no survival function for " << Describe(model);
  return 0.0;
}

// The density of G.
double Density(const Model& model, double g) {
  if (const auto* r = std::get_if<Rician>(&model)) {
    const boost::math::non_central_chi_squared dist(2.0, 2.0 * r->k);
    return 2.0 * (r->k + 1.0) * boost::math::pdf(dist, 2.0 * (r->k + 1.0) * g);
  }
  if (const auto* n = std::get_if<Nakagami>(&model)) {
    return n->m * boost::math::gamma_p_derivative(n->m, n->m * g);
  }
  ADD_FAILURE() << "no density for " << Describe(model);
  return 0.0;
}

// int_0^inf f, as tanh-sinh on [0, 1] (where the mass of a unit-mean gain sits) plus exp-sinh on
// [1, inf).
template <typename F>
double IntegrateHalfLine(const F& f, double tolerance = 1e-14) {
  boost::math::quadrature::tanh_sinh<double> head;
  boost::math::quadrature::exp_sinh<double> tail;
  return head.integrate(f, 0.0, 1.0, tolerance) + tail.integrate(f, 1.0, kInf, tolerance);
}

// E ln(1 + t G) = int_0^inf t / (1 + t g) P(G > g) dg (integration by parts).
double RateNatsBySurvival(const Model& model, double t, double tolerance = 1e-14) {
  return IntegrateHalfLine([&](double g) { return t / (1.0 + t * g) * Survival(model, g); },
                           tolerance);
}

TEST(FadingReference, MatchesTheSurvivalFunctionIntegral) {
  const std::vector<Model> models = {Rician::FromDb(-10), Rician::FromDb(0), Rician::FromDb(7),
                                     Rician::FromDb(20),  Nakagami{0.5},     Nakagami{1.5},
                                     Nakagami{2},         Nakagami{3.5}};
  for (const Model& m : models) {
    for (double t : LogGrid(-4, 4, 1)) {
      ExpectClose(ErgodicRateReference(m, t), RateNatsBySurvival(m, t) / std::numbers::ln2, 1e-10,
                  Describe(m) + " t " + std::to_string(t));
    }
  }
}

// Integer m: E ln(1 + t G) = e^mu sum_{k=1}^{m} E_k(mu), mu = m / t (Alouini & Goldsmith 1999).
TEST(FadingReference, NakagamiIntegerMatchesItsClosedForm) {
  for (int m : {1, 2, 3, 5}) {
    for (double t : LogGrid(-1, 5, 0.5)) {
      const double mu = m / t;
      double nats = 0.0;
      for (int k = 1; k <= m; ++k) nats += std::exp(mu) * boost::math::expint(k, mu);
      ExpectClose(ErgodicRateReference(Nakagami{static_cast<double>(m)}, t),
                  nats / std::numbers::ln2, 1e-10,
                  "m " + std::to_string(m) + " t " + std::to_string(t));
    }
  }
}

// Two fading links: E ln(1 + a G/(b H + c)) = int f_H(y) E_G ln(1 + a G/(b y + c)) dy, nested.
TEST(FadingReference, TwoFadingLinksMatchANestedQuadrature) {
  struct Case {
    Model signal, interference;
    double a, b, c;
  };
  const std::vector<Case> cases = {
      {Rician::FromDb(10), Nakagami{2}, 1e-12, 1e-13, 1e-14},
      {Nakagami{1.5}, Rician::FromDb(3), 3e-13, 1e-14, 1e-14},
      {Rician::FromDb(0), Rician::FromDb(5), 1e-11, 2e-12, 1e-13},
  };
  // Tolerances of 1e-12 on both levels (double-exponential quadrature is far more accurate than
  // its error estimate once converged) keep this to about a second.
  for (const Case& k : cases) {
    const double nested = IntegrateHalfLine(
        [&](double y) {
          return Density(k.interference, y) *
                 RateNatsBySurvival(k.signal, k.a / (k.b * y + k.c), 1e-12);
        },
        1e-12);
    ExpectClose(ErgodicRateReference(k.signal, k.a, k.interference, k.b, k.c),
                nested / std::numbers::ln2, 1e-10,
                Describe(k.signal) + " over " + Describe(k.interference));
  }
}

// ---- The samplers
// --------------------------------------------------------------------------------

// The words of draw `i` of link `link`: one Philox output per draw (4 words, enough for every
// model tested here), from a stream of this test's own.
PhiloxCounter DrawWords(std::uint64_t i, std::uint32_t link) {
  return PhiloxReference(
      {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i >> 32), link, 0xfad1u},
      KeyFromSeed(20261216));
}

double Draw(const Model& model, std::uint64_t i, std::uint32_t link) {
  const PhiloxCounter w = DrawWords(i, link);
  return Gain(model, [&](int word) { return w.at(static_cast<std::size_t>(word)); });
}

struct MeanAndError {
  double mean, stderr_;
};
template <typename F>
MeanAndError MonteCarlo(int n, const F& sample) {
  double sum = 0.0, sumsq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = sample(static_cast<std::uint64_t>(i));
    sum += x, sumsq += x * x;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sumsq / n - mean * mean) / (n - 1))};
}

TEST(FadingSamplers, RayleighSpecialCasesDrawTheSameNumbers) {
  for (std::uint64_t i = 0; i < 1000; ++i) {
    const double rayleigh = Draw(Rayleigh{}, i, 0);
    EXPECT_EQ(Draw(Nakagami{1.0}, i, 0), rayleigh);  // bit for bit
    EXPECT_NEAR(Draw(Rician{0.0}, i, 0), rayleigh, 1e-15 * std::max(1.0, rayleigh));
    EXPECT_EQ(Draw(Rician::FromDb(kInf), i, 0), 1.0);
    EXPECT_EQ(Draw(LineOfSight{}, i, 0), 1.0);
  }
  EXPECT_EQ(Words(Rayleigh{}), 1);
  EXPECT_EQ(Words(Rician{3.0}), 2);
  EXPECT_EQ(Words(Nakagami{0.5}), 2);
  EXPECT_EQ(Words(Nakagami{2.0}), 2);
  EXPECT_EQ(Words(Nakagami{2.5}), 4);
}

// E[G] = 1 and E[G^2] = 1 + (2K + 1)/(K + 1)^2 (Rician), 1 + 1/m (Nakagami), within 4 standard
// errors: the law of each transform, not only its mean rate.
TEST(FadingSamplers, GainMomentsMatchTheirClosedForms) {
  constexpr int kDraws = 40000;
  struct Case {
    Model model;
    double second_moment;
  };
  std::vector<Case> cases;
  for (double k_db : {-5.0, 0.0, 6.0, 15.0}) {
    const double k = std::pow(10.0, k_db / 10.0);
    cases.push_back({Rician{k}, 1.0 + (2.0 * k + 1.0) / ((k + 1.0) * (k + 1.0))});
  }
  for (double m : {0.5, 1.0, 1.5, 2.0, 2.5}) cases.push_back({Nakagami{m}, 1.0 + 1.0 / m});
  for (const Case& c : cases) {
    const MeanAndError g = MonteCarlo(kDraws, [&](std::uint64_t i) { return Draw(c.model, i, 1); });
    const MeanAndError g2 = MonteCarlo(kDraws, [&](std::uint64_t i) {
      const double x = Draw(c.model, i, 1);
      return x * x;
    });
    EXPECT_NEAR(g.mean, 1.0, 4.0 * g.stderr_) << Describe(c.model);
    EXPECT_NEAR(g2.mean, c.second_moment, 4.0 * g2.stderr_) << Describe(c.model);
  }
}

// Monte Carlo of every model as the signal's fading and a few as the interference's, on a small
// grid of slots, within 4 standard errors of the reference.
TEST(FadingSamplers, MonteCarloRatesMatchTheReference) {
  constexpr int kDraws = 20000;
  const std::vector<Model> signals = {LineOfSight{},      Rayleigh{},    Rician::FromDb(0),
                                      Rician::FromDb(10), Nakagami{0.5}, Nakagami{1.5},
                                      Nakagami{2.5}};
  const std::vector<Model> interferences = {Rayleigh{}, Rician::FromDb(5), Nakagami{0.5},
                                            LineOfSight{}};
  struct Slot {
    double a, b, c;
  };
  const std::vector<Slot> slots = {
      {1e-12, 1e-13, 1e-14}, {1e-14, 1e-15, 1e-13}, {1e-10, 0.0, 1e-13}};
  int checked = 0;
  for (const Slot& s : slots) {
    for (const Model& g : signals) {
      for (const Model& h : interferences) {
        const MeanAndError mc = MonteCarlo(kDraws, [&](std::uint64_t i) {
          return std::log2(1.0 + s.a * Draw(g, i, 2) / (s.b * Draw(h, i, 3) + s.c));
        });
        const double reference = ErgodicRateReference(g, s.a, h, s.b, s.c);
        EXPECT_NEAR(mc.mean, reference, std::max(4.0 * mc.stderr_, 1e-12))
            << Describe(g) << " over " << Describe(h) << ", a/c " << s.a / s.c << ", b/c "
            << s.b / s.c;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 84);
}

}  // namespace
}  // namespace uavsec::fading
