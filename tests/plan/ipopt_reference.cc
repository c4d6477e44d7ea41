#include "plan/ipopt_reference.h"

#include <IpStdCInterface.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

namespace uavsec::testing {
namespace {

// Variable layout: q[1..N-1] (2 each), then s[1..N], then g and m of each active slot n < N
// (slot N sits at the fixed qF: its terms are constants).
struct Layout {
  int n;                    // slots
  std::vector<int> active;  // active slots n in 1..N-1 (1-based)
  int Q(int node) const { return node >= 1 && node <= n - 1 ? 2 * (node - 1) : -1; }
  int S(int seg) const { return 2 * (n - 1) + (seg - 1); }
  int G(int k) const { return 2 * (n - 1) + n + k; }
  int M(int k) const { return 2 * (n - 1) + n + static_cast<int>(active.size()) + k; }
  int NumVars() const { return 2 * (n - 1) + n + 2 * static_cast<int>(active.size()); }
  bool accel = false;  // the acceleration limit: one constraint per node 0..N after the rest
  // Constraints: mobility[N], induced[N], g[active], m[active], then acceleration[N+1].
  int AccelCon(int node) const { return 2 * n + 2 * static_cast<int>(active.size()) + node; }
  int NumCons() const { return AccelCon(0) + (accel ? n + 1 : 0); }
};

struct Context {
  const TrajectorySurrogate* sur;
  double lambda;
  Layout layout;
  Eigen::Vector2d q0, qf, eve;
  double h2, dt, omega2, v0dt2, blade, parasite, p0, pi;
  double accel2;                          // (a_max dt^2)^2
  std::vector<std::pair<int, int>> hess;  // lower-triangle structure
  std::map<std::pair<int, int>, int> hess_index;

  Eigen::Vector2d Node(const Number* x, int node) const {
    if (node == 0) return q0;
    if (node == layout.n) return qf;
    const int i = layout.Q(node);
    return {x[i], x[i + 1]};
  }
  void AddHess(int i, int j) {
    if (i < 0 || j < 0) return;
    if (i < j) std::swap(i, j);
    if (hess_index.emplace(std::make_pair(i, j), static_cast<int>(hess.size())).second) {
      hess.emplace_back(i, j);
    }
  }
};

// The second difference at `node` as coefficients of nodes, at rest beyond q0 and qF:
// q[n+1] - 2 q[n] + q[n-1] inside, q[1] - q[0] and q[N-1] - q[N] at the ends.
std::vector<std::pair<int, double>> SecondDifference(const Layout& l, int node) {
  if (node == 0) return {{0, -1.0}, {1, 1.0}};
  if (node == l.n) return {{l.n - 1, 1.0}, {l.n, -1.0}};
  return {{node - 1, 1.0}, {node, -2.0}, {node + 1, 1.0}};
}

Eigen::Vector2d SecondDifferenceAt(const Context& c, const Number* x, int node) {
  Eigen::Vector2d d = Eigen::Vector2d::Zero();
  for (const auto& [j, w] : SecondDifference(c.layout, node)) d += w * c.Node(x, j);
  return d;
}

// Adds a 2x2 block `h` at (node_a, node_b) (full matrix semantics) into the lower triangle.
void AddBlock(const Context& c, Number* values, int a, int b, const Eigen::Matrix2d& h) {
  const int ia = c.layout.Q(a), ib = c.layout.Q(b);
  if (ia < 0 || ib < 0) return;
  for (int r = 0; r < 2; ++r) {
    for (int col = 0; col < 2; ++col) {
      int i = ia + r, j = ib + col;
      if (i < j) continue;  // upper triangle: its mirror is added by the symmetric call
      values[c.hess_index.at({i, j})] += h(r, col);
    }
  }
}

// Hessian contribution of a function of dq = q[b] - q[a] with 2x2 Hessian h.
void AddSegmentHessian(const Context& c, Number* values, int a, int b, const Eigen::Matrix2d& h) {
  AddBlock(c, values, b, b, h);
  AddBlock(c, values, a, a, h);
  if (c.layout.Q(a) >= 0 && c.layout.Q(b) >= 0) {
    // (b, a) block of -h; b > a so it lies in the lower triangle entirely.
    const int ia = c.layout.Q(a), ib = c.layout.Q(b);
    for (int r = 0; r < 2; ++r)
      for (int col = 0; col < 2; ++col) values[c.hess_index.at({ib + r, ia + col})] -= h(r, col);
  }
}

Bool EvalF(Index, Number* x, Bool, Number* obj, UserDataPtr data) {
  const Context& c = *static_cast<Context*>(data);
  double f = 0.0;
  for (int seg = 1; seg <= c.layout.n; ++seg) {
    const Eigen::Vector2d dq = c.Node(x, seg) - c.Node(x, seg - 1);
    const double v2 = dq.squaredNorm() / (c.dt * c.dt), v = std::sqrt(v2);
    f += c.lambda * (c.p0 + c.blade * v2 + c.pi * x[c.layout.S(seg)] + c.parasite * v2 * v);
  }
  const auto& slots = c.sur->slots;
  for (size_t k = 0; k < c.layout.active.size(); ++k) {
    const SlotSurrogate& sl = slots[c.layout.active[k] - 1];
    f -= sl.RateLower(x[c.layout.G(static_cast<int>(k))]) -
         sl.EveUpper(x[c.layout.M(static_cast<int>(k))]);
  }
  // Slot N at qF and inactive slots: constants (inactive ones contribute nothing).
  const SlotSurrogate& last = slots[c.layout.n - 1];
  if (last.active) {
    f -= last.RateLower(c.h2 + c.qf.squaredNorm()) -
         last.EveUpper(c.h2 + last.eve_weight * (c.qf - c.eve).squaredNorm() + last.eve_offset_m2);
  }
  *obj = f;
  return TRUE;
}

Bool EvalGradF(Index n_vars, Number* x, Bool, Number* grad, UserDataPtr data) {
  const Context& c = *static_cast<Context*>(data);
  std::fill(grad, grad + n_vars, 0.0);
  for (int seg = 1; seg <= c.layout.n; ++seg) {
    const Eigen::Vector2d dq = c.Node(x, seg) - c.Node(x, seg - 1);
    const double norm = dq.norm();
    const Eigen::Vector2d d =
        c.lambda *
        (2.0 * c.blade / (c.dt * c.dt) + 3.0 * c.parasite * norm / (c.dt * c.dt * c.dt)) * dq;
    if (c.layout.Q(seg) >= 0) grad[c.layout.Q(seg)] += d.x(), grad[c.layout.Q(seg) + 1] += d.y();
    if (c.layout.Q(seg - 1) >= 0)
      grad[c.layout.Q(seg - 1)] -= d.x(), grad[c.layout.Q(seg - 1) + 1] -= d.y();
    grad[c.layout.S(seg)] += c.lambda * c.pi;
  }
  for (size_t k = 0; k < c.layout.active.size(); ++k) {
    const SlotSurrogate& sl = c.sur->slots[c.layout.active[k] - 1];
    grad[c.layout.G(static_cast<int>(k))] += sl.RateLowerSlope();
    grad[c.layout.M(static_cast<int>(k))] += sl.EveUpperSlope();
  }
  return TRUE;
}

Bool EvalG(Index, Number* x, Bool, Index, Number* g, UserDataPtr data) {
  const Context& c = *static_cast<Context*>(data);
  const int n = c.layout.n;
  for (int seg = 1; seg <= n; ++seg) {
    const Eigen::Vector2d dq = c.Node(x, seg) - c.Node(x, seg - 1);
    const SegmentSurrogate& sg = c.sur->segments[seg - 1];
    const double s = x[c.layout.S(seg)];
    g[seg - 1] = dq.squaredNorm() - c.omega2;  // (1)
    const double f_k = sg.s_k * sg.s_k + 2.0 * sg.s_k * (s - sg.s_k) +
                       (2.0 * sg.psi_k.dot(dq) - sg.psi_k.squaredNorm()) / c.v0dt2;  // (19)
    g[n + seg - 1] = 1.0 / (s * s) - f_k;                                            // (21)
  }
  for (size_t k = 0; k < c.layout.active.size(); ++k) {
    const Eigen::Vector2d q = c.Node(x, c.layout.active[k]);
    g[2 * n + k] = c.h2 + q.squaredNorm() - x[c.layout.G(static_cast<int>(k))];  // (22)
    const SlotSurrogate& sl = c.sur->slots[c.layout.active[k] - 1];
    g[2 * n + c.layout.active.size() + k] = c.h2 + sl.eve_weight * (q - c.eve).squaredNorm() +
                                            sl.eve_offset_m2 -
                                            x[c.layout.M(static_cast<int>(k))];  // (23)
  }
  if (c.layout.accel) {
    for (int node = 0; node <= n; ++node) {
      g[c.layout.AccelCon(node)] = SecondDifferenceAt(c, x, node).squaredNorm() - c.accel2;
    }
  }
  return TRUE;
}

// Jacobian entries, in one fixed order shared by structure and values.
template <typename Emit>
void ForEachJacobianEntry(const Context& c, const Number* x, Emit emit) {
  const int n = c.layout.n;
  for (int seg = 1; seg <= n; ++seg) {
    const Eigen::Vector2d dq =
        x ? Eigen::Vector2d(c.Node(x, seg) - c.Node(x, seg - 1)) : Eigen::Vector2d::Zero();
    for (int node : {seg - 1, seg}) {
      const double sign = node == seg ? 1.0 : -1.0;
      if (c.layout.Q(node) < 0) continue;
      emit(seg - 1, c.layout.Q(node), sign * 2.0 * dq.x());
      emit(seg - 1, c.layout.Q(node) + 1, sign * 2.0 * dq.y());
    }
  }
  for (int seg = 1; seg <= n; ++seg) {
    const SegmentSurrogate& sg = c.sur->segments[seg - 1];
    const double s = x ? x[c.layout.S(seg)] : 1.0;
    emit(n + seg - 1, c.layout.S(seg), -2.0 / (s * s * s) - 2.0 * sg.s_k);
    for (int node : {seg - 1, seg}) {
      const double sign = node == seg ? 1.0 : -1.0;
      if (c.layout.Q(node) < 0) continue;
      emit(n + seg - 1, c.layout.Q(node), -sign * 2.0 * sg.psi_k.x() / c.v0dt2);
      emit(n + seg - 1, c.layout.Q(node) + 1, -sign * 2.0 * sg.psi_k.y() / c.v0dt2);
    }
  }
  const int a = static_cast<int>(c.layout.active.size());
  for (int k = 0; k < a; ++k) {
    const int node = c.layout.active[k];
    const Eigen::Vector2d q = x ? c.Node(x, node) : Eigen::Vector2d::Zero();
    emit(2 * n + k, c.layout.Q(node), 2.0 * q.x());
    emit(2 * n + k, c.layout.Q(node) + 1, 2.0 * q.y());
    emit(2 * n + k, c.layout.G(k), -1.0);
    const double w = c.sur->slots[node - 1].eve_weight;
    emit(2 * n + a + k, c.layout.Q(node), 2.0 * w * (q.x() - c.eve.x()));
    emit(2 * n + a + k, c.layout.Q(node) + 1, 2.0 * w * (q.y() - c.eve.y()));
    emit(2 * n + a + k, c.layout.M(k), -1.0);
  }
  if (!c.layout.accel) return;
  for (int node = 0; node <= n; ++node) {
    const Eigen::Vector2d d = x ? SecondDifferenceAt(c, x, node) : Eigen::Vector2d::Zero();
    for (const auto& [j, w] : SecondDifference(c.layout, node)) {
      if (c.layout.Q(j) < 0) continue;
      emit(c.layout.AccelCon(node), c.layout.Q(j), 2.0 * w * d.x());
      emit(c.layout.AccelCon(node), c.layout.Q(j) + 1, 2.0 * w * d.y());
    }
  }
}

Bool EvalJacG(Index, Number* x, Bool, Index, Index, Index* rows, Index* cols, Number* values,
              UserDataPtr data) {
  const Context& c = *static_cast<Context*>(data);
  int k = 0;
  ForEachJacobianEntry(c, values ? x : nullptr, [&](int r, int col, double v) {
    if (values) {
      values[k] = v;
    } else {
      rows[k] = r;
      cols[k] = col;
    }
    ++k;
  });
  return TRUE;
}

Bool EvalH(Index, Number* x, Bool, Number obj_factor, Index, Number* mult, Bool, Index, Index* rows,
           Index* cols, Number* values, UserDataPtr data) {
  Context& c = *static_cast<Context*>(data);
  if (!values) {
    for (size_t k = 0; k < c.hess.size(); ++k)
      rows[k] = c.hess[k].first, cols[k] = c.hess[k].second;
    return TRUE;
  }
  std::fill(values, values + c.hess.size(), 0.0);
  const int n = c.layout.n;
  for (int seg = 1; seg <= n; ++seg) {
    const Eigen::Vector2d dq = c.Node(x, seg) - c.Node(x, seg - 1);
    const double norm = dq.norm();
    Eigen::Matrix2d h = Eigen::Matrix2d::Identity() * (2.0 * c.blade / (c.dt * c.dt));
    if (norm > 0.0) {
      h += 3.0 * c.parasite / (c.dt * c.dt * c.dt) *
           (norm * Eigen::Matrix2d::Identity() + dq * dq.transpose() / norm);
    }
    h *= obj_factor * c.lambda;
    h += mult[seg - 1] * 2.0 * Eigen::Matrix2d::Identity();  // mobility
    AddSegmentHessian(c, values, seg - 1, seg, h);
    const double s = x[c.layout.S(seg)];
    values[c.hess_index.at({c.layout.S(seg), c.layout.S(seg)})] +=
        mult[n + seg - 1] * 6.0 / (s * s * s * s);
  }
  const int a = static_cast<int>(c.layout.active.size());
  for (int k = 0; k < a; ++k) {
    const double eve_weight = c.sur->slots[c.layout.active[k] - 1].eve_weight;
    const double w = 2.0 * (mult[2 * n + k] + eve_weight * mult[2 * n + a + k]);
    AddBlock(c, values, c.layout.active[k], c.layout.active[k], w * Eigen::Matrix2d::Identity());
  }
  if (c.layout.accel) {
    // |sum_j w_j q[j]|^2: the block (i, j) is 2 w_i w_j I (AddBlock keeps the lower triangle).
    for (int node = 0; node <= n; ++node) {
      const double y = mult[c.layout.AccelCon(node)];
      for (const auto& [i, wi] : SecondDifference(c.layout, node)) {
        for (const auto& [j, wj] : SecondDifference(c.layout, node)) {
          AddBlock(c, values, i, j, 2.0 * y * wi * wj * Eigen::Matrix2d::Identity());
        }
      }
    }
  }
  return TRUE;
}

}  // namespace

double SolveDinkelbachWithIpopt(const TrajectorySurrogate& sur, double lambda,
                                const Trajectory& start, Trajectory* solution) {
  const Scenario& s = *sur.scenario;
  Context c;
  c.sur = &sur;
  c.lambda = lambda;
  c.layout.n = static_cast<int>(sur.slots.size());
  for (int node = 1; node < c.layout.n; ++node) {
    if (sur.slots[node - 1].active) c.layout.active.push_back(node);
  }
  c.q0 = s.q0_m, c.qf = s.qf_m, c.eve = s.eve_m;
  c.h2 = s.altitude_m * s.altitude_m;
  c.dt = s.slot_s;
  c.omega2 = s.MaxStepM() * s.MaxStepM();
  c.layout.accel = s.HasAccelLimit();
  c.accel2 = s.MaxAccelStepM() * s.MaxAccelStepM();
  c.v0dt2 = std::pow(s.uav.hover_induced_velocity_mps * s.slot_s, 2);
  c.blade = s.uav.blade_profile_power_w * 3.0 / (s.uav.tip_speed_mps * s.uav.tip_speed_mps);
  c.parasite = 0.5 * s.uav.fuselage_drag_ratio * s.uav.air_density_kgpm3 * s.uav.rotor_solidity *
               s.uav.rotor_disc_area_m2;
  c.p0 = s.uav.blade_profile_power_w;
  c.pi = s.uav.induced_power_w;
  const Layout& L = c.layout;
  for (int seg = 1; seg <= L.n; ++seg) {
    for (int a : {seg - 1, seg})
      for (int b : {seg - 1, seg})
        for (int r = 0; r < 2; ++r)
          for (int col = 0; col < 2; ++col)
            if (L.Q(a) >= 0 && L.Q(b) >= 0) c.AddHess(L.Q(a) + r, L.Q(b) + col);
    c.AddHess(L.S(seg), L.S(seg));
  }
  for (int node = 0; L.accel && node <= L.n; ++node) {
    for (const auto& [a, wa] : SecondDifference(L, node))
      for (const auto& [b, wb] : SecondDifference(L, node))
        for (int r = 0; r < 2; ++r)
          for (int col = 0; col < 2; ++col)
            if (L.Q(a) >= 0 && L.Q(b) >= 0) c.AddHess(L.Q(a) + r, L.Q(b) + col);
  }
  int jac_nnz = 0;
  ForEachJacobianEntry(c, nullptr, [&](int, int, double) { ++jac_nnz; });

  const int nv = L.NumVars(), nc = L.NumCons();
  std::vector<Number> x_l(nv, -2e19), x_u(nv, 2e19), g_l(nc, -2e19), g_u(nc, 0.0);
  for (int seg = 1; seg <= L.n; ++seg) x_l[L.S(seg)] = 1e-8;  // (24), strictly positive
  IpoptProblem problem = CreateIpoptProblem(nv, x_l.data(), x_u.data(), nc, g_l.data(), g_u.data(),
                                            jac_nnz, static_cast<Index>(c.hess.size()), 0, EvalF,
                                            EvalG, EvalGradF, EvalJacG, EvalH);
  AddIpoptNumOption(problem, const_cast<char*>("tol"), 1e-11);
  AddIpoptNumOption(problem, const_cast<char*>("acceptable_tol"), 1e-10);
  AddIpoptIntOption(problem, const_cast<char*>("max_iter"), 3000);
  AddIpoptIntOption(problem, const_cast<char*>("print_level"), 0);
  AddIpoptStrOption(problem, const_cast<char*>("sb"), const_cast<char*>("yes"));

  // Start: the given trajectory, tight slacks.
  std::vector<Number> x(nv);
  for (int node = 1; node < L.n; ++node)
    x[L.Q(node)] = start(node, 0), x[L.Q(node) + 1] = start(node, 1);
  for (int seg = 1; seg <= L.n; ++seg) {
    const Eigen::Vector2d dq = (start.row(seg) - start.row(seg - 1)).transpose();
    x[L.S(seg)] =
        InducedSlack(sur.segments[seg - 1].s_k, sur.LinearizedSpeedSquare(seg - 1, dq)) * 1.001;
  }
  for (size_t k = 0; k < L.active.size(); ++k) {
    const Eigen::Vector2d q = start.row(L.active[k]).transpose();
    x[L.G(static_cast<int>(k))] = c.h2 + q.squaredNorm() + 1.0;
    const SlotSurrogate& sl = sur.slots[L.active[k] - 1];
    x[L.M(static_cast<int>(k))] =
        c.h2 + sl.eve_weight * (q - c.eve).squaredNorm() + sl.eve_offset_m2 + 1.0;
  }
  Number objective = 0.0;
  const ApplicationReturnStatus status =
      IpoptSolve(problem, x.data(), nullptr, &objective, nullptr, nullptr, nullptr, &c);
  FreeIpoptProblem(problem);
  if (status != Solve_Succeeded && status != Solved_To_Acceptable_Level) {
    throw std::runtime_error("Ipopt failed with status " + std::to_string(status));
  }
  *solution = start;
  for (int node = 1; node < L.n; ++node)
    (*solution)(node, 0) = x[L.Q(node)], (*solution)(node, 1) = x[L.Q(node) + 1];
  return objective;
}

}  // namespace uavsec::testing
