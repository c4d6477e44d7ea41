#ifndef UAVSEC_SAMPLE_ISA_H_
#define UAVSEC_SAMPLE_ISA_H_

#include <string>
#include <vector>

namespace uavsec {

// The x86-64 instruction sets the sampler is compiled for. The random numbers are the same on
// every one (Philox is integer arithmetic); the rates go through glibc's vector logarithms of the
// matching width, so the last bits of a result may depend on the instruction set. The one used is
// recorded in every evaluation; forcing one (e.g. kAvx2 on a mixed cluster) makes results
// bit-identical across machines that all support it.
enum class Isa { kBaseline, kAvx2, kAvx512 };

// kBaseline is x86-64 (SSE2); kAvx2 needs AVX2 and FMA; kAvx512 needs AVX-512F.
bool IsaSupported(Isa isa);
Isa BestIsa();                     // the widest one this CPU supports
std::vector<Isa> SupportedIsas();  // narrowest first
const char* IsaName(Isa isa);      // "baseline", "avx2", "avx512"
// A name of IsaName() or "auto" (= BestIsa()) for this CPU; InputError naming `what` (the option
// or key) if the name is unknown or the CPU lacks the instruction set.
Isa ResolveIsa(const std::string& what, const std::string& name);

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_ISA_H_
