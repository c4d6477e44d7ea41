#include "uavsec/model/feasibility.h"

#include <array>
#include <cmath>
#include <sstream>
#include <tuple>

namespace uavsec {

std::string ConstraintViolation::Describe() const {
  std::ostringstream out;
  out.precision(10);
  out << constraint;
  if (slot > 0) out << " in slot " << slot;
  out << ": " << value << " " << units << (value < limit ? " < " : " > ") << limit << " " << units;
  return out.str();
}

std::string FeasibilityReport::Summary() const {
  if (violations.empty()) return "";
  std::string out = violations.front().Describe();
  if (violations.size() > 1) {
    out += " (" + std::to_string(violations.size()) + " violations in all)";
  }
  return out;
}

std::string UnrecordableReason(const FeasibilityReport& f, const DesignMetrics& m) {
  constexpr const char* kBeyond = ": beyond the largest double, it cannot be recorded";
  for (const ConstraintViolation& v : f.violations) {
    if (!std::isfinite(v.value)) return v.Describe() + kBeyond;
  }
  // The first value of `v` that is not finite, else 0 (maxCoeff need not see a NaN).
  const auto first_not_finite = [](const Eigen::VectorXd& v) {
    for (const double x : v) {
      if (!std::isfinite(x)) return x;
    }
    return 0.0;
  };
  const std::array<std::tuple<const char*, double, const char*>, 5> recorded = {{
      {"a speed", first_not_finite(m.speed_mps), "m/s"},
      {"an acceleration", first_not_finite(m.accel_mps2), "m/s^2"},
      {"the propulsion energy (8)", m.energy_j_total, "J"},
      {"the bound EE (9)", m.ee_bound_bits_per_j, "bit/J"},
      {"the exact EE", m.ee_exact_bits_per_j, "bit/J"},
  }};
  for (const auto& [name, value, units] : recorded) {
    if (std::isfinite(value)) continue;
    std::ostringstream out;
    out.precision(10);
    if (!f.Feasible()) out << f.violations.front().Describe() << ": ";
    out << name << " is " << value << " " << units << kBeyond;
    return out.str();
  }
  return "";
}

FeasibilityReport CheckFeasibility(const Scenario& s, const Design& d, double rel_tol) {
  FeasibilityReport r;
  auto add = [&](const std::string& constraint, int slot, double value, double limit,
                 const char* units) {
    r.violations.push_back({constraint, slot, value, limit, units});
  };
  const int n = s.num_slots;
  if (d.q_m.rows() != n + 1 || d.p_s_w.size() != n || d.p_u_w.size() != n) {
    add("shape: source powers for N = t_s / dt_s slots", 0, static_cast<double>(d.p_s_w.size()), n,
        "slots");
    return r;
  }
  // (2), as the distance from the prescribed point (m). Lengths of the design are LengthM's: a
  // point 1e300 m away violates by 1e300 m, not by inf.
  const double end_tol_m = rel_tol * std::max(1.0, s.q0_m.norm() + s.qf_m.norm());
  const double d0_m = LengthM(d.q_m.row(0) - s.q0_m.transpose());
  const double df_m = LengthM(d.q_m.row(n) - s.qf_m.transpose());
  if (!(d0_m <= end_tol_m)) add("initial point q[0] = q0 (2), distance from q0", 0, d0_m, 0, "m");
  // (1): |q[n] - q[n-1]| <= Vmax dt.
  const double step_limit_m = s.MaxStepM();
  for (int i = 0; i < n; ++i) {
    const double step_m = LengthM(d.q_m.row(i + 1) - d.q_m.row(i));
    if (!(step_m <= step_limit_m * (1.0 + rel_tol))) {
      add("mobility (1), |q[n] - q[n-1]|", i + 1, step_m, step_limit_m, "m");
    }
  }
  // The acceleration limit, from and to rest (SlotAccelerations), as the second difference (m).
  if (s.HasAccelLimit()) {
    const Eigen::VectorXd accel = SlotAccelerations(s, d.q_m);
    const double dt2 = s.slot_s * s.slot_s, limit_m = s.MaxAccelStepM();
    for (int i = 0; i <= n; ++i) {
      if (!(accel[i] * dt2 <= limit_m * (1.0 + rel_tol))) {
        add("acceleration, |q[n+1] - 2 q[n] + q[n-1]| (at rest beyond q[0] and q[N]), at n = " +
                std::to_string(i),
            0, accel[i] * dt2, limit_m, "m");
      }
    }
  }
  if (!(df_m <= end_tol_m)) add("final point q[N] = qF (2), distance from qF", n, df_m, 0, "m");
  auto check_power = [&](const Eigen::VectorXd& p, double mean_limit_w, double peak_w,
                         const std::string& name) {
    for (int i = 0; i < n; ++i) {
      if (!(p[i] >= 0.0)) add(name + " non-negative", i + 1, p[i], 0.0, "W");
      if (!(p[i] <= peak_w * (1.0 + rel_tol))) add(name + " peak", i + 1, p[i], peak_w, "W");
    }
    const double mean_w = p.mean();
    if (!(mean_w <= mean_limit_w * (1.0 + rel_tol)))
      add(name + " mean", 0, mean_w, mean_limit_w, "W");
  };
  check_power(d.p_s_w, s.source_power_avg_w, s.source_power_max_w, "source power (3)");
  check_power(d.p_u_w, s.jam_power_avg_w, s.jam_power_max_w, "jamming power (4)");
  return r;
}

}  // namespace uavsec
