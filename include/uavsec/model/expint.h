#ifndef UAVSEC_MODEL_EXPINT_H_
#define UAVSEC_MODEL_EXPINT_H_

namespace uavsec {

// The scaled exponential integral x -> e^x E1(x) for x > 0, computed directly (never as
// exp(x) * E1(x), which overflows or underflows): the power series of E1 for x <= 1 and the
// continued fraction of e^x E1(x) beyond. Relative accuracy about 1e-15 over [1e-300, 1e300].
// Returns +inf at x = 0 and the limit 0 at x = +inf.
double ScaledExpint1(double x);

// d/dx [e^x E1(x)] = e^x E1(x) - 1/x, without the cancellation of that difference at large x.
double ScaledExpint1Derivative(double x);

// 1 - x e^x E1(x) (= -x d/dx[e^x E1(x)]), accurate for every x > 0 (about 1/x for large x).
double OneMinusXScaledExpint1(double x);

}  // namespace uavsec

#endif  // UAVSEC_MODEL_EXPINT_H_
