#ifndef UAVSEC_TESTS_SUPPORT_PLAN_FILE_H_
#define UAVSEC_TESTS_SUPPORT_PLAN_FILE_H_

#include <stdexcept>
#include <string>

#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/design_file.h"
#include "uavsec/plan/planner.h"

namespace uavsec::testing {

// A plan read back from a design file WriteDesignFile wrote: the design and every field of its
// summary but the wall time, so that tests can check a plan made in another process.
inline PlanResult ReadPlanResult(const std::string& path) {
  PlanResult out;
  out.design = ReadDesignFile(path).design;
  const h5::Object root = h5::OpenFile(path, /*writable=*/false);
  PlanSummary& s = out.summary;
  const auto termination = [](const std::string& name) {
    for (Termination t : {Termination::kConverged, Termination::kMaxIterations,
                          Termination::kStalled, Termination::kFailed}) {
      if (TerminationName(t) == name) return t;
    }
    throw std::runtime_error("unknown termination '" + name + "'");
  };
  const auto read_int = [&](const char* name) {
    return static_cast<int>(h5::ReadIntAttribute(root, name));
  };
  s.iterations = read_int("iterations");
  s.termination = termination(h5::ReadStringAttribute(root, "termination"));
  s.termination_message = h5::ReadStringAttribute(root, "termination_message");
  s.converged = read_int("converged") == 1;
  s.start = h5::ReadStringAttribute(root, "initial_trajectory");
  s.ee_history_bits_per_j = h5::ReadDoubleDataset(root, "ee_history_bits_per_j").data;
  s.jamming_sca_iterations = read_int("jamming_sca_iterations");
  s.dinkelbach_iterations = read_int("dinkelbach_iterations");
  s.penalty_stages = read_int("penalty_stages");
  s.ceres_iterations = read_int("ceres_iterations");
  BlockDiagnostics& d = s.diagnostics;
  d.ceres_convergence = read_int("ceres_convergence");
  d.ceres_no_convergence = read_int("ceres_no_convergence");
  d.ceres_failure = read_int("ceres_failure");
  d.jamming_sca_cap_hits = read_int("jamming_sca_cap_hits");
  d.multiplier_cap_hits = read_int("multiplier_cap_hits");
  d.penalty_stage_cap_hits = read_int("penalty_stage_cap_hits");
  d.dinkelbach_cap_hits = read_int("dinkelbach_cap_hits");
  d.trajectory_steps_rejected = read_int("trajectory_steps_rejected");
  d.max_restoration_blend = h5::ReadDoubleAttribute(root, "max_restoration_blend");
  if (!h5::Exists(root, "starts")) return out;
  const h5::Object g = h5::OpenGroup(root, "starts");
  const auto names = h5::ReadStringDataset(g, "name");
  const auto kinds = h5::ReadStringDataset(g, "kind");
  const auto terminations = h5::ReadStringDataset(g, "termination");
  const auto messages = h5::ReadStringDataset(g, "termination_message");
  const auto ee_bound = h5::ReadDoubleDataset(g, "ee_bound_bits_per_j").data;
  const auto ee_exact = h5::ReadDoubleDataset(g, "ee_exact_bits_per_j").data;
  const auto iterations = h5::ReadIntDataset(g, "iterations");
  for (size_t i = 0; i < names.size(); ++i) {
    StartRecord r;
    r.name = names.at(i);
    r.kind =
        kinds.at(i) == StartKindName(StartKind::kOwn) ? StartKind::kOwn : StartKind::kBenchmark;
    r.ee_bound_bits_per_j = ee_bound.at(i);
    r.ee_exact_bits_per_j = ee_exact.at(i);
    r.iterations = static_cast<int>(iterations.at(i));
    r.termination = termination(terminations.at(i));
    r.termination_message = messages.at(i);
    s.starts.push_back(r);
  }
  return out;
}

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_PLAN_FILE_H_
