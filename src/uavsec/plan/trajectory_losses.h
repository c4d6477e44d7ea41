#ifndef UAVSEC_PLAN_TRAJECTORY_LOSSES_H_
#define UAVSEC_PLAN_TRAJECTORY_LOSSES_H_

// The trajectory block's Ceres loss functions (internal to plan/trajectory.cc; a header so that
// their derivatives can be tested on their own).

#include <ceres/loss_function.h>

#include <cmath>

#include "uavsec/model/scenario.h"
#include "uavsec/plan/trajectory.h"

namespace uavsec {

// Weights the Ceres costs read; the planner changes them between solves of one Problem.
struct SubproblemWeights {
  double lambda = 0.0;   // Dinkelbach parameter, (bps/Hz) per W
  double penalty = 1.0;  // augmented-Lagrangian penalty mu
};

// rho(v^2) = 2 lambda (3 P0 v^2 / Utip^2 + c3 v^3) + mu max(0, v^2/Vmax^2 - 1 + y/mu)^2:
// lambda times the blade-profile and parasite power of (20), plus the augmented-Lagrangian term
// of the mobility constraint (1) scaled to c = v^2/Vmax^2 - 1 <= 0. Ceres minimizes rho/2.
class SegmentSpeedLoss : public ceres::LossFunction {
 public:
  SegmentSpeedLoss(const Scenario& s, const SubproblemWeights* w, const double* multiplier)
      : weights_(w),
        y_(multiplier),
        blade_coeff_(3.0 * s.uav.blade_profile_power_w /
                     (s.uav.tip_speed_mps * s.uav.tip_speed_mps)),
        parasite_coeff_(0.5 * s.uav.fuselage_drag_ratio * s.uav.air_density_kgpm3 *
                        s.uav.rotor_solidity * s.uav.rotor_disc_area_m2),
        inv_vmax2_(1.0 / (s.max_speed_mps * s.max_speed_mps)) {}
  void Evaluate(double v2, double rho[3]) const override {
    const double two_lambda = 2.0 * weights_->lambda, mu = weights_->penalty;
    const double v = std::sqrt(v2);
    rho[0] = two_lambda * (blade_coeff_ * v2 + parasite_coeff_ * v2 * v);
    rho[1] = two_lambda * (blade_coeff_ + 1.5 * parasite_coeff_ * v);
    rho[2] = v > 0.0 ? two_lambda * 0.75 * parasite_coeff_ / v : 0.0;
    const double shifted = v2 * inv_vmax2_ - 1.0 + *y_ / mu;
    if (shifted > 0.0) {
      rho[0] += mu * shifted * shifted;
      rho[1] += 2.0 * mu * shifted * inv_vmax2_;
      rho[2] += 2.0 * mu * inv_vmax2_ * inv_vmax2_;
    }
  }

 private:
  const SubproblemWeights* weights_;
  const double* y_;
  const double blade_coeff_, parasite_coeff_, inv_vmax2_;
};

// rho(|r|^2) = mu max(0, |r|^2 / limit^2 - 1 + y/mu)^2: the augmented-Lagrangian term of a norm
// constraint |r| <= limit scaled to c = |r|^2/limit^2 - 1 <= 0, r an affine residual (the second
// difference of the acceleration limit). Ceres minimizes rho/2.
class NormLimitLoss : public ceres::LossFunction {
 public:
  NormLimitLoss(double limit, const SubproblemWeights* w, const double* multiplier)
      : weights_(w), y_(multiplier), inv_limit2_(1.0 / (limit * limit)) {}
  void Evaluate(double r2, double rho[3]) const override {
    const double mu = weights_->penalty;
    const double shifted = r2 * inv_limit2_ - 1.0 + *y_ / mu;
    rho[0] = rho[1] = rho[2] = 0.0;
    if (shifted > 0.0) {
      rho[0] = mu * shifted * shifted;
      rho[1] = 2.0 * mu * shifted * inv_limit2_;
      rho[2] = 2.0 * mu * inv_limit2_ * inv_limit2_;
    }
  }

 private:
  const SubproblemWeights* weights_;
  const double* y_;
  const double inv_limit2_;
};

// rho(r^2) = 2 lambda Pi s*(l_hi - r), r = l_hi - l the residual of
// SegmentLinearizedSpeedResidual in trajectory.cc: lambda times the induced power of one segment.
class SegmentInducedLoss : public ceres::LossFunction {
 public:
  SegmentInducedLoss(const Scenario& s, const SegmentSurrogate& seg, double l_hi,
                     const SubproblemWeights* w)
      : weights_(w), induced_w_(s.uav.induced_power_w), s_k_(seg.s_k), l_hi_(l_hi) {}
  void Evaluate(double r2, double rho[3]) const override {
    const double r = std::sqrt(r2);
    const double slack = InducedSlack(s_k_, l_hi_ - r);
    // Implicit derivatives of 1/s^2 = 2 s_k s - s_k^2 + l: s' = -1/(2/s^3 + 2 s_k) < 0,
    // s'' = -6 s'^3 / s^4 > 0.
    const double d1 = -1.0 / (2.0 / (slack * slack * slack) + 2.0 * s_k_);
    const double d2 = -6.0 * d1 * d1 * d1 / (slack * slack * slack * slack);
    const double scale = weights_->lambda * induced_w_;
    rho[0] = 2.0 * scale * slack;
    rho[1] = -scale * d1 / r;
    rho[2] = scale * (d2 * r + d1) / (2.0 * r * r * r);
  }

 private:
  const SubproblemWeights* weights_;
  const double induced_w_, s_k_, l_hi_;
};

}  // namespace uavsec

#endif  // UAVSEC_PLAN_TRAJECTORY_LOSSES_H_
