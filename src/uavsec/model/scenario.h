#ifndef UAVSEC_MODEL_SCENARIO_H_
#define UAVSEC_MODEL_SCENARIO_H_

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <string_view>

namespace uavsec {

// One scenario key as it appears in files and on the command line: the unit is part of the name.
struct ScenarioKey {
  std::string_view name;
  double default_value;  // Section IV of the paper, or Zeng et al. (2019) for the rotorcraft.
  std::string_view description;
};

// Every key of a scenario, in the order they are printed and stored.
inline constexpr std::array<ScenarioKey, 28> kScenarioKeys{{
    {"q0_x_m", 50.0, "initial UAV position, x"},
    {"q0_y_m", -800.0, "initial UAV position, y"},
    {"qf_x_m", 50.0, "final UAV position, x"},
    {"qf_y_m", 800.0, "final UAV position, y"},
    {"eve_x_m", 200.0, "eavesdropper position, x (the source is at the origin)"},
    {"eve_y_m", 0.0, "eavesdropper position, y"},
    {"h_m", 100.0, "flight altitude H"},
    {"v_max_mps", 40.0, "maximum horizontal speed Vmax"},
    {"dt_s", 0.5, "slot length delta_t"},
    {"t_s", 100.0, "flight time T (a whole multiple of dt_s)"},
    {"rho0_db", -60.0, "channel power gain at 1 m, rho0"},
    {"p_s_avg_dbm", 20.0, "mean source power"},
    {"p_s_max_dbm", 26.0, "peak source power"},
    {"p_u_avg_dbm", 10.0, "mean UAV jamming power"},
    {"p_u_max_dbm", 16.0, "peak UAV jamming power"},
    {"bandwidth_hz", 1e6, "bandwidth B"},
    {"noise_dbm", -110.0, "noise power sigma^2 at every receiver"},
    {"sigma_rsi2_dbm", -80.0, "loop interference level (mean RSI gain) sigma_RSI^2"},
    {"kappa", 2.0, "S-E path-loss exponent (not stated in the paper; assumption)"},
    {"epsilon", 1e-4, "BCD stop: fractional increase of EE below this"},
    {"p0_w", 79.856, "blade profile power P0"},
    {"pi_w", 88.628, "induced power in hover Pi"},
    {"u_tip_mps", 120.0, "rotor blade tip speed Utip"},
    {"v0_mps", 4.03, "mean rotor induced velocity in hover v0"},
    {"d0", 0.6, "fuselage drag ratio d0"},
    {"rho_kgpm3", 1.225, "air density rho"},
    {"solidity", 0.05, "rotor solidity s"},
    {"rotor_area_m2", 0.503, "rotor disc area A"},
}};

// Key values exactly as given (file units: dB, dBm, ...), keyed by name.
using ScenarioValues = std::map<std::string, double, std::less<>>;

// The paper's built-in scenario, as key values.
ScenarioValues DefaultScenarioValues();

// Rotary-wing propulsion model parameters of Zeng et al. (2019), eq. (8) of the paper.
struct Rotorcraft {
  double blade_profile_power_w;
  double induced_power_w;
  double tip_speed_mps;
  double hover_induced_velocity_mps;
  double fuselage_drag_ratio;
  double air_density_kgpm3;
  double rotor_solidity;
  double rotor_disc_area_m2;
};

// A validated scenario in SI units (watts, metres, seconds, linear gains). Build it with
// MakeScenario(); the key values it came from are kept in `values` for provenance.
struct Scenario {
  Eigen::Vector2d q0_m;
  Eigen::Vector2d qf_m;
  Eigen::Vector2d eve_m;
  double altitude_m;
  double max_speed_mps;
  double slot_s;
  double duration_s;
  int num_slots;  // N = T / dt
  double rho0;    // linear channel gain at 1 m
  double source_power_avg_w;
  double source_power_max_w;
  double jam_power_avg_w;
  double jam_power_max_w;
  double bandwidth_hz;
  double noise_w;
  double rsi_gain_w;  // sigma_RSI^2 as a power (mean |h_UU|^2 times 1 W)
  double kappa;
  double epsilon;
  Rotorcraft uav;
  ScenarioValues values;

  // Mean S-E channel gain rho0 |wE|^-kappa (Rayleigh fading on top of it).
  double SourceEveGain() const;
  // |qF - q0| / Vmax: the shortest feasible flight time.
  double MinDurationS() const;
  // Omega = Vmax dt: the longest segment in one slot.
  double MaxStepM() const { return max_speed_mps * slot_s; }
};

// Validates `values` (missing keys take their defaults) and converts to SI. Throws InputError with
// a one-line message naming the key, its value and the allowed range.
Scenario MakeScenario(const ScenarioValues& values);

// Converts one textual value of key `key`; throws InputError for empty, non-numeric or non-finite.
double ParseScenarioNumber(std::string_view key, std::string_view text);

// True if `key` is a scenario key.
bool IsScenarioKey(std::string_view key);

inline double DbToLinear(double db) { return std::pow(10.0, db / 10.0); }
inline double DbmToWatts(double dbm) { return std::pow(10.0, (dbm - 30.0) / 10.0); }
inline double WattsToDbm(double w) { return 10.0 * std::log10(w) + 30.0; }

}  // namespace uavsec

#endif  // UAVSEC_MODEL_SCENARIO_H_
