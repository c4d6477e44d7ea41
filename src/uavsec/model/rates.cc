#include "uavsec/model/rates.h"

#include <cmath>
#include <numbers>

#include "uavsec/model/fading.h"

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

double WorstSourceEveGain(const Scenario& s) {
  if (!s.HasEveUncertainty()) return s.SourceEveGain();
  return s.rho0 * std::pow(s.eve_m.norm() - s.eve_radius_m, -s.kappa);
}

double WorstUavEveGain(const Scenario& s, const Eigen::Vector2d& q_m) {
  if (!s.HasEveUncertainty()) return LosGain(s, q_m, s.eve_m);
  const double farthest_m = (q_m - s.eve_m).norm() + s.eve_radius_m;
  return s.rho0 / (s.altitude_m * s.altitude_m + farthest_m * farthest_m);
}

SlotLink MakeWorstSlotLink(const Scenario& s, const Eigen::Vector2d& q_m, double p_s_w,
                           double p_u_w) {
  SlotLink l = MakeSlotLink(s, q_m, p_s_w, p_u_w);
  l.signal_e_w = p_s_w * WorstSourceEveGain(s);
  l.jam_e_w = p_u_w * WorstUavEveGain(s, q_m);
  return l;
}

double RateUavBound(const SlotLink& l) {
  return std::log1p(l.signal_u_w / (l.rsi_u_w + l.noise_w)) / std::numbers::ln2;
}

double RateEveBound(const SlotLink& l) {
  return std::log1p(l.signal_e_w / (l.jam_e_w + l.noise_w)) / std::numbers::ln2;
}

double ErgodicRateRsi(double signal_w, double rsi_w, double noise_w) {
  return fading::Rayleigh::RateOverInterferenceNats(signal_w, rsi_w, noise_w) / std::numbers::ln2;
}

double ErgodicRateRayleigh(double snr) {
  return fading::Rayleigh::ErgodicRateNats(snr) / std::numbers::ln2;
}

ExactRateSlopes ExactRateDerivatives(const Scenario& s, const Eigen::Vector2d& q_m, double p_s_w,
                                     double p_u_w) {
  using fading::Rayleigh;
  using std::numbers::ln2;
  const double h_su = LosGain(s, q_m, Eigen::Vector2d::Zero());
  const double h_ue = LosGain(s, q_m, s.eve_m);
  const double c = s.noise_w, b = p_u_w * s.rsi_gain_w, a = p_s_w * h_su;
  const double k = s.SourceEveGain() / (p_u_w * h_ue + c);  // t = k p_S
  const double t = k * p_s_w;
  ExactRateSlopes d{};
  d.du_dps =
      b > 0.0 ? h_su * Rayleigh::InverseMean((a + c) / b) / (b * ln2) : h_su / ((c + a) * ln2);
  // r(y)/p_S = k r(y) y, which tends to k as p_S -> 0.
  d.de_dps = t > 0.0 ? k * Rayleigh::FractionMean(1.0 / t) / t / ln2 : k / ln2;
  if (b > 0.0) {
    d.du_dpu = s.rsi_gain_w *
               (Rayleigh::FractionMean((a + c) / b) - Rayleigh::FractionMean(c / b)) / (b * ln2);
  } else {
    d.du_dpu = -s.rsi_gain_w * a / (c * (a + c) * ln2);
  }
  d.de_dpu = t > 0.0 ? -Rayleigh::FractionMean(1.0 / t) * h_ue / ((p_u_w * h_ue + c) * ln2) : 0.0;
  return d;
}

double RateUavExact(const SlotLink& l) {
  return ErgodicRateRsi(l.signal_u_w, l.rsi_u_w, l.noise_w);
}

double RateEveExact(const SlotLink& l) {
  return ErgodicRateRayleigh(l.signal_e_w / (l.jam_e_w + l.noise_w));
}

}  // namespace uavsec
