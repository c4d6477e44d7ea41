#ifndef UAVSEC_PLAN_EXACT_RATES_H_
#define UAVSEC_PLAN_EXACT_RATES_H_

// The exact ergodic rates for any scalar T, Ceres Jets (autodiff) included: the fading models'
// closed forms (model/fading.h) with the Jet derivative of e^x E1(x).

#include <ceres/jet.h>

#include <cmath>
#include <numbers>

#include "uavsec/model/expint.h"
#include "uavsec/model/fading.h"
#include "uavsec/model/scenario.h"

namespace uavsec {

// d/dx [e^x E1(x)] = e^x E1(x) - 1/x carried into the Jet's derivative part.
template <typename T, int N>
struct fading::ScaledExpint1Of<ceres::Jet<T, N>> {
  static ceres::Jet<T, N> Eval(const ceres::Jet<T, N>& x) {
    return ceres::Jet<T, N>(ScaledExpint1(x.a), ScaledExpint1Derivative(x.a) * x.v);
  }
};

// E[R_U] - E[R_E] of one slot at horizontal position q (the paper's model: LoS S-U and U-E,
// Rayleigh loop interference and S-E fading), for any scalar T.
template <typename T>
T ExactSecrecyRateAt(const Scenario& s, double p_s_w, double p_u_w, const T* q) {
  const T h2 = T(s.altitude_m * s.altitude_m);
  const T a = T(p_s_w * s.rho0) / (h2 + q[0] * q[0] + q[1] * q[1]);  // p_S h_SU
  const double b = p_u_w * s.rsi_gain_w, c = s.noise_w;
  T rate_u = fading::LineOfSight::ErgodicRateNats(a / c);
  if (b > 0.0) rate_u += fading::Rayleigh::InterferenceLossNats(a, b, c);
  T rate_e = T(0.0);
  if (p_s_w > 0.0) {
    const T dx = q[0] - s.eve_m.x(), dy = q[1] - s.eve_m.y();
    const T h_ue = T(s.rho0) / (h2 + dx * dx + dy * dy);
    const T t = T(p_s_w * s.SourceEveGain()) / (T(p_u_w) * h_ue + c);
    rate_e = fading::Rayleigh::ErgodicRateNats(t);
  }
  return (rate_u - rate_e) / std::numbers::ln2;
}

}  // namespace uavsec

#endif  // UAVSEC_PLAN_EXACT_RATES_H_
