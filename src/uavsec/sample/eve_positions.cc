#include "uavsec/sample/eve_positions.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <variant>

#include "uavsec/model/rates.h"
#include "uavsec/parallel.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {
namespace {

// Positions per parallel task: one copy of the scenario serves them all.
constexpr size_t kPositionsPerTask = 256;

}  // namespace

ExactEveEe::ExactEveEe(const Scenario& s, const Design& d, const Truth& truth,
                       std::vector<double> rate_u, double bits_per_rate, double energy_j)
    : s_(s),
      d_(d),
      truth_(truth),
      rate_u_(std::move(rate_u)),
      bits_per_rate_(bits_per_rate),
      energy_j_(energy_j) {}

std::vector<double> ExactEveEe::EveRates(const Eigen::Vector2d& eve_m) const {
  const Scenario world = TrueScenario(s_, truth_, eve_m);
  std::vector<double> rates(rate_u_.size());
  for (size_t i = 0; i < rates.size(); ++i) {
    const auto n = static_cast<Eigen::Index>(i);
    rates[i] = EveRateExact(
        truth_, MakeSlotLink(world, d_.q_m.row(n + 1).transpose(), d_.p_s_w[n], d_.p_u_w[n]));
  }
  return rates;
}

double ExactEveEe::AtIn(Scenario* world, const Eigen::Vector2d& eve_m) const {
  world->eve_m = eve_m;
  double sum = 0.0;
  for (size_t i = 0; i < rate_u_.size(); ++i) {
    const auto n = static_cast<Eigen::Index>(i);
    const SlotLink l =
        MakeSlotLink(*world, d_.q_m.row(n + 1).transpose(), d_.p_s_w[n], d_.p_u_w[n]);
    sum += std::max(0.0, rate_u_[i] - EveRateExact(truth_, l));
  }
  return bits_per_rate_ * sum / energy_j_;
}

double ExactEveEe::At(const Eigen::Vector2d& eve_m) const {
  Scenario world = TrueScenario(s_, truth_, eve_m);
  return AtIn(&world, eve_m);
}

bool ExactEveEe::ClosedForm() const {
  return std::holds_alternative<fading::Rayleigh>(truth_.source_eve) &&
         std::holds_alternative<fading::LineOfSight>(truth_.uav_eve);
}

std::vector<double> ExactEveEe::At(std::span<const Eigen::Vector2d> positions, int threads) const {
  std::vector<double> ee(positions.size());
  const size_t tasks = (positions.size() + kPositionsPerTask - 1) / kPositionsPerTask;
  ParallelFor(tasks, threads, [&](size_t t) {
    Scenario world = TrueScenario(s_, truth_, s_.eve_m);
    const size_t end = std::min(positions.size(), (t + 1) * kPositionsPerTask);
    for (size_t p = t * kPositionsPerTask; p < end; ++p) ee[p] = AtIn(&world, positions[p]);
  });
  return ee;
}

namespace {

// The polar grid of FindWorstEvePosition: the centre, then ring by ring.
std::vector<Eigen::Vector2d> SearchGrid(const WorstSearchDensity& density,
                                        const Eigen::Vector2d& center_m, double radius_m) {
  std::vector<Eigen::Vector2d> grid = {center_m};
  for (int k = 1; k <= density.rings; ++k) {
    const double r = radius_m * k / density.rings;
    for (int a = 0; a < density.angles; ++a) {
      const double angle = 2.0 * std::numbers::pi * a / density.angles;
      grid.push_back(center_m + r * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
  }
  return grid;
}

// Compass search from `start` (EE `start_ee`) within the disc.
WorstEvePosition Refine(const WorstSearchDensity& density, const ExactEveEe& ee,
                        const Eigen::Vector2d& center_m, double radius_m,
                        const Eigen::Vector2d& start, double start_ee) {
  const auto in_disc = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
    const double r = (p - center_m).norm();
    return r <= radius_m ? p : Eigen::Vector2d(center_m + (p - center_m) * (radius_m / r));
  };
  WorstEvePosition best{.at_m = start, .ee_bits_per_j = start_ee, .positions_evaluated = 0};
  const Eigen::Vector2d steps[] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (double h = radius_m / density.rings;
       h >= density.min_step_rel * radius_m && best.positions_evaluated < density.max_refine;) {
    bool moved = false;
    for (const Eigen::Vector2d& step : steps) {
      const Eigen::Vector2d p = in_disc(best.at_m + h * step);
      const double value = ee.At(p);
      ++best.positions_evaluated;
      if (value < best.ee_bits_per_j) {
        best.at_m = p, best.ee_bits_per_j = value, moved = true;
        break;
      }
    }
    if (!moved) h /= 2.0;
  }
  return best;
}

}  // namespace

WorstEvePosition FindWorstEvePosition(const ExactEveEe& ee, const Eigen::Vector2d& center_m,
                                      double radius_m, std::span<const Eigen::Vector2d> drawn,
                                      std::span<const double> drawn_ee, int threads) {
  const WorstSearchDensity& density = ee.ClosedForm() ? kClosedFormSearch : kQuadratureSearch;
  const std::vector<Eigen::Vector2d> grid = SearchGrid(density, center_m, radius_m);
  const std::vector<double> grid_ee = ee.At(grid, threads);
  std::vector<size_t> order(grid.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return grid_ee[a] < grid_ee[b]; });
  std::vector<std::pair<Eigen::Vector2d, double>> starts;
  for (size_t k = 0; k < std::min<size_t>(density.starts, order.size()); ++k) {
    starts.emplace_back(grid[order[k]], grid_ee[order[k]]);
  }
  if (!drawn.empty()) {
    const size_t lowest =
        static_cast<size_t>(std::min_element(drawn_ee.begin(), drawn_ee.end()) - drawn_ee.begin());
    starts.emplace_back(drawn[lowest], drawn_ee[lowest]);
  }
  std::vector<WorstEvePosition> refined(starts.size());
  ParallelFor(starts.size(), threads, [&](size_t k) {
    refined[k] = Refine(density, ee, center_m, radius_m, starts[k].first, starts[k].second);
  });
  WorstEvePosition worst = refined.front();
  int evaluated = static_cast<int>(grid.size());
  for (const WorstEvePosition& r : refined) {
    evaluated += r.positions_evaluated;
    if (r.ee_bits_per_j < worst.ee_bits_per_j) worst = r;
  }
  worst.positions_evaluated = evaluated;
  return worst;
}

double EveAuditMaxAbsZ(std::span<const MeanError> drawn, std::span<const double> exact,
                       std::span<const double> p_s_w, double tolerance) {
  double max_abs_z = 0.0;
  for (size_t i = 0; i < exact.size(); ++i) {
    if (!(p_s_w[i] > 0.0)) continue;  // E's rate is 0, drawn or not
    const double rounding = tolerance * std::max(std::abs(exact[i]), std::abs(drawn[i].mean));
    const double z = AuditZ(drawn[i].mean - exact[i], drawn[i].stderr_, exact[i], rounding);
    max_abs_z = std::max(max_abs_z, std::abs(z));
  }
  return max_abs_z;
}

}  // namespace uavsec
