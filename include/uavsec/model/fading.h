#ifndef UAVSEC_MODEL_FADING_H_
#define UAVSEC_MODEL_FADING_H_

// The small-scale fading models: per model, the power gain G (unit mean, so a link's mean gain
// stays its path-loss gain), its Laplace transform E[exp(-x G)] for the references
// (fading_reference.h), the exact ergodic rate where a closed form exists (templated, so Ceres
// Jets flow through it; plan/exact_rates.h supplies the Jet derivative of e^x E1(x)), and the
// sampling transform from Philox words, scalar (Gain) and over a batch of draws (BatchGains, what
// the vectorized truth kernel calls: the same operations in the same order, so both give the
// same bits). Each model names the words one draw consumes, in order; which words of a Philox
// output feed which link is sample/random.h's PaperDraws and TruthDraws.
//
// Adding a model: a struct here with Words, Describe, Validate, MeanGain, Gain, BatchGains and
// LogLaplace, an alternative of Model, and its tests; the code that takes a Model visits it.

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <variant>

#include "uavsec/model/expint.h"

namespace uavsec::fading {

// A uniform on (0, 1] from one 32-bit Philox word, (w + 1) 2^-32, so log(u) is always finite.
template <typename Real>
inline Real UniformFromWord(std::uint32_t word) {
  return (static_cast<Real>(word) + Real(1)) * static_cast<Real>(0x1p-32);
}

// An Exp(1) variate -ln u from one word.
template <typename Real>
inline Real ExponentialFromWord(std::uint32_t word) {
  return -std::log(UniformFromWord<Real>(word));
}

// Whether x is finite, told by its exponent bits: the batch transforms are compiled with
// -ffast-math (sample/truth_kernel.cc), under which std::isinf folds to false.
inline bool IsFiniteBits(double x) {
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ull;
  return (std::bit_cast<std::uint64_t>(x) & kExponent) != kExponent;
}

// BatchGains(word, gain) of every model: gain[j] for the draws j in [0, kBatch), word(i) pointing
// to word i of each draw (word(i)[j]). Forced inline, so that each instruction-set build of the
// truth kernel compiles the loops for its own vector width.
#define UAVSEC_BATCH_GAINS [[gnu::always_inline]] inline

// e^x E1(x) for T = double; plan/exact_rates.h specializes it for Ceres Jets.
template <typename T>
struct ScaledExpint1Of {
  static T Eval(const T& x) { return ScaledExpint1(x); }
};

// Deterministic gain G = 1 (the paper's S-U and U-E links).
struct LineOfSight {
  static constexpr int kWords = 0;
  int Words() const { return kWords; }
  static std::string Describe() { return "LoS"; }
  static void Validate() {}
  static constexpr double MeanGain() { return 1.0; }
  template <typename Real, typename WordAt>
  static Real Gain(const WordAt& /*word*/) {
    return Real(1);
  }
  template <int kBatch, typename BatchWordAt>
  UAVSEC_BATCH_GAINS static void BatchGains(const BatchWordAt& /*word*/, double* __restrict gain) {
    for (int j = 0; j < kBatch; ++j) gain[j] = 1.0;
  }
  // ln E[exp(-x G)] = -x.
  static long double LogLaplace(long double x) { return -x; }
  // E ln(1 + snr G) = ln(1 + snr).
  template <typename T>
  static T ErgodicRateNats(const T& snr) {
    using std::log1p;
    return log1p(snr);
  }
};

// G ~ Exp(1): Rayleigh amplitude (the paper's loop interference and S-E fading). Its closed
// forms all go through the moments E[1/(x + G)] = e^x E1(x) and E[G/(x + G)] = 1 - x e^x E1(x).
struct Rayleigh {
  enum Word : int { kExponential = 0, kWords };  // -ln u of word 0
  int Words() const { return kWords; }
  static std::string Describe() { return "Rayleigh"; }
  static void Validate() {}
  static constexpr double MeanGain() { return 1.0; }
  template <typename Real, typename WordAt>
  static Real Gain(const WordAt& word) {
    return GainFromWord<Real>(word(kExponential));
  }
  // The same from the one word itself (what the vectorized kernels call).
  template <typename Real>
  static Real GainFromWord(std::uint32_t exponential_word) {
    return ExponentialFromWord<Real>(exponential_word);
  }
  template <int kBatch, typename BatchWordAt>
  UAVSEC_BATCH_GAINS static void BatchGains(const BatchWordAt& word, double* __restrict gain) {
    const std::uint32_t* __restrict w = word(kExponential);
    for (int j = 0; j < kBatch; ++j) gain[j] = GainFromWord<double>(w[j]);
  }
  // ln E[exp(-x G)] = -ln(1 + x).
  static long double LogLaplace(long double x) { return -std::log1p(x); }

  // E[1/(x + G)] = e^x E1(x), x > 0.
  template <typename T>
  static T InverseMean(const T& x) {
    return ScaledExpint1Of<T>::Eval(x);
  }
  // E[G/(x + G)] = 1 - x e^x E1(x), x > 0 (the elasticity t d/dt of E ln(1 + tG) at t = 1/x).
  static double FractionMean(double x) { return OneMinusXScaledExpint1(x); }

  // E ln(1 + snr G) = e^{1/snr} E1(1/snr); 0 at snr <= 0.
  template <typename T>
  static T ErgodicRateNats(const T& snr) {
    if (snr <= T(0.0)) return T(0.0);
    return InverseMean(T(1.0) / snr);
  }
  // E ln(1 + a / (b G + c)) with G this model's gain on the interference (a > 0 signal, b >= 0
  // mean interference, c > 0 noise) = ln((a + c)/c) + e^x1 E1(x1) - e^x0 E1(x0),
  // x1 = (a + c)/b, x0 = c/b; ln(1 + a/c) at b = 0, and 0 at a <= 0.
  template <typename T>
  static T RateOverInterferenceNats(const T& a, double b, double c) {
    using std::log1p;
    if (a <= T(0.0)) return T(0.0);
    if (b <= 0.0) return log1p(a / c);
    return LineOfSight::ErgodicRateNats(a / c) + InverseMean((a + c) / b) - InverseMean(c / b);
  }
  // What the fading interference costs against none, for b > 0:
  // E ln(1 + a/(b G + c)) - ln(1 + a/c) = e^x1 E1(x1) - e^x0 E1(x0) <= 0. The planner's P&T-exact
  // cost (plan/exact_rates.h) adds it to ln(1 + a/c); that grouping and the one above differ in
  // the last bit, and each is kept so that the designs and evaluations stay bit for bit.
  template <typename T>
  static T InterferenceLossNats(const T& a, double b, double c) {
    return InverseMean((a + c) / b) - InverseMean(c / b);
  }
};

// Rician with K-factor k (linear; +inf is LoS): G = |sqrt(k/(k+1)) + CN(0, 1/(k+1))|^2, the
// scattered part drawn as sqrt(E) e^{i phi}, E = -ln u, phi = 2 pi u' (Box-Muller). Expanded,
// G = (k + E + 2 sqrt(k E) cos phi) / (k + 1): one logarithm, one square root and one cosine, the
// form the vectorized truth kernel computes too (Finite()). K = 0 is Rayleigh, the same draws.
struct Rician {
  enum Word : int { kScatterPower = 0, kScatterPhase, kWords };
  double k;
  static Rician FromDb(double k_db) { return Rician{std::pow(10.0, k_db / 10.0)}; }
  int Words() const { return kWords; }
  std::string Describe() const;  // "Rician K = 10 dB"
  void Validate() const;         // std::invalid_argument unless K >= 0 (linear, +inf allowed)
  static constexpr double MeanGain() { return 1.0; }
  // The transform at a finite k, its constants computed once per link.
  template <typename Real>
  struct FiniteTransform {
    Real k, two_sqrt_k, inv_k1;
    Real operator()(std::uint32_t power_word, std::uint32_t phase_word) const {
      const Real scatter_power = ExponentialFromWord<Real>(power_word);
      const Real phase =
          static_cast<Real>(2.0 * std::numbers::pi) * UniformFromWord<Real>(phase_word);
      const Real g =
          (k + scatter_power + two_sqrt_k * std::sqrt(scatter_power) * std::cos(phase)) * inv_k1;
      // G >= 0 exactly: (sqrt k - sqrt E)^2 <= k + E + 2 sqrt(k E) cos phi; rounding at the
      // cancellation (E = k, phi = pi) must not take it below 0.
      return g > Real(0) ? g : Real(0);
    }
  };
  template <typename Real>
  FiniteTransform<Real> Finite() const {
    return {static_cast<Real>(k), static_cast<Real>(2.0 * std::sqrt(k)),
            static_cast<Real>(1.0 / (k + 1.0))};
  }
  template <typename Real, typename WordAt>
  Real Gain(const WordAt& word) const {
    if (std::isinf(k)) return Real(1);
    return Finite<Real>()(word(kScatterPower), word(kScatterPhase));
  }
  template <int kBatch, typename BatchWordAt>
  UAVSEC_BATCH_GAINS void BatchGains(const BatchWordAt& word, double* __restrict gain) const {
    if (!IsFiniteBits(k)) return LineOfSight::BatchGains<kBatch>(word, gain);
    const std::uint32_t* __restrict power = word(kScatterPower);
    const std::uint32_t* __restrict phase = word(kScatterPhase);
    const FiniteTransform<double> f = Finite<double>();
    for (int j = 0; j < kBatch; ++j) gain[j] = f(power[j], phase[j]);
  }
  // ln E[exp(-x G)] = ln((k+1)/(k+1+x)) - k x/(k+1+x).
  long double LogLaplace(long double x) const {
    if (std::isinf(k)) return -x;
    const long double k1 = static_cast<long double>(k) + 1.0L;
    return -std::log1p(x / k1) - static_cast<long double>(k) * x / (k1 + x);
  }
};

// Nakagami-m amplitude, G ~ Gamma(m, 1/m), for m a positive multiple of 1/2: the sum of floor(m)
// exponentials and, for half-integer m, one Gamma(1/2) = -ln u cos^2(2 pi u') (a squared
// Gaussian / 2), all over m. The exponentials' sum is taken as -ln of their uniforms' product, one
// logarithm per draw (the vectorized truth kernel's form too); the product of at most 20 uniforms
// >= 2^-32 stays a normal double, so it is formed in double. m = 1 is Rayleigh, the same draws
// bit for bit.
struct Nakagami {
  double m;
  // Words of one draw: [0, floor(m)) the exponentials, then (half-integer m) the last two.
  int Exponentials() const { return static_cast<int>(std::floor(m)); }
  bool HalfInteger() const { return m != std::floor(m); }
  int HalfExponentialWord() const { return Exponentials(); }
  int HalfPhaseWord() const { return Exponentials() + 1; }
  int Words() const { return Exponentials() + (HalfInteger() ? 2 : 0); }
  std::string Describe() const;  // "Nakagami m = 1.5"
  void Validate() const;         // std::invalid_argument unless m is 0.5, 1, 1.5, ...
  static constexpr double MeanGain() { return 1.0; }
  // The Gamma(1/2) part: -ln u cos^2(2 pi u').
  template <typename Real>
  static Real HalfGain(std::uint32_t exponential_word, std::uint32_t phase_word) {
    const Real c =
        std::cos(static_cast<Real>(2.0 * std::numbers::pi) * UniformFromWord<Real>(phase_word));
    return ExponentialFromWord<Real>(exponential_word) * c * c;
  }
  template <typename Real, typename WordAt>
  Real Gain(const WordAt& word) const {
    double product = 1.0;
    for (int i = 0; i < Exponentials(); ++i) product *= UniformFromWord<double>(word(i));
    Real sum = static_cast<Real>(-std::log(product));
    if (HalfInteger()) sum += HalfGain<Real>(word(HalfExponentialWord()), word(HalfPhaseWord()));
    return sum / static_cast<Real>(m);
  }
  template <int kBatch, typename BatchWordAt>
  UAVSEC_BATCH_GAINS void BatchGains(const BatchWordAt& word, double* __restrict gain) const {
    const int exponentials = Exponentials();
    if (exponentials > 0) {
      const std::uint32_t* __restrict w0 = word(0);
      for (int j = 0; j < kBatch; ++j) gain[j] = UniformFromWord<double>(w0[j]);
      for (int i = 1; i < exponentials; ++i) {
        const std::uint32_t* __restrict wi = word(i);
        for (int j = 0; j < kBatch; ++j) gain[j] *= UniformFromWord<double>(wi[j]);
      }
      for (int j = 0; j < kBatch; ++j) gain[j] = -std::log(gain[j]);
    } else {
      for (int j = 0; j < kBatch; ++j) gain[j] = 0.0;
    }
    if (HalfInteger()) {
      const std::uint32_t* __restrict exponential = word(HalfExponentialWord());
      const std::uint32_t* __restrict phase = word(HalfPhaseWord());
      for (int j = 0; j < kBatch; ++j) gain[j] += HalfGain<double>(exponential[j], phase[j]);
    }
    const double m_value = m;
    for (int j = 0; j < kBatch; ++j) gain[j] /= m_value;
  }
  // ln E[exp(-x G)] = -m ln(1 + x/m).
  long double LogLaplace(long double x) const {
    return -static_cast<long double>(m) * std::log1p(x / static_cast<long double>(m));
  }
};

// One of the models, for code that picks a model at run time.
using Model = std::variant<LineOfSight, Rayleigh, Rician, Nakagami>;

// The model's Validate: throws std::invalid_argument naming the parameter and its range unless
// Rician K >= 0 (linear, +inf allowed) and Nakagami m is a finite positive multiple of 1/2. Every
// model's Gain, Words and LogLaplace assume a valid model.
void Validate(const Model& model);

// The model's Describe: "LoS", "Rayleigh", "Rician K = 10 dB", "Nakagami m = 1.5".
std::string Describe(const Model& model);

// The model's words per draw.
inline int Words(const Model& model) {
  return std::visit([](const auto& f) { return f.Words(); }, model);
}

// One draw of G from words word(0), ..., word(Words(model) - 1) (scalar; the truth kernel
// visits the model's BatchGains instead).
template <typename WordAt>
double Gain(const Model& model, const WordAt& word) {
  return std::visit([&](const auto& f) { return f.template Gain<double>(word); }, model);
}

}  // namespace uavsec::fading

#undef UAVSEC_BATCH_GAINS

#endif  // UAVSEC_MODEL_FADING_H_
