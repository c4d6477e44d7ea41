#include <cstdio>
#include <iostream>

#include "cli.h"
#include "uavsec/error.h"
#include "uavsec/model/energy.h"
#include "uavsec/printable.h"

namespace uavsec::cli {

int ScenarioCommand(const std::vector<std::string>& args) {
  if (!args.empty() && !args[0].starts_with("-") && args[0] != "show") {
    throw InputError("unknown scenario action '" + args[0] +
                     "'; usage: uavsec scenario show [FILE] [--KEY VALUE ...]");
  }
  po::options_description options("uavsec scenario show [FILE] [--KEY VALUE ...]");
  options.add_options()("help,h", "print this help");
  AddScenarioOptions(options);
  po::variables_map vm;
  if (!ParseCommand(args, options,
                    {{"action", "show", "print the resolved scenario (the only action)"},
                     {"file", "FILE", "scenario file (INI); default: built-in paper scenario"}},
                    &vm)) {
    return kExitOk;
  }
  if (!vm.count("action") || vm["action"].as<std::string>() != "show") {
    throw InputError("usage: uavsec scenario show [FILE] [--KEY VALUE ...]");
  }
  const std::string file = vm.count("file") ? vm["file"].as<std::string>() : "";
  const Scenario s = ResolveScenario(file, vm);

  std::printf("# scenario: %s\n",
              file.empty() ? "built-in (paper, Section IV)" : text::Printable(file).c_str());
  for (const ScenarioKey& key : kScenarioKeys) {
    std::printf("%-16s = %-12.10g # %s\n", std::string(key.name).c_str(),
                s.values.at(std::string(key.name)), std::string(key.description).c_str());
  }
  std::printf("\n# derived\n");
  std::printf("%-28s = %d\n", "n_slots", s.num_slots);
  std::printf("%-28s = %.6g s\n", "min_flight_time", s.MinDurationS());
  std::printf("%-28s = %.6g m\n", "max_step_per_slot", s.MaxStepM());
  std::printf("%-28s = %.6g W\n", "hover_power", HoverPowerW(s.uav));
  std::printf("%-28s = %.4f m/s (%.4g W)\n", "min_power_speed", MinPowerSpeedMps(s.uav),
              PropulsionPowerW(s.uav, MinPowerSpeedMps(s.uav)));
  std::printf("%-28s = %.4f m/s (%.4g J/m)\n", "max_range_speed", MaxRangeSpeedMps(s.uav),
              PropulsionPowerW(s.uav, MaxRangeSpeedMps(s.uav)) / MaxRangeSpeedMps(s.uav));
  std::printf("%-28s = %.6g W\n", "source_power_avg", s.source_power_avg_w);
  std::printf("%-28s = %.6g W\n", "source_power_max", s.source_power_max_w);
  std::printf("%-28s = %.6g W\n", "jam_power_avg", s.jam_power_avg_w);
  std::printf("%-28s = %.6g W\n", "jam_power_max", s.jam_power_max_w);
  std::printf("%-28s = %.6g W\n", "noise", s.noise_w);
  std::printf("%-28s = %.6g W\n", "sigma_rsi2", s.rsi_gain_w);
  std::printf("%-28s = %.6g\n", "source_eve_mean_gain", s.SourceEveGain());
  return kExitOk;
}

}  // namespace uavsec::cli
