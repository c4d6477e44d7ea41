#include "uavsec/model/fading_reference.h"

#include <boost/math/quadrature/exp_sinh.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace uavsec::fading {
namespace {

long double LogLaplace(const Model& model, long double x) {
  return std::visit([x](const auto& f) { return f.LogLaplace(x); }, model);
}

}  // namespace

double ErgodicRateReference(const Model& signal, double a, const Model& interference, double b,
                            double c) {
  Validate(signal);
  Validate(interference);
  if (!(a >= 0.0) || !(b >= 0.0) || !(c > 0.0) || std::isinf(a) || std::isinf(b) || std::isinf(c)) {
    throw std::invalid_argument("ErgodicRateReference: need a, b >= 0 and c > 0, all finite");
  }
  if (a == 0.0) return 0.0;
  const long double x_per_s = static_cast<long double>(a) / c;
  const long double y_per_s = static_cast<long double>(b) / c;
  // The integrand tends to E[X] = a/c at s -> 0 and falls like e^{-s}; 1 - M_X = -expm1(ln M_X)
  // keeps its relative accuracy where M_X is close to 1.
  const auto integrand = [&](long double s) -> long double {
    if (s <= 0.0L) return x_per_s;
    const long double one_minus_mx = -std::expm1(LogLaplace(signal, x_per_s * s));
    const long double my = y_per_s > 0.0L ? std::exp(LogLaplace(interference, y_per_s * s)) : 1.0L;
    return my * one_minus_mx * std::exp(-s) / s;
  };
  // One integrator per thread for every call: it builds its abscissas and weights once (further
  // levels when a call needs them), the same values whenever built.
  thread_local boost::math::quadrature::exp_sinh<long double> integrator;
  const long double nats =
      integrator.integrate(integrand, 0.0L, std::numeric_limits<long double>::infinity(), 1e-16L);
  return static_cast<double>(nats / std::numbers::ln2_v<long double>);
}

double ErgodicRateReference(const Model& model, double snr) {
  return ErgodicRateReference(model, snr, LineOfSight{}, 0.0, 1.0);
}

}  // namespace uavsec::fading
