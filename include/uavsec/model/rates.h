#ifndef UAVSEC_MODEL_RATES_H_
#define UAVSEC_MODEL_RATES_H_

#include <Eigen/Core>

#include "uavsec/model/scenario.h"

namespace uavsec {

// LoS gain from ground point `ground_m` to the UAV at horizontal position `q_m`, altitude H:
// rho0 / (H^2 + |q - w|^2).
double LosGain(const Scenario& s, const Eigen::Vector2d& q_m, const Eigen::Vector2d& ground_m);

// The received powers of one slot, from which every rate of the paper follows.
struct SlotLink {
  double signal_u_w;  // p_S h_SU: source power received at the UAV
  double rsi_u_w;     // p_U sigma_RSI^2: mean residual self-interference at the UAV
  double signal_e_w;  // p_S rho0 |wE|^-kappa: mean source power received at E (Rayleigh)
  double jam_e_w;     // p_U h_UE: jamming power received at E
  double noise_w;
};

SlotLink MakeSlotLink(const Scenario& s, const Eigen::Vector2d& q_m, double p_s_w, double p_u_w);

// E anywhere in the disc of radius r = eve_radius_m around wE: the gains of E's links at their
// worst for secrecy, each over the whole disc. S-E is a ground-to-ground link, rho0 d^-kappa
// (Section II), largest at the disc's point nearest S, d = |wE| - r (>= 1 m, MakeScenario);
// the jamming gain rho0 / (H^2 + |q - e|^2) is smallest at the point farthest from q
// horizontally, |q - e| = |q - wE| + r (triangle inequality). Both are the nominal gains at r = 0,
// bit for bit.
double WorstSourceEveGain(const Scenario& s);
double WorstUavEveGain(const Scenario& s, const Eigen::Vector2d& q_m);
// MakeSlotLink with those gains: E's bound rate (6) of this link is at least that of every E in
// the disc (it grows with the S-E gain and falls with the jamming gain), so its secrecy rate
// bound (7) is at most every position's.
SlotLink MakeWorstSlotLink(const Scenario& s, const Eigen::Vector2d& q_m, double p_s_w,
                           double p_u_w);

// Eq. (5): Jensen lower bound of the UAV's ergodic rate, log2(1 + pS hSU / (pU sigma^2 + noise)).
double RateUavBound(const SlotLink& l);
// Eq. (6): Jensen upper bound of E's ergodic rate, log2(1 + pS rho0|wE|^-k / (pU hUE + noise)).
double RateEveBound(const SlotLink& l);
// Eq. (7) without [.]^+: the slot's bound on the secrecy rate.
inline double SecrecyRateBound(const SlotLink& l) { return RateUavBound(l) - RateEveBound(l); }

// Exact ergodic rates (bps/Hz) of the paper's model, from the Rayleigh model's closed forms
// (fading.h), through e^x E1(x). With X ~ Exp(1) the RSI gain and Z ~ Exp(1) the S-E fading:
//   E[log2(1 + a/(bX + c))] = [ln((a+c)/c) + g((a+c)/b) - g(c/b)] / ln 2,  g(x) = e^x E1(x);
//   E[log2(1 + tZ)]        = g(1/t) / ln 2.
double RateUavExact(const SlotLink& l);
double RateEveExact(const SlotLink& l);

// Derivatives of the exact ergodic rates (bps/Hz per W), in closed form:
//   d/dp_S E R_U = h_SU g(x) / (b ln 2),            x = (p_S h_SU + c)/b, b = p_U sigma_RSI^2
//   d/dp_S E R_E = r(y) / (p_S ln 2),               y = 1/t, r(y) = 1 - y g(y)
//   d/dp_U E R_U = sigma_RSI^2 [r(x1) - r(x0)] / (b ln 2), x1 = (a + c)/b, x0 = c/b
//   d/dp_U E R_E = -r(y) h_UE / ((p_U h_UE + c) ln 2)
// with the limits at b = 0 and p_S = 0 taken exactly.
struct ExactRateSlopes {
  double du_dps, de_dps, du_dpu, de_dpu;
};
ExactRateSlopes ExactRateDerivatives(const Scenario& s, const Eigen::Vector2d& q_m, double p_s_w,
                                     double p_u_w);

// The same closed forms on bare arguments, in bits (fading::Rayleigh's, over ln 2).
double ErgodicRateRsi(double signal_w, double rsi_w, double noise_w);
double ErgodicRateRayleigh(double snr);

}  // namespace uavsec

#endif  // UAVSEC_MODEL_RATES_H_
