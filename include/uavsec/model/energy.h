#ifndef UAVSEC_MODEL_ENERGY_H_
#define UAVSEC_MODEL_ENERGY_H_

#include "uavsec/model/scenario.h"

namespace uavsec {

// Eq. (8) divided by delta_t: propulsion power (W) of a rotary-wing UAV in straight level flight
// at horizontal speed `speed_mps` (Zeng et al. 2019):
//   P0 (1 + 3v^2/Utip^2) + Pi (sqrt(1 + v^4/(4 v0^4)) - v^2/(2 v0^2))^(1/2) + d0 rho s A v^3 / 2.
double PropulsionPowerW(const Rotorcraft& uav, double speed_mps);

// The induced-power factor (sqrt(1 + u^2) - u)^(1/2), u = v^2/(2 v0^2), written as
// (sqrt(1 + u^2) + u)^(-1/2) so it keeps full precision at high speed.
double InducedFactor(const Rotorcraft& uav, double speed_mps);

// Hover power P0 + Pi.
double HoverPowerW(const Rotorcraft& uav);

// The speed that minimizes power (endurance) and the one that minimizes energy per metre
// (range), found by golden-section search on the model above.
double MinPowerSpeedMps(const Rotorcraft& uav);
double MaxRangeSpeedMps(const Rotorcraft& uav);

}  // namespace uavsec

#endif  // UAVSEC_MODEL_ENERGY_H_
