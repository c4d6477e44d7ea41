#include "uavsec/plan/trajectory_losses.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "uavsec/model/energy.h"
#include "uavsec/model/scenario.h"

namespace uavsec {
namespace {

// Ceres' own check of a LossFunction (internal/ceres/loss_function_test.cc,
// AssertLossFunctionIsValid): rho' and rho'' against differences of rho and rho' at s, here the
// five-point central difference with a step of 1e-5 s. Its truncation error is O(h^4): below
// 1e-12 relative even for the induced loss, which varies on a scale of 1 in l = l_hi - sqrt(s)
// at s ~ 1e4; the rounding error is near 1e-16 / 1e-5. A tolerance of 1e-7 of the derivative's
// own scale catches any wrong factor or term. Ceres' loss correction also needs rho' > 0 (it
// takes its square root).
void ExpectDerivativesMatchDifferences(const ceres::LossFunction& loss, double s,
                                       const std::string& where) {
  const double h = 1e-5 * s;
  double rho[3], at[4][3];
  loss.Evaluate(s, rho);
  const double offsets[4] = {-2, -1, 1, 2};
  for (int i = 0; i < 4; ++i) loss.Evaluate(s + offsets[i] * h, at[i]);
  const auto difference = [&](int k) {
    return (at[0][k] - 8.0 * at[1][k] + 8.0 * at[2][k] - at[3][k]) / (12.0 * h);
  };
  ASSERT_TRUE(std::isfinite(rho[0]) && std::isfinite(rho[1]) && std::isfinite(rho[2])) << where;
  EXPECT_GT(rho[1], 0.0) << where;
  const double scale1 = std::abs(rho[1]) + std::abs(rho[0]) / s;
  EXPECT_NEAR(difference(0), rho[1], 1e-7 * scale1) << where;
  const double scale2 = std::abs(rho[2]) + std::abs(rho[1]) / s;
  EXPECT_NEAR(difference(1), rho[2], 1e-7 * scale2) << where;
}

// n points from lo to hi, evenly spaced in log.
std::vector<double> LogGrid(double lo, double hi, int n) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(lo * std::pow(hi / lo, i / (n - 1.0)));
  return out;
}

// v^2 from 0.1 m/s to twice Vmax, for several Dinkelbach parameters, penalties and multipliers:
// the augmented-Lagrangian term is active above v^2 = Vmax^2 (1 - y/mu), where rho'' jumps, so
// the differences skip 1% either side of that kink.
TEST(TrajectoryLosses, SegmentSpeedLossDerivativesMatchFiniteDifferencesAndItsValueIsThePower) {
  const Scenario s = MakeScenario({});
  const double vmax2 = s.max_speed_mps * s.max_speed_mps;
  for (const auto& [lambda, penalty, y] : std::vector<std::tuple<double, double, double>>{
           {0.05, 10.0, 0.3}, {0.05, 1e3, 0.0}, {1e-3, 1.0, 0.9}, {2.0, 1e5, 50.0}}) {
    const SubproblemWeights w{lambda, penalty};
    const SegmentSpeedLoss loss(s, &w, &y);
    const double kink = vmax2 * (1.0 - y / penalty);
    for (double v2 : LogGrid(0.01, 4.0 * vmax2, 60)) {
      const std::string where = "lambda " + std::to_string(lambda) + " mu " +
                                std::to_string(penalty) + " y " + std::to_string(y) + " v^2 " +
                                std::to_string(v2);
      if (std::abs(v2 - kink) > 0.01 * kink) ExpectDerivativesMatchDifferences(loss, v2, where);
      // Independent value: 2 lambda times the blade-profile and parasite power of (8) above
      // hover (Zeng's propulsion model, model/energy.h), plus the penalty term.
      const double v = std::sqrt(v2);
      const double power = PropulsionPowerW(s.uav, v) - s.uav.blade_profile_power_w -
                           s.uav.induced_power_w * InducedFactor(s.uav, v);
      const double shifted = std::max(0.0, v2 / vmax2 - 1.0 + y / penalty);
      double rho[3];
      loss.Evaluate(v2, rho);
      const double expected = 2.0 * lambda * power + penalty * shifted * shifted;
      // The power above hover is a difference of terms up to the full power: rounding is
      // relative to that.
      EXPECT_NEAR(rho[0], expected, 1e-13 * (2.0 * lambda * PropulsionPowerW(s.uav, v) + expected))
          << where;
    }
  }
}

// r = l_hi - l over every linearized l a step of up to Vmax dt can give (l from
// (-2 v_k Vmax - v_k^2)/v0^2 to (2 v_k Vmax - v_k^2)/v0^2 for a segment flown at v_k), for
// expansion points from near hover to Vmax.
TEST(TrajectoryLosses,
     SegmentInducedLossDerivativesMatchFiniteDifferencesAndItIsTightAtTheExpansion) {
  const Scenario s = MakeScenario({});
  const double v0 = s.uav.hover_induced_velocity_mps, vmax = s.max_speed_mps;
  for (double lambda : {1e-3, 0.05, 2.0}) {
    const SubproblemWeights w{lambda, 10.0};
    for (double v_k : {0.5, 5.0, 10.0, 25.0, 40.0}) {
      const SegmentSurrogate seg{InducedFactor(s.uav, v_k), {v_k * s.slot_s, 0.0}};
      // SegmentLinearizedSpeedResidual's bound on l, in units of v0^2.
      const double l_hi = (8.0 * v_k * vmax - v_k * v_k) / (v0 * v0) + 1.0;
      const SegmentInducedLoss loss(s, seg, l_hi, &w);
      const double l_lo = (-2.0 * v_k * vmax - v_k * v_k) / (v0 * v0);
      const double l_top = (2.0 * v_k * vmax - v_k * v_k) / (v0 * v0);
      for (int i = 0; i <= 60; ++i) {
        const double l = l_lo + (l_top - l_lo) * i / 60.0;
        const double r = l_hi - l;
        const std::string where = "lambda " + std::to_string(lambda) + " v_k " +
                                  std::to_string(v_k) + " l " + std::to_string(l);
        ExpectDerivativesMatchDifferences(loss, r * r, where);
        // Independent value: rho = 2 lambda Pi s with s the root of 1/s^2 = 2 s_k s - s_k^2 + l.
        double rho[3];
        loss.Evaluate(r * r, rho);
        const double slack = rho[0] / (2.0 * lambda * s.uav.induced_power_w);
        EXPECT_NEAR(1.0 / (slack * slack), 2.0 * seg.s_k * slack - seg.s_k * seg.s_k + l,
                    1e-10 * (1.0 / (slack * slack) + std::abs(l)))
            << where;
      }
      // At the expansion point (l = v_k^2 / v0^2) the loss is lambda times Zeng's induced power.
      const double r = l_hi - v_k * v_k / (v0 * v0);
      double rho[3];
      loss.Evaluate(r * r, rho);
      const double induced_w = s.uav.induced_power_w * InducedFactor(s.uav, v_k);
      EXPECT_NEAR(rho[0], 2.0 * lambda * induced_w, 1e-12 * 2.0 * lambda * induced_w)
          << "v_k " << v_k;
    }
  }
}

}  // namespace
}  // namespace uavsec
