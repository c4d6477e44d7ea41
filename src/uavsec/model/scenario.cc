#include "uavsec/model/scenario.h"

#include <charconv>
#include <cmath>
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

class Checker {
 public:
  explicit Checker(const ScenarioValues& values) : values_(values) {}
  double Get(std::string_view key) const { return values_.find(key)->second; }
  double Positive(std::string_view key) const {
    const double v = Get(key);
    if (!(v > 0.0)) Reject(key, v, "must be > 0");
    return v;
  }
  double NonNegative(std::string_view key) const {
    const double v = Get(key);
    if (!(v >= 0.0)) Reject(key, v, "must be >= 0");
    return v;
  }

 private:
  const ScenarioValues& values_;
};

}  // namespace

ScenarioValues DefaultScenarioValues() {
  ScenarioValues values;
  for (const ScenarioKey& key : kScenarioKeys) values.emplace(key.name, key.default_value);
  return values;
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

double Scenario::MinDurationS() const { return (qf_m - q0_m).norm() / max_speed_mps; }

Scenario MakeScenario(const ScenarioValues& given) {
  ScenarioValues values = DefaultScenarioValues();
  for (const auto& [key, value] : given) {
    if (!IsScenarioKey(key)) throw InputError("unknown scenario key '" + key + "'");
    if (!std::isfinite(value)) Reject(key, value, "must be a finite number");
    values[key] = value;
  }
  const Checker c(values);

  Scenario s;
  s.values = values;
  s.q0_m = {c.Get("q0_x_m"), c.Get("q0_y_m")};
  s.qf_m = {c.Get("qf_x_m"), c.Get("qf_y_m")};
  s.eve_m = {c.Get("eve_x_m"), c.Get("eve_y_m")};
  if (s.eve_m.norm() == 0.0) {
    Reject("eve_x_m", 0.0, "the eavesdropper must not stand at the source (|wE| > 0)");
  }
  s.altitude_m = c.Positive("h_m");
  s.max_speed_mps = c.Positive("v_max_mps");
  s.slot_s = c.Positive("dt_s");
  s.duration_s = c.Positive("t_s");
  const double slots = s.duration_s / s.slot_s;
  const double whole = std::round(slots);
  if (whole < 1.0 || std::abs(slots - whole) > 1e-9 * slots || whole > 1e7) {
    Reject("t_s", s.duration_s,
           "must be a whole multiple of dt_s = " + FormatNumber(s.slot_s) +
               " (between 1 and 1e7 slots)");
  }
  s.num_slots = static_cast<int>(whole);
  // A flight time a hair below the minimum (rounding in the user's arithmetic) is not feasible:
  // only a relative 1e-12 slack is accepted, and the planner then flies the straight line.
  if (s.duration_s < s.MinDurationS() * (1.0 - 1e-12)) {
    Reject("t_s", s.duration_s,
           "must be >= |qF - q0| / Vmax = " + FormatNumber(s.MinDurationS()) + " s");
  }
  s.rho0 = DbToLinear(c.Get("rho0_db"));
  s.source_power_avg_w = DbmToWatts(c.Get("p_s_avg_dbm"));
  s.source_power_max_w = DbmToWatts(c.Get("p_s_max_dbm"));
  s.jam_power_avg_w = DbmToWatts(c.Get("p_u_avg_dbm"));
  s.jam_power_max_w = DbmToWatts(c.Get("p_u_max_dbm"));
  if (c.Get("p_s_avg_dbm") > c.Get("p_s_max_dbm")) {
    Reject("p_s_avg_dbm", c.Get("p_s_avg_dbm"),
           "mean source power must be <= p_s_max_dbm = " + FormatNumber(c.Get("p_s_max_dbm")));
  }
  if (c.Get("p_u_avg_dbm") > c.Get("p_u_max_dbm")) {
    Reject("p_u_avg_dbm", c.Get("p_u_avg_dbm"),
           "mean jamming power must be <= p_u_max_dbm = " + FormatNumber(c.Get("p_u_max_dbm")));
  }
  s.bandwidth_hz = c.Positive("bandwidth_hz");
  s.noise_w = DbmToWatts(c.Get("noise_dbm"));
  s.rsi_gain_w = DbmToWatts(c.Get("sigma_rsi2_dbm"));
  s.kappa = c.Get("kappa");
  if (!(s.kappa >= 2.0)) Reject("kappa", s.kappa, "must be >= 2");
  s.epsilon = c.Get("epsilon");
  if (!(s.epsilon > 0.0 && s.epsilon < 1.0)) Reject("epsilon", s.epsilon, "must be in (0, 1)");
  s.uav = Rotorcraft{
      .blade_profile_power_w = c.NonNegative("p0_w"),
      .induced_power_w = c.NonNegative("pi_w"),
      .tip_speed_mps = c.Positive("u_tip_mps"),
      .hover_induced_velocity_mps = c.Positive("v0_mps"),
      .fuselage_drag_ratio = c.NonNegative("d0"),
      .air_density_kgpm3 = c.NonNegative("rho_kgpm3"),
      .rotor_solidity = c.NonNegative("solidity"),
      .rotor_disc_area_m2 = c.NonNegative("rotor_area_m2"),
  };
  if (s.uav.blade_profile_power_w + s.uav.induced_power_w <= 0.0) {
    Reject("p0_w", s.uav.blade_profile_power_w, "p0_w + pi_w must be > 0 (hover power)");
  }
  // A noise power that underflows to zero watts would make every SNR infinite.
  if (!(s.noise_w > 0.0)) Reject("noise_dbm", c.Get("noise_dbm"), "must be > -3000 dBm");
  return s;
}

}  // namespace uavsec
