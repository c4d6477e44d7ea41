#include "uavsec/model/scenario.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "uavsec/error.h"

namespace uavsec {
namespace {

std::string FormatNumber(double x) {
  std::ostringstream out;
  out.precision(12);
  out << x;
  return out.str();
}

[[noreturn]] void Reject(std::string_view key, double value, std::string_view allowed) {
  throw InputError("scenario key '" + std::string(key) + "' = " + FormatNumber(value) +
                   " is out of range: " + std::string(allowed));
}

// A dB or dBm value converted to linear units must be a normal positive number: 0, a subnormal
// or inf would make SNRs infinite or zero. The key ranges already exclude this; the check makes
// the conversion's guarantee explicit.
double CheckedLinear(std::string_view key, double value, double linear) {
  if (!std::isnormal(linear) || linear < 0.0) {
    Reject(key, value, "converts to " + FormatNumber(linear) + ", not a normal positive number");
  }
  return linear;
}

// rho0 is the gain at 1 m: the path-loss model rho0 d^-kappa holds from there on (the UAV is
// always at least h_m >= 1 m from the ground nodes). E, and every point of its disc, must be at
// least 1 m from S.
void CheckEavesdropperDistance(const Scenario& s) {
  if (!(s.eve_m.norm() >= 1.0)) {
    Reject("eve_x_m", s.eve_m.x(),
           "the eavesdropper must be at least 1 m from the source (|wE| = " +
               FormatNumber(s.eve_m.norm()) + " m; rho0 is the gain at 1 m)");
  }
  if (!(s.eve_m.norm() - s.eve_radius_m >= 1.0)) {
    Reject("eve_radius_m", s.eve_radius_m,
           "must be <= |wE| - 1 = " + FormatNumber(s.eve_m.norm() - 1.0) +
               " m: the disc must keep the eavesdropper at least 1 m from the source");
  }
}

}  // namespace

ScenarioValues DefaultScenarioValues() {
  ScenarioValues values;
  for (const ScenarioKey& key : kScenarioKeys) values.emplace(key.name, key.default_value);
  return values;
}

std::string RangeText(const ScenarioKey& key) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%c%g, %g]", key.min_open ? '(' : '[', key.min_value,
                key.max_value);
  return buffer;
}

bool IsScenarioKey(std::string_view key) {
  for (const ScenarioKey& k : kScenarioKeys) {
    if (k.name == key) return true;
  }
  return false;
}

double ParseScenarioNumber(std::string_view key, std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) {
    throw InputError("scenario key '" + std::string(key) + "' has no value");
  }
  text = text.substr(first, text.find_last_not_of(" \t") - first + 1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) {
    throw InputError("scenario key '" + std::string(key) + "' = '" + std::string(text) +
                     "' is not a number");
  }
  if (!std::isfinite(value)) {
    throw InputError("scenario key '" + std::string(key) + "' = '" + std::string(text) +
                     "' must be a finite number");
  }
  return value;
}

double Scenario::SourceEveGain() const { return rho0 * std::pow(eve_m.norm(), -kappa); }

Eigen::VectorXd Scenario::MaxSlotStepsM(int slots) const {
  Eigen::VectorXd steps = Eigen::VectorXd::Constant(slots, MaxStepM());
  if (!HasAccelLimit()) return steps;
  for (int n = 1; n <= slots; ++n) {
    steps[n - 1] = std::min(MaxStepM(), MaxAccelStepM() * std::min(n, slots + 1 - n));
  }
  return steps;
}

double Scenario::MinDurationS() const {
  const double distance_m = (qf_m - q0_m).norm();
  if (!HasAccelLimit()) return distance_m / max_speed_mps;
  // The ramp profile's distance grows with the slot count: bisect on the count.
  auto covers = [&](int slots) { return MaxSlotStepsM(slots).sum() >= distance_m; };
  // Past 2^22 slots (four times kMaxSlots) the answer only says "too long" anyway.
  int lo = 0, hi = 1;
  while (!covers(hi) && hi < (1 << 22)) lo = hi, hi *= 2;
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    (covers(mid) ? hi : lo) = mid;
  }
  return covers(hi) ? hi * slot_s : std::numeric_limits<double>::infinity();
}

ScenarioValues WithDefaults(const ScenarioValues& given) {
  ScenarioValues values = DefaultScenarioValues();
  for (const auto& [key, value] : given) values[key] = value;
  return values;
}

Scenario MakeScenario(const ScenarioValues& given) {
  for (const auto& [key, value] : given) {
    if (!IsScenarioKey(key)) throw InputError("unknown scenario key '" + key + "'");
    if (!std::isfinite(value)) Reject(key, value, "must be a finite number");
  }
  const ScenarioValues values = WithDefaults(given);
  for (const ScenarioKey& key : kScenarioKeys) {
    const double v = values.find(key.name)->second;
    if (!(key.min_open ? v > key.min_value : v >= key.min_value) || !(v <= key.max_value)) {
      Reject(key.name, v, "must be in " + RangeText(key));
    }
  }
  auto get = [&values](std::string_view key) { return values.find(key)->second; };

  Scenario s;
  s.values = values;
  s.q0_m = {get("q0_x_m"), get("q0_y_m")};
  s.qf_m = {get("qf_x_m"), get("qf_y_m")};
  s.eve_m = {get("eve_x_m"), get("eve_y_m")};
  s.eve_radius_m = get("eve_radius_m");
  CheckEavesdropperDistance(s);
  s.altitude_m = get("h_m");
  s.max_speed_mps = get("v_max_mps");
  s.max_accel_mps2 = get("a_max_mps2");
  s.slot_s = get("dt_s");
  s.duration_s = get("t_s");
  const double slots = s.duration_s / s.slot_s;
  const double whole = std::round(slots);
  // At most kMaxSlots: the planner holds about 2.5 kB per slot (2.5 GB at the limit).
  if (whole < 1.0 || std::abs(slots - whole) > 1e-9 * slots || whole > kMaxSlots) {
    Reject("t_s", s.duration_s,
           "must be a whole multiple of dt_s = " + FormatNumber(s.slot_s) +
               " (between 1 and 1e6 slots)");
  }
  s.num_slots = static_cast<int>(whole);
  // A flight time a hair below the minimum (rounding in the user's arithmetic) is not feasible:
  // only a relative 1e-12 slack is accepted, and the planner then flies the straight line.
  if (!s.HasAccelLimit() && s.duration_s < s.MinDurationS() * (1.0 - 1e-12)) {
    Reject("t_s", s.duration_s,
           "must be >= |qF - q0| / Vmax = " + FormatNumber(s.MinDurationS()) + " s");
  }
  if (s.HasAccelLimit() &&
      (s.qf_m - s.q0_m).norm() > s.MaxSlotStepsM(s.num_slots).sum() * (1.0 + 1e-12)) {
    const double min_s = s.MinDurationS();
    const double t_max_s = FindScenarioKey("t_s")->max_value;
    Reject("t_s", s.duration_s,
           "is too short for |qF - q0| = " + FormatNumber((s.qf_m - s.q0_m).norm()) +
               " m from rest to rest with a_max_mps2 = " + FormatNumber(s.max_accel_mps2) +
               " and Vmax: " +
               (min_s <= t_max_s ? "must be >= " + FormatNumber(min_s) + " s"
                                 : "no t_s up to its maximum " + FormatNumber(t_max_s) +
                                       " s is long enough; raise a_max_mps2"));
  }
  s.rho0 = CheckedLinear("rho0_db", get("rho0_db"), DbToLinear(get("rho0_db")));
  auto watts = [&](std::string_view key) {
    return CheckedLinear(key, get(key), DbmToWatts(get(key)));
  };
  s.source_power_avg_w = watts("p_s_avg_dbm");
  s.source_power_max_w = watts("p_s_max_dbm");
  s.jam_power_avg_w = watts("p_u_avg_dbm");
  s.jam_power_max_w = watts("p_u_max_dbm");
  if (get("p_s_avg_dbm") > get("p_s_max_dbm")) {
    Reject("p_s_avg_dbm", get("p_s_avg_dbm"),
           "mean source power must be <= p_s_max_dbm = " + FormatNumber(get("p_s_max_dbm")));
  }
  if (get("p_u_avg_dbm") > get("p_u_max_dbm")) {
    Reject("p_u_avg_dbm", get("p_u_avg_dbm"),
           "mean jamming power must be <= p_u_max_dbm = " + FormatNumber(get("p_u_max_dbm")));
  }
  s.bandwidth_hz = get("bandwidth_hz");
  s.noise_w = watts("noise_dbm");
  s.rsi_gain_w = watts("sigma_rsi2_dbm");
  s.kappa = get("kappa");
  s.epsilon = get("epsilon");
  s.uav = Rotorcraft{
      .blade_profile_power_w = get("p0_w"),
      .induced_power_w = get("pi_w"),
      .tip_speed_mps = get("u_tip_mps"),
      .hover_induced_velocity_mps = get("v0_mps"),
      .fuselage_drag_ratio = get("d0"),
      .air_density_kgpm3 = get("rho_kgpm3"),
      .rotor_solidity = get("solidity"),
      .rotor_disc_area_m2 = get("rotor_area_m2"),
  };
  return s;
}

}  // namespace uavsec
