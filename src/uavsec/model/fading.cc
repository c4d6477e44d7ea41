#include "uavsec/model/fading.h"

#include <sstream>
#include <type_traits>

namespace uavsec::fading {

std::string Describe(const Model& model) {
  return std::visit(
      [](const auto& f) -> std::string {
        using F = std::decay_t<decltype(f)>;
        std::ostringstream out;
        if constexpr (std::is_same_v<F, LineOfSight>) {
          out << "LoS";
        } else if constexpr (std::is_same_v<F, Rayleigh>) {
          out << "Rayleigh";
        } else if constexpr (std::is_same_v<F, Rician>) {
          out << "Rician K = " << 10.0 * std::log10(f.k) << " dB";
        } else {
          out << "Nakagami m = " << f.m;
        }
        return out.str();
      },
      model);
}

}  // namespace uavsec::fading
