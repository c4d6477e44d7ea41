#include "uavsec/model/fading.h"

#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace uavsec::fading {

void Validate(const Model& model) {
  if (const auto* r = std::get_if<Rician>(&model); r != nullptr && !(r->k >= 0.0)) {
    throw std::invalid_argument("Rician K = " + std::to_string(r->k) +
                                " must be >= 0 (linear; K_dB in [-inf, +inf])");
  }
  if (const auto* n = std::get_if<Nakagami>(&model);
      n != nullptr &&
      (!(n->m >= 0.5) || std::isinf(n->m) || 2.0 * n->m != std::floor(2.0 * n->m))) {
    throw std::invalid_argument("Nakagami m = " + std::to_string(n->m) +
                                " must be 0.5, 1, 1.5, ... (a finite multiple of 0.5)");
  }
}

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
