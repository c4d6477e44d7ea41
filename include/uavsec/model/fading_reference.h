#ifndef UAVSEC_MODEL_FADING_REFERENCE_H_
#define UAVSEC_MODEL_FADING_REFERENCE_H_

// Exact ergodic rates for every combination of fading models, independent of the sampler, by
// numerical integration: the references for models without a closed form (Rician, Nakagami-m).

#include "uavsec/model/fading.h"

namespace uavsec::fading {

// E log2(1 + a G / (b H + c)) (bps/Hz) for independent unit-mean gains G ~ `signal` and
// H ~ `interference`: a >= 0 the mean signal power, b >= 0 the mean interference power, c > 0 the
// noise power. Computed through Hamdi's identity
//   E ln(1 + X/(Y + 1)) = int_0^inf M_Y(s) (1 - M_X(s)) e^{-s} / s ds,  M_X(s) = E e^{-s X},
// with X = a G / c, Y = b H / c, by exp-sinh quadrature in long double (relative accuracy about
// 1e-13; the tests check it against closed forms and a second quadrature to 1e-10). Throws
// std::invalid_argument on a negative power, c <= 0, K < 0 or m not a positive multiple of 1/2.
double ErgodicRateReference(const Model& signal, double a, const Model& interference, double b,
                            double c);

// The one-link case E log2(1 + snr G) = ErgodicRateReference(model, snr, LoS, 0, 1).
double ErgodicRateReference(const Model& model, double snr);

}  // namespace uavsec::fading

#endif  // UAVSEC_MODEL_FADING_REFERENCE_H_
