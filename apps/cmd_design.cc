#include <cstdio>
#include <iostream>

#include "cli.h"
#include "uavsec/durable/files.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/design_import.h"
#include "uavsec/model/design.h"
#include "uavsec/printable.h"

namespace uavsec::cli {

namespace {

constexpr const char* kImportUsage =
    "uavsec design import FILE --name LABEL --out design.h5 [--scenario FILE] [--KEY VALUE ...] "
    "[--allow-infeasible]";

int Import(const std::vector<std::string>& args) {
  po::options_description options(kImportUsage);
  options.add_options()("help,h", "print this help")(
      "name", po::value<std::string>(),
      "the design's name in every file and comparison (not an algorithm's name)")(
      "out", po::value<std::string>(), "design file to write (HDF5)")(
      "scenario", po::value<std::string>()->default_value(""),
      "scenario file (INI) the design was made for; default: built-in paper scenario")(
      "allow-infeasible", "import a design that violates constraints (1)-(4) (recorded)")(
      "quiet,q", "no summary on stderr");
  AddScenarioOptions(options);
  po::variables_map vm;
  if (!ParseCommand(
          args, options,
          {{"file", "FILE", "the design: CSV (x_m,y_m,p_s_w,p_u_w), MAT (q, p_s, p_u) or HDF5"}},
          &vm)) {
    return kExitOk;
  }
  if (!vm.count("file")) throw InputError(std::string("usage: ") + kImportUsage);
  if (!vm.count("name")) throw InputError("missing --name LABEL (the design's name)");
  if (!vm.count("out")) throw InputError("missing --out FILE");
  const std::string file = vm["file"].as<std::string>(), out = vm["out"].as<std::string>();
  CheckDesignLabel(vm["name"].as<std::string>());
  CheckDesignSource(file);  // what the input is comes before where the output may go
  const Scenario s = ResolveScenario(vm["scenario"].as<std::string>(), vm);
  std::vector<std::string> inputs = {file};
  if (!vm["scenario"].as<std::string>().empty()) inputs.push_back(vm["scenario"].as<std::string>());
  durable::CheckOutputOutsideInputs("--out", out, inputs);
  durable::CheckWritableDestination(out);

  const DesignImport d =
      ImportDesign(file, s, vm["name"].as<std::string>(), vm.count("allow-infeasible") > 0);
  WriteImportedDesignFile(out, s, d);
  if (!vm.count("quiet")) {
    const DesignMetrics& m = d.metrics;
    std::fprintf(
        stderr,
        "design import: %s (%s, N = %d): bound EE %.2f bit/J, exact EE %.2f bit/J%s -> %s\n",
        text::Printable(d.label).c_str(), ExternalFormatName(d.format).c_str(), d.design.NumSlots(),
        m.ee_bound_bits_per_j, m.ee_exact_bits_per_j,
        d.feasibility.Feasible() ? "" : " (INFEASIBLE, recorded)", text::Printable(out).c_str());
  }
  return kExitOk;
}

}  // namespace

int DesignCommand(const std::vector<std::string>& args) {
  const std::string usage = std::string("usage: ") + kImportUsage;
  if (args.empty()) throw InputError(usage);
  if (args[0] == "import") return Import({args.begin() + 1, args.end()});
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << usage << "\n";
    return kExitOk;
  }
  throw InputError("unknown design action '" + args[0] + "'; " + usage);
}

}  // namespace uavsec::cli
