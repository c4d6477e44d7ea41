#include "uavsec/model/fading.h"

#include <sstream>
#include <stdexcept>

namespace uavsec::fading {

std::string Rician::Describe() const {
  std::ostringstream out;
  out << "Rician K = " << 10.0 * std::log10(k) << " dB";
  return out.str();
}

void Rician::Validate() const {
  if (!(k >= 0.0)) {
    throw std::invalid_argument("Rician K = " + std::to_string(k) +
                                " must be >= 0 (linear; K_dB in [-inf, +inf])");
  }
}

std::string Nakagami::Describe() const {
  std::ostringstream out;
  out << "Nakagami m = " << m;
  return out.str();
}

void Nakagami::Validate() const {
  if (!(m >= 0.5) || std::isinf(m) || 2.0 * m != std::floor(2.0 * m)) {
    throw std::invalid_argument("Nakagami m = " + std::to_string(m) +
                                " must be 0.5, 1, 1.5, ... (a finite multiple of 0.5)");
  }
}

void Validate(const Model& model) {
  std::visit([](const auto& f) { f.Validate(); }, model);
}

std::string Describe(const Model& model) {
  return std::visit([](const auto& f) { return f.Describe(); }, model);
}

}  // namespace uavsec::fading
