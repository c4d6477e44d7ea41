#ifndef UAVSEC_SAMPLE_EVALUATE_H_
#define UAVSEC_SAMPLE_EVALUATE_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"
#include "uavsec/sample/kernel.h"

namespace uavsec {

struct EvaluationOptions {
  // Fixed sample count per slot (used when rel_stderr is 0).
  std::int64_t samples_per_slot = 1'000'000;
  // Precision target: sample each slot in chunks until the standard errors of R_U and R_E are at
  // most rel_stderr times their means (or max_samples_per_slot is reached). 0 = off.
  double rel_stderr = 0.0;
  std::int64_t max_samples_per_slot = 100'000'000;
  std::uint64_t seed = 1;
  // Names the fading realization: designs evaluated with the same seed and stream see the same
  // draws slot by slot (common random numbers for paired comparisons).
  std::uint32_t stream = 0;
  int threads = 1;  // results do not depend on it
  // Flights drawn for the distribution of secrecy bits per flight (each slot's fading drawn
  // independently; flight k uses sample k of every slot).
  std::int64_t flights = 10'000;
  Precision precision = Precision::kDouble;
  // Compiled variant of the kernel (isa.h); must be supported by this CPU.
  Isa isa = BestIsa();
  std::function<void(int slots_done, int slots_total)> progress;

  bool IsValid(std::string* error) const;
};

// Per-slot results (N entries each) and design-level summaries of one evaluation.
struct Evaluation {
  Eigen::VectorXd rate_u_mc, rate_u_stderr, rate_u_bound, rate_u_exact;  // bps/Hz
  Eigen::VectorXd rate_e_mc, rate_e_stderr, rate_e_bound, rate_e_exact;
  Eigen::VectorXd secrecy_ergodic_mc, secrecy_ergodic_stderr;  // [R_U - R_E]^+ of the MC means
  Eigen::VectorXd secrecy_instant_mc, secrecy_instant_stderr;  // E [R_U - R_E]^+
  // Bound audit, oriented so that a valid bound gives z >= 0 up to noise:
  // z_u = (MC - bound) / stderr for the UAV's lower bound (5), z_e = (bound - MC) / stderr for
  // E's upper bound (6). The stderr used has a floor of 1e-12 of the rate for deterministic slots.
  Eigen::VectorXd z_u, z_e;
  Eigen::VectorXd gap_u, gap_e;  // tightness: exact - bound (>= 0) and bound - exact (>= 0)
  Eigen::VectorXd samples;       // samples drawn per slot
  Eigen::VectorXd flight_bits;   // secrecy bits of each simulated flight
  // Batch means for paired comparisons: entry k is the ergodic EE estimated from sample chunk k
  // alone (full chunks of kEvaluationChunkSamples, linearized over the slots whose ergodic
  // secrecy rate is positive). Chunk k of slot n holds the same draws in every design evaluated
  // with the same seed and stream, so differences of these entries between two designs estimate
  // the variance of their paired EE difference. Empty with a precision target.
  Eigen::VectorXd ee_chunk_bits_per_j;

  double ee_ergodic_bits_per_j = 0, ee_ergodic_stderr = 0;  // B dt sum [R_U - R_E]^+ / E, MC
  double ee_instant_bits_per_j = 0, ee_instant_stderr = 0;  // B dt sum E[.]^+ / E, MC
  double ee_exact_bits_per_j = 0;                           // closed form
  double ee_bound_bits_per_j = 0;                           // objective (9)
  double min_z_u = 0, min_z_e = 0;
  bool bound_holds = true;  // no slot violates either bound by more than 5 stderr
  int slots_violating = 0;
  double flight_bits_mean = 0, flight_bits_sd = 0;
  double flight_bits_q01 = 0, flight_bits_q05 = 0, flight_bits_q50 = 0;
  double wall_time_s = 0;
};

// Samples per chunk: the unit of work, of the precision check and of the batch means.
inline constexpr std::int64_t kEvaluationChunkSamples = 64 * kBatchSamples;

// A z below this (in standard errors) is a bound violation.
inline constexpr double kViolationZ = -5.0;

Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options);

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_EVALUATE_H_
