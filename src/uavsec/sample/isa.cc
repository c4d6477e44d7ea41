#include "uavsec/sample/isa.h"

#include "uavsec/error.h"

namespace uavsec {

bool IsaSupported(Isa isa) {
  switch (isa) {
    case Isa::kBaseline:
      return true;
    case Isa::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::kAvx512:
      return __builtin_cpu_supports("avx512f");
  }
  return false;
}

Isa BestIsa() {
  static const Isa best = IsaSupported(Isa::kAvx512) ? Isa::kAvx512
                          : IsaSupported(Isa::kAvx2) ? Isa::kAvx2
                                                     : Isa::kBaseline;
  return best;
}

std::vector<Isa> SupportedIsas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::kBaseline, Isa::kAvx2, Isa::kAvx512}) {
    if (IsaSupported(isa)) out.push_back(isa);
  }
  return out;
}

const char* IsaName(Isa isa) {
  switch (isa) {
    case Isa::kBaseline:
      return "baseline";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kAvx512:
      return "avx512";
  }
  return "?";
}

Isa ResolveIsa(const std::string& what, const std::string& name) {
  if (name == "auto") return BestIsa();
  for (Isa isa : {Isa::kBaseline, Isa::kAvx2, Isa::kAvx512}) {
    if (name != IsaName(isa)) continue;
    if (IsaSupported(isa)) return isa;
    std::string supported;
    for (Isa s : SupportedIsas())
      supported += std::string(supported.empty() ? "" : ", ") + IsaName(s);
    throw InputError(what + " = '" + name + "' is not supported by this CPU (supported: auto, " +
                     supported + ")");
  }
  throw InputError(what + " = '" + name + "' must be auto, baseline, avx2 or avx512");
}

}  // namespace uavsec
