#include "uavsec/model/energy.h"

#include <cmath>

namespace uavsec {
namespace {

// Minimizes a unimodal f on [lo, hi] to about 1e-10 of the interval.
template <typename F>
double GoldenSectionMin(F f, double lo, double hi) {
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double x1 = b - inv_phi * (b - a), x2 = a + inv_phi * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 200 && b - a > 1e-10 * (hi - lo); ++i) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - inv_phi * (b - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + inv_phi * (b - a), f2 = f(x2);
    }
  }
  return 0.5 * (a + b);
}

}  // namespace

double InducedFactor(const Rotorcraft& uav, double speed_mps) {
  const double v0 = uav.hover_induced_velocity_mps;
  const double u = speed_mps * speed_mps / (2.0 * v0 * v0);
  return 1.0 / std::sqrt(std::sqrt(1.0 + u * u) + u);
}

double PropulsionPowerW(const Rotorcraft& uav, double speed_mps) {
  const double v = speed_mps;
  const double ut = uav.tip_speed_mps;
  return uav.blade_profile_power_w * (1.0 + 3.0 * v * v / (ut * ut)) +
         uav.induced_power_w * InducedFactor(uav, v) +
         0.5 * uav.fuselage_drag_ratio * uav.air_density_kgpm3 * uav.rotor_solidity *
             uav.rotor_disc_area_m2 * v * v * v;
}

double HoverPowerW(const Rotorcraft& uav) {
  return uav.blade_profile_power_w + uav.induced_power_w;
}

double MinPowerSpeedMps(const Rotorcraft& uav) {
  return GoldenSectionMin([&](double v) { return PropulsionPowerW(uav, v); }, 0.0,
                          10.0 * uav.tip_speed_mps);
}

double MaxRangeSpeedMps(const Rotorcraft& uav) {
  return GoldenSectionMin([&](double v) { return PropulsionPowerW(uav, v) / v; },
                          1e-6 * uav.tip_speed_mps, 10.0 * uav.tip_speed_mps);
}

}  // namespace uavsec
