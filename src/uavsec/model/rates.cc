#include "uavsec/model/rates.h"

#include <cmath>
#include <numbers>

#include "uavsec/model/expint.h"

namespace uavsec {

double LosGain(const Scenario& s, const Eigen::Vector2d& q_m, const Eigen::Vector2d& ground_m) {
  return s.rho0 / (s.altitude_m * s.altitude_m + (q_m - ground_m).squaredNorm());
}

SlotLink MakeSlotLink(const Scenario& s, const Eigen::Vector2d& q_m, double p_s_w, double p_u_w) {
  return SlotLink{
      .signal_u_w = p_s_w * LosGain(s, q_m, Eigen::Vector2d::Zero()),
      .rsi_u_w = p_u_w * s.rsi_gain_w,
      .signal_e_w = p_s_w * s.SourceEveGain(),
      .jam_e_w = p_u_w * LosGain(s, q_m, s.eve_m),
      .noise_w = s.noise_w,
  };
}

double RateUavBound(const SlotLink& l) {
  return std::log1p(l.signal_u_w / (l.rsi_u_w + l.noise_w)) / std::numbers::ln2;
}

double RateEveBound(const SlotLink& l) {
  return std::log1p(l.signal_e_w / (l.jam_e_w + l.noise_w)) / std::numbers::ln2;
}

double ErgodicRateRsi(double signal_w, double rsi_w, double noise_w) {
  if (signal_w <= 0.0) return 0.0;
  const double a = signal_w, b = rsi_w, c = noise_w;
  if (b <= 0.0) return std::log1p(a / c) / std::numbers::ln2;
  return (std::log1p(a / c) + ScaledExpint1((a + c) / b) - ScaledExpint1(c / b)) /
         std::numbers::ln2;
}

double ErgodicRateRayleigh(double snr) {
  if (snr <= 0.0) return 0.0;
  return ScaledExpint1(1.0 / snr) / std::numbers::ln2;
}

ExactRateSlopes ExactRateDerivatives(const Scenario& s, const Eigen::Vector2d& q_m, double p_s_w,
                                     double p_u_w) {
  using std::numbers::ln2;
  const double h_su = LosGain(s, q_m, Eigen::Vector2d::Zero());
  const double h_ue = LosGain(s, q_m, s.eve_m);
  const double c = s.noise_w, b = p_u_w * s.rsi_gain_w, a = p_s_w * h_su;
  const double k = s.SourceEveGain() / (p_u_w * h_ue + c);  // t = k p_S
  const double t = k * p_s_w;
  ExactRateSlopes d{};
  d.du_dps = b > 0.0 ? h_su * ScaledExpint1((a + c) / b) / (b * ln2) : h_su / ((c + a) * ln2);
  // r(y)/p_S = k r(y) y, which tends to k as p_S -> 0.
  d.de_dps = t > 0.0 ? k * OneMinusXScaledExpint1(1.0 / t) / t / ln2 : k / ln2;
  if (b > 0.0) {
    d.du_dpu = s.rsi_gain_w *
               (OneMinusXScaledExpint1((a + c) / b) - OneMinusXScaledExpint1(c / b)) / (b * ln2);
  } else {
    d.du_dpu = -s.rsi_gain_w * a / (c * (a + c) * ln2);
  }
  d.de_dpu = t > 0.0 ? -OneMinusXScaledExpint1(1.0 / t) * h_ue / ((p_u_w * h_ue + c) * ln2) : 0.0;
  return d;
}

double RateUavExact(const SlotLink& l) {
  return ErgodicRateRsi(l.signal_u_w, l.rsi_u_w, l.noise_w);
}

double RateEveExact(const SlotLink& l) {
  return ErgodicRateRayleigh(l.signal_e_w / (l.jam_e_w + l.noise_w));
}

}  // namespace uavsec
