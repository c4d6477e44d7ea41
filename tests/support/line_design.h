#ifndef UAVSEC_TESTS_SUPPORT_LINE_DESIGN_H_
#define UAVSEC_TESTS_SUPPORT_LINE_DESIGN_H_

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"

namespace uavsec::testing {

// A design that flies from q0 to qF in a straight line with powers that vary along it, so that
// slots differ (near and far from S and E, weak and strong jamming).
inline Design LineDesign(const Scenario& s) {
  Design d{Eigen::MatrixX2d(s.num_slots + 1, 2), Eigen::VectorXd(s.num_slots),
           Eigen::VectorXd(s.num_slots)};
  for (int i = 0; i <= s.num_slots; ++i) {
    const double f = static_cast<double>(i) / s.num_slots;
    d.q_m.row(i) = ((1 - f) * s.q0_m + f * s.qf_m).transpose();
  }
  for (int i = 0; i < s.num_slots; ++i) {
    const double f = (i + 0.5) / s.num_slots;
    d.p_s_w[i] = s.source_power_max_w * (0.2 + 0.8 * f);
    d.p_u_w[i] = s.jam_power_max_w * (1.0 - 0.9 * f);
  }
  return d;
}

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_LINE_DESIGN_H_
