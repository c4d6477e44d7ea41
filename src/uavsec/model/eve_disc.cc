#include "uavsec/model/eve_disc.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "uavsec/model/energy.h"
#include "uavsec/model/rates.h"

namespace uavsec {
namespace {

double EnergyJ(const Scenario& s, const Design& d) {
  const Eigen::VectorXd speed_mps = SlotSpeeds(s, d.q_m);
  double energy_j = 0.0;
  for (Eigen::Index i = 0; i < speed_mps.size(); ++i) {
    energy_j += s.slot_s * PropulsionPowerW(s.uav, speed_mps[i]);
  }
  return energy_j;
}

// The bound EE (9) with E known at one position after another: the flight's energy once, each
// position's secrecy rates by the nominal formulas (MakeSlotLink) with E moved there.
class BoundAtPositions {
 public:
  BoundAtPositions(const Scenario& s, const Design& d)
      : at_(s), design_(d), energy_j_(EnergyJ(s, d)) {
    at_.eve_radius_m = 0.0;
  }
  double operator()(const Eigen::Vector2d& eve_m) {
    ++evaluated_;
    at_.eve_m = eve_m;
    double rate_sum = 0.0;
    for (int i = 0; i < design_.NumSlots(); ++i) {
      const SlotLink l =
          MakeSlotLink(at_, design_.q_m.row(i + 1).transpose(), design_.p_s_w[i], design_.p_u_w[i]);
      rate_sum += std::max(0.0, SecrecyRateBound(l));
    }
    return at_.bandwidth_hz * at_.slot_s * rate_sum / energy_j_;
  }
  int evaluated() const { return evaluated_; }

 private:
  Scenario at_;
  const Design& design_;
  const double energy_j_;
  int evaluated_ = 0;
};

std::string Text(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

}  // namespace

double WorstCaseBoundEnergyEfficiency(const Scenario& s, const Design& d) {
  double rate_sum = 0.0;
  for (int i = 0; i < d.NumSlots(); ++i) {
    const SlotLink l = MakeWorstSlotLink(s, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
    rate_sum += std::max(0.0, SecrecyRateBound(l));
  }
  return s.bandwidth_hz * s.slot_s * rate_sum / EnergyJ(s, d);
}

double BoundEnergyEfficiencyWithEveAt(const Scenario& s, const Design& d,
                                      const Eigen::Vector2d& eve_m) {
  return BoundAtPositions(s, d)(eve_m);
}

EveDiscReport AssessEveDisc(const Scenario& s, const Design& d) {
  if (!s.HasEveUncertainty()) throw std::logic_error("AssessEveDisc: no disc (eve_radius_m = 0)");
  const double r = s.eve_radius_m;
  BoundAtPositions bound(s, d);
  EveDiscReport out;
  out.ee_bound_worst_bits_per_j = WorstCaseBoundEnergyEfficiency(s, d);
  out.worst_m = s.eve_m;
  out.ee_bound_at_worst_bits_per_j = bound(s.eve_m);
  auto consider = [&](const Eigen::Vector2d& e) {
    const double ee = bound(e);
    if (ee < out.ee_bound_at_worst_bits_per_j)
      out.ee_bound_at_worst_bits_per_j = ee, out.worst_m = e;
  };
  constexpr int kRings = 16;
  for (int k = 1; k <= kRings; ++k) {
    const int points = k == kRings ? 512 : 8 * k;
    for (int j = 0; j < points; ++j) {
      const double angle = 2.0 * std::numbers::pi * (j + 0.5 * (k % 2)) / points;
      consider(s.eve_m + r * k / kRings * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
  }
  // Compass search from the grid's worst point, trial points projected onto the disc.
  auto project = [&](Eigen::Vector2d e) {
    const Eigen::Vector2d off = e - s.eve_m;
    return off.norm() > r ? Eigen::Vector2d(s.eve_m + off * (r / off.norm())) : e;
  };
  // Each move lowers the bound EE; the cap only guards against a crawl along the boundary.
  double step = r / kRings;
  for (int move = 0; move < 10000 && step > 1e-9 * r; ++move) {
    const Eigen::Vector2d from = out.worst_m;
    for (const Eigen::Vector2d& dir : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0),
                                       Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)}) {
      consider(project(from + step * dir));
    }
    if (out.worst_m == from) step *= 0.5;
  }
  out.positions = bound.evaluated();
  if (out.ee_bound_at_worst_bits_per_j < out.ee_bound_worst_bits_per_j * (1.0 - 1e-12)) {
    throw std::logic_error(
        "the guaranteed worst-case bound EE " + Text(out.ee_bound_worst_bits_per_j) +
        " bit/J over the eavesdropper's disc is contradicted: with E at (" + Text(out.worst_m.x()) +
        ", " + Text(out.worst_m.y()) + ") m the bound EE is " +
        Text(out.ee_bound_at_worst_bits_per_j) + " bit/J");
  }
  return out;
}

}  // namespace uavsec
