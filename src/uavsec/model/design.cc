#include "uavsec/model/design.h"

#include <algorithm>

#include "uavsec/model/energy.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/model/rates.h"

namespace uavsec {

Eigen::VectorXd SlotSpeeds(const Scenario& s, const Eigen::Matrix<double, Eigen::Dynamic, 2>& q_m) {
  const Eigen::Index n = q_m.rows() - 1;
  Eigen::VectorXd speed(n);
  for (Eigen::Index i = 0; i < n; ++i) speed[i] = (q_m.row(i + 1) - q_m.row(i)).norm() / s.slot_s;
  return speed;
}

Eigen::VectorXd SlotAccelerations(const Scenario& s,
                                  const Eigen::Matrix<double, Eigen::Dynamic, 2>& q_m) {
  const Eigen::Index n = q_m.rows() - 1;
  Eigen::VectorXd accel(n + 1);
  for (Eigen::Index i = 0; i <= n; ++i) {
    const auto prev = q_m.row(i == 0 ? 0 : i - 1), next = q_m.row(i == n ? n : i + 1);
    accel[i] = LengthM(next - 2.0 * q_m.row(i) + prev) / (s.slot_s * s.slot_s);
  }
  return accel;
}

DesignMetrics ComputeMetrics(const Scenario& s, const Design& d) {
  const int n = d.NumSlots();
  DesignMetrics m;
  m.speed_mps = SlotSpeeds(s, d.q_m);
  m.accel_mps2 = SlotAccelerations(s, d.q_m);
  m.max_accel_mps2 = m.accel_mps2.maxCoeff();
  m.energy_j.resize(n);
  m.secrecy_bound.resize(n);
  m.secrecy_exact.resize(n);
  double rate_bound_sum = 0.0, rate_exact_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    m.energy_j[i] = s.slot_s * PropulsionPowerW(s.uav, m.speed_mps[i]);
    const SlotLink link = MakeSlotLink(s, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
    m.secrecy_bound[i] = std::max(0.0, SecrecyRateBound(link));
    m.secrecy_exact[i] = std::max(0.0, RateUavExact(link) - RateEveExact(link));
    rate_bound_sum += m.secrecy_bound[i];
    rate_exact_sum += m.secrecy_exact[i];
  }
  m.energy_j_total = m.energy_j.sum();
  m.secrecy_bits_bound = s.bandwidth_hz * s.slot_s * rate_bound_sum;
  m.secrecy_bits_exact = s.bandwidth_hz * s.slot_s * rate_exact_sum;
  m.ee_bound_bits_per_j = m.secrecy_bits_bound / m.energy_j_total;
  m.ee_exact_bits_per_j = m.secrecy_bits_exact / m.energy_j_total;
  return m;
}

std::string FeasibilityViolation(const Scenario& s, const Design& d, double rel_tol) {
  return CheckFeasibility(s, d, rel_tol).Summary();
}

Eigen::Matrix<double, Eigen::Dynamic, 2> StraightLine(const Scenario& s) {
  const int n = s.num_slots;
  Eigen::Matrix<double, Eigen::Dynamic, 2> q(n + 1, 2);
  if (s.HasAccelLimit()) {
    const Eigen::VectorXd steps = s.MaxSlotStepsM(n);
    const double total = steps.sum();
    double covered = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double t = covered / total;
      q.row(i) = ((1.0 - t) * s.q0_m + t * s.qf_m).transpose();
      if (i < n) covered += steps[i];
    }
  } else {
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      q.row(i) = ((1.0 - t) * s.q0_m + t * s.qf_m).transpose();
    }
  }
  q.row(0) = s.q0_m.transpose();
  q.row(n) = s.qf_m.transpose();
  return q;
}

}  // namespace uavsec
