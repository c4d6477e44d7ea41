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
// Every value must lie in [min_value, max_value] ((min_value, max_value] when min_open): ranges
// that are physically meaningful and keep the planner's solvers and the rate formulas in the
// floating-point range they are tested on (tests/cli/input_cli_test.cc plans at the edges).
struct ScenarioKey {
  std::string_view name;
  double default_value;  // Section IV of the paper, or Zeng et al. (2019) for the rotorcraft.
  double min_value;
  double max_value;
  bool min_open;  // the lower end is excluded: a quantity that must be positive
  std::string_view description;
  std::string_view unit;  // of the value as written (the name's suffix); "1" for a pure number
  // An extension of the paper's model, off at its default 0: left out of campaign hashes there,
  // so campaigns that do not use it keep their identity.
  bool off_at_default = false;
  // Written to design and job files at its default too. False for an extension added after
  // format version 2 began: its default is then left out of the files, so that they stay the
  // files of uavsec before it, bit for bit (readers take an absent key at its default).
  bool stored_at_default = true;
  // Changes what is planned but not how a given design is evaluated: campaign points that differ
  // only in such keys share their Monte Carlo stream, so that their designs pair (StreamOfPoint).
  bool plan_only = false;
};

// Every key of a scenario, in the order they are printed and stored.
// The most slots N = t_s / dt_s a scenario may have.
inline constexpr double kMaxSlots = 1e6;

inline constexpr std::array<ScenarioKey, 30> kScenarioKeys{{
    {"q0_x_m", 50.0, -1e5, 1e5, false, "initial UAV position, x", "m"},
    {"q0_y_m", -800.0, -1e5, 1e5, false, "initial UAV position, y", "m"},
    {"qf_x_m", 50.0, -1e5, 1e5, false, "final UAV position, x", "m"},
    {"qf_y_m", 800.0, -1e5, 1e5, false, "final UAV position, y", "m"},
    {"eve_x_m", 200.0, -1e5, 1e5, false, "eavesdropper position, x (the source is at the origin)",
     "m"},
    {"eve_y_m", 0.0, -1e5, 1e5, false, "eavesdropper position, y", "m"},
    {"h_m", 100.0, 1.0, 1e4, false, "flight altitude H", "m"},
    {"v_max_mps", 40.0, 1.0, 200.0, false, "maximum horizontal speed Vmax", "m/s"},
    {"dt_s", 0.5, 0.01, 10.0, false, "slot length delta_t", "s"},
    {"t_s", 100.0, 0.0, 86400.0, true, "flight time T (a whole multiple of dt_s)", "s"},
    {"rho0_db", -60.0, -150.0, 0.0, false, "channel power gain at 1 m, rho0", "dB"},
    {"p_s_avg_dbm", 20.0, -100.0, 60.0, false, "mean source power", "dBm"},
    {"p_s_max_dbm", 26.0, -100.0, 60.0, false, "peak source power", "dBm"},
    {"p_u_avg_dbm", 10.0, -100.0, 60.0, false, "mean UAV jamming power", "dBm"},
    {"p_u_max_dbm", 16.0, -100.0, 60.0, false, "peak UAV jamming power", "dBm"},
    {"bandwidth_hz", 1e6, 1.0, 1e10, false, "bandwidth B", "Hz"},
    {"noise_dbm", -110.0, -200.0, 0.0, false, "noise power sigma^2 at every receiver", "dBm"},
    {"sigma_rsi2_dbm", -80.0, -200.0, 0.0, false,
     "loop interference level (mean RSI gain) sigma_RSI^2", "dBm"},
    {"kappa", 2.0, 2.0, 6.0, false, "S-E path-loss exponent (not stated in the paper; assumption)",
     "1"},
    {"epsilon", 1e-4, 1e-12, 0.5, false, "BCD stop: fractional increase of EE below this", "1"},
    {"p0_w", 79.856, 0.1, 1e5, false, "blade profile power P0", "W"},
    {"pi_w", 88.628, 0.1, 1e5, false, "induced power in hover Pi", "W"},
    {"u_tip_mps", 120.0, 10.0, 300.0, false, "rotor blade tip speed Utip", "m/s"},
    {"v0_mps", 4.03, 0.1, 50.0, false, "mean rotor induced velocity in hover v0", "m/s"},
    {"d0", 0.6, 0.0, 10.0, false, "fuselage drag ratio d0", "1"},
    {"rho_kgpm3", 1.225, 0.01, 2.0, false, "air density rho", "kg/m^3"},
    {"solidity", 0.05, 0.0, 1.0, true, "rotor solidity s", "1"},
    {"rotor_area_m2", 0.503, 1e-4, 1e3, false, "rotor disc area A", "m^2"},
    {"a_max_mps2", 0.0, 0.0, 1e3, false,
     "maximum horizontal acceleration |q[n+1] - 2 q[n] + q[n-1]| / dt^2, the UAV starting and "
     "ending at rest (0: no limit, the paper's model)",
     "m/s^2", true},
    {"eve_radius_m", 0.0, 0.0, 1e5, false,
     "radius of the disc around (eve_x_m, eve_y_m) where E is, one point for the whole flight; "
     "P&T, NJ/T and NP/T maximize the worst case of (9) over it (0: E known, the paper's model)",
     "m", true, false, true},
}};

// The row of scenario key `name`, or nullptr.
constexpr const ScenarioKey* FindScenarioKey(std::string_view name) {
  for (const ScenarioKey& key : kScenarioKeys) {
    if (key.name == name) return &key;
  }
  return nullptr;
}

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
  double eve_radius_m;  // 0: E known at eve_m; else anywhere within this distance of it
  double altitude_m;
  double max_speed_mps;
  double max_accel_mps2;  // 0: no acceleration limit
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
  bool HasEveUncertainty() const { return eve_radius_m > 0.0; }
  // The shortest feasible flight time: |qF - q0| / Vmax, or with an acceleration limit the
  // fewest whole slots whose ramp profile (MaxSlotStepsM) covers |qF - q0|.
  double MinDurationS() const;
  // Omega = Vmax dt: the longest segment in one slot.
  double MaxStepM() const { return max_speed_mps * slot_s; }
  bool HasAccelLimit() const { return max_accel_mps2 > 0.0; }
  // a_max dt^2: the largest second difference |q[n+1] - 2 q[n] + q[n-1]|.
  double MaxAccelStepM() const { return max_accel_mps2 * slot_s * slot_s; }
  // The longest step of each of `slots` slots from rest to rest: min(Vmax dt, a_max dt^2 min(n,
  // slots + 1 - n)) for n = 1..slots (Vmax dt without a limit). Its sum is the longest distance
  // a flight of that many slots can cover along a line.
  Eigen::VectorXd MaxSlotStepsM(int slots) const;
};

// `given` with every key it lacks at its default, unvalidated: a campaign's base scenario may be
// invalid where every job's swept values replace it.
ScenarioValues WithDefaults(const ScenarioValues& given);

// Validates `values` (missing keys take their defaults) and converts to SI. Throws InputError with
// a one-line message naming the key, its value and the allowed range.
Scenario MakeScenario(const ScenarioValues& values);

// Converts one textual value of key `key`; throws InputError for empty, non-numeric or non-finite.
double ParseScenarioNumber(std::string_view key, std::string_view text);

// True if `key` is a scenario key.
bool IsScenarioKey(std::string_view key);

// The allowed range of `key` as text, "[1, 200]" or "(0, 1]" (messages, --help, docs/model.md).
std::string RangeText(const ScenarioKey& key);

inline double DbToLinear(double db) { return std::pow(10.0, db / 10.0); }
inline double DbmToWatts(double dbm) { return std::pow(10.0, (dbm - 30.0) / 10.0); }
inline double WattsToDbm(double w) { return 10.0 * std::log10(w) + 30.0; }

}  // namespace uavsec

#endif  // UAVSEC_MODEL_SCENARIO_H_
