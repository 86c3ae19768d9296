// Observed order of the NOC scheme on smooth solutions, for every limiter: a hump in the
// shallow-water limit (K = 1, zeta = 0, no friction) before its waves steepen, by self-convergence
// (each grid against the next finer one restricted to it); against EXACT solutions, a simple wave on
// an inclined bed with Coulomb friction (exact::SimpleWave) and the parabolic cap with its dry edges
// (exact::ParabolicCap). Measured orders: docs/verification.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "chute/chute.hpp"
#include "chute/exact.hpp"
#include "support.hpp"

namespace {

/// Depth at t = 0.03 s of h0 = 1 + 0.2 exp(-((x - 0.5)/0.1)^2) m on [0, 1] m, at rest, n cells.
Eigen::ArrayXd hump(int n, const std::string& limiter) {
  chute::Scenario s;
  s.channel.length = 1.0;
  s.channel.slope = 0.0;
  s.physics.earth_pressure = chute::EarthPressure::hydrostatic;
  s.physics.friction = chute::Friction::none;
  s.boundary.upstream = chute::BoundaryKind::wall;
  s.boundary.downstream = chute::BoundaryKind::wall;
  s.numerics.cells = n;
  s.numerics.limiter = limiter;
  s.output.t_end = 0.03;  // waves travel 0.09 m: far from the walls, and no shock has formed
  s.output.times = {0.03};
  Eigen::ArrayXd h(n), u = Eigen::ArrayXd::Zero(n);
  const double dx = 1.0 / n;
  for (int j = 0; j < n; ++j)  // exact cell averages
    h[j] =
        1.0 + 0.2 * 0.05 * std::sqrt(M_PI) * (std::erf((j + 1) * dx / 0.1 - 5.0) - std::erf(j * dx / 0.1 - 5.0)) / dx;
  chute::Simulation sim(s, chute::initial_state(s, h, u));
  const chute::Result r = chute::simulate(sim, [](double, long long) { return true; });
  return r.h.row(r.h.rows() - 1).transpose();
}

Eigen::ArrayXd coarsen(const Eigen::ArrayXd& fine) {
  return 0.5 * (Eigen::Map<const Eigen::ArrayXd, 0, Eigen::InnerStride<2>>(fine.data(), fine.size() / 2) +
                Eigen::Map<const Eigen::ArrayXd, 0, Eigen::InnerStride<2>>(fine.data() + 1, fine.size() / 2));
}

class SmoothConvergence : public ::testing::TestWithParam<std::string> {};

TEST_P(SmoothConvergence, SecondOrder) {
  std::vector<Eigen::ArrayXd> h;
  for (int n : {100, 200, 400, 800, 1600}) h.push_back(hump(n, GetParam()));
  std::vector<double> difference, order;  // L1 (mean) difference of grid k and grid k+1 coarsened
  for (std::size_t k = 0; k + 1 < h.size(); ++k) difference.push_back((h[k] - coarsen(h[k + 1])).abs().mean());
  for (std::size_t k = 0; k + 1 < difference.size(); ++k) order.push_back(std::log2(difference[k] / difference[k + 1]));
  std::printf("[ smooth %-8s] observed L1 orders %.2f %.2f %.2f\n", GetParam().c_str(), order[0], order[1], order[2]);
  for (std::size_t k = 0; k + 1 < difference.size(); ++k) EXPECT_LT(difference[k + 1], difference[k]);
  EXPECT_GT(order[1], 1.8);
  EXPECT_GT(order[2], 1.8);
}

INSTANTIATE_TEST_SUITE_P(Limiters, SmoothConvergence, ::testing::ValuesIn(chute_test::all_limiter_names()),
                         [](const auto& info) { return info.param; });

}  // namespace

namespace {

constexpr double g = 9.81;

/// Errors of one run against an exact solution's cell averages at t_end: L1 and L-infinity of h,
/// L1 of h u; the interior versions over the cells inside a window [lo, hi].
struct Errors {
  double l1_h = 0.0, linf_h = 0.0, l1_m = 0.0, l1_h_window = 0.0;
};

/// Runs scenario s (its t_end, cells, limiter) from the exact cell averages at t = 0 and measures.
template <class Exact>
Errors run_against(chute::Scenario s, const Exact& exact, double window_lo, double window_hi) {
  const int n = s.numerics.cells;
  const double dx = s.channel.length / n, t = s.output.t_end;
  s.output.times = {t};
  Eigen::ArrayXd h(n), u(n);
  for (int j = 0; j < n; ++j) {
    h[j] = exact.cell_average_h(j * dx, (j + 1) * dx, 0.0);
    u[j] = h[j] > 0.0 ? exact.cell_average_m(j * dx, (j + 1) * dx, 0.0) / h[j] : 0.0;
  }
  chute::Simulation sim(s, chute::initial_state(s, h, u));
  const chute::Result r = chute::simulate(sim, [](double, long long) { return true; });
  EXPECT_TRUE(r.complete) << r.message;
  Errors e;
  for (int j = 0; j < n; ++j) {
    const double a = j * dx, b = a + dx, hj = r.h(r.h.rows() - 1, j), uj = r.u(r.u.rows() - 1, j);
    const double d = std::abs(hj - exact.cell_average_h(a, b, t));
    e.l1_h += d * dx, e.linf_h = std::max(e.linf_h, d);
    e.l1_m += std::abs(hj * uj - exact.cell_average_m(a, b, t)) * dx;
    if (a >= window_lo && b <= window_hi) e.l1_h_window += d * dx;
  }
  return e;
}

std::vector<double> orders(const std::vector<double>& e) {
  std::vector<double> p;
  for (std::size_t k = 0; k + 1 < e.size(); ++k) p.push_back(std::log2(e[k] / e[k + 1]));
  return p;
}

void print(const char* what, const std::string& limiter, const std::vector<double>& e) {
  std::printf("[ %-14s %-8s] %.3e", what, limiter.c_str(), e[0]);
  for (std::size_t k = 1; k < e.size(); ++k) std::printf(" %.3e", e[k]);
  std::printf("   orders");
  for (double p : orders(e)) std::printf(" %.2f", p);
  std::printf("\n");
}

constexpr double zeta = 30.0, delta = 22.0;  // deg: zeta > delta, so the whole layer keeps moving downslope
const double k_fixed = chute::savage_hutter_k(chute::radians(33.0), chute::radians(delta)).active;  // 0.631

/// 30 deg bed, Coulomb friction (22 deg), one fixed K = K_act(33, 22): the setting of both exact solutions.
chute::Scenario inclined(double length, int cells, const std::string& limiter, double t_end) {
  chute::Scenario s;
  s.channel.length = length, s.channel.slope = zeta;
  s.material.internal_friction = 33.0, s.material.bed_friction = delta;
  s.physics.earth_pressure = chute::EarthPressure::fixed, s.physics.fixed_k = k_fixed;
  s.physics.friction = chute::Friction::coulomb;
  s.boundary.upstream = chute::BoundaryKind::outflow, s.boundary.downstream = chute::BoundaryKind::outflow;
  s.inflow.volume = 0.0;
  s.numerics.cells = cells, s.numerics.limiter = limiter;
  s.output.t_end = t_end;
  return s;
}

double beta_inclined() { return k_fixed * g * std::cos(chute::radians(zeta)); }
double accel_inclined() {
  return g * std::sin(chute::radians(zeta)) - g * std::cos(chute::radians(zeta)) * std::tan(chute::radians(delta));
}

class ExactConvergence : public ::testing::TestWithParam<std::string> {};

// A hump of depth (10 % in c) on a 10 cm layer running down the 30 deg bed, to half its breaking
// time (0.13 s): smooth, wet, its crest an extremum that moves through the grid. 100 ... 3200 cells.
TEST_P(ExactConvergence, SimpleWaveOnAnInclinedBedWithFriction) {
  const std::string limiter = GetParam();
  const chute::exact::SimpleWave wave{0.1, 0.1, 0.05, 0.3, beta_inclined(), accel_inclined()};
  const double t = 0.5 * wave.breaking_time();
  std::vector<double> l1, linf, l1m;
  for (int n : {100, 200, 400, 800, 1600, 3200}) {
    const Errors e = run_against(inclined(1.0, n, limiter, t), wave, 0.0, 1.0);
    l1.push_back(e.l1_h), linf.push_back(e.linf_h), l1m.push_back(e.l1_m);
  }
  print("wave L1(h)", limiter, l1);
  print("wave Linf(h)", limiter, linf);
  print("wave L1(hu)", limiter, l1m);
  const auto p = orders(l1), q = orders(linf), pm = orders(l1m);
  const std::size_t last = p.size() - 1;
  for (std::size_t k = 0; k <= last; ++k) EXPECT_GT(p[k], 0.0) << limiter << " refinement " << k;
  if (limiter == "woodward" || limiter == "vanleer") {
    // the bound, on every refinement from 200 cells on (measured 1.93-2.29)
    for (std::size_t k = 1; k <= last; ++k) {
      EXPECT_GT(p[k], 1.8) << limiter << " L1(h), refinement " << k;
      EXPECT_GT(pm[k], 1.8) << limiter << " L1(hu), refinement " << k;
    }
  } else {
    // minmod's L1 order climbs towards 2 (1.62 ... 1.8x); superbee's is erratic on coarse grids
    // (1.29 on 200 -> 400: it squares the crest off) and about 2 once the crest spans enough cells
    for (std::size_t k = 1; k <= last; ++k)
      EXPECT_GT(p[k], limiter == "minmod" ? 1.7 : 1.2) << limiter << " refinement " << k;
    EXPECT_GT(p[last], 1.8) << limiter;
    EXPECT_GT(pm[last], 1.8) << limiter;
  }
  // every TVD limiter clips the moving crest: L-infinity between first and second order (measured
  // 1.2-1.6; superbee once 0.46, on 200 -> 400 cells)
  for (std::size_t k = 1; k <= last; ++k) {
    if (limiter != "superbee") {
      EXPECT_GT(q[k], 1.1) << limiter << " Linf, refinement " << k;
    }
    EXPECT_LT(q[k], 1.9) << limiter << " Linf, refinement " << k;
  }
  EXPECT_GT(std::log2(linf.front() / linf.back()) / last, 1.1) << limiter << ": mean Linf order";
}

// The parabolic cap (5 cm deep, 0.5 m long, launched at 1.5 m/s) sliding down the 30 deg bed and
// spreading to 1.5 times its length (t = 0.37 s). The depth has kinks at the two dry edges, which
// move through the grid: there the scheme is first order, and the error they make reaches the
// interior; the L1 order over the support is about 1 (measured 1.0-1.6 on 100-800 cells).
TEST_P(ExactConvergence, ParabolicCapWithDryEdges) {
  const std::string limiter = GetParam();
  const chute::exact::ParabolicCap cap{0.05, 0.25, 0.4, 1.5, beta_inclined(), accel_inclined()};
  const double theta = std::acosh(std::sqrt(1.5)),
               t = cap.L0 / (2 * cap.c0()) * (theta + std::sinh(theta) * std::cosh(theta));
  ASSERT_NEAR(cap.half_length(t), 1.5 * cap.L0, 1e-12);
  ASSERT_GT(cap.min_velocity(t), 1.0);  // every particle moves downslope: the solution holds
  const double lo = cap.centre(t) - 0.75 * cap.half_length(t), hi = cap.centre(t) + 0.75 * cap.half_length(t);
  std::vector<double> l1, l1w;
  for (int n : {100, 200, 400, 800}) {
    const Errors e = run_against(inclined(1.6, n, limiter, t), cap, lo, hi);
    l1.push_back(e.l1_h), l1w.push_back(e.l1_h_window);
  }
  print("cap L1(h)", limiter, l1);
  print("cap L1 |X|<.75L", limiter, l1w);
  for (std::size_t k = 0; k + 1 < l1.size(); ++k) EXPECT_LT(l1[k + 1], l1[k]) << limiter;
  EXPECT_GT(std::log2(l1[0] / l1[3]) / 3.0, 1.0) << limiter << ": mean L1 order on 100-800 cells";
}

// The same cap at rest on a flat frictionless bed: it spreads symmetrically, its crest stays on one
// cell boundary and its dry edges recede from the centre. In the interior the scheme reaches its
// second order once the grid resolves the cap (800 -> 1600 cells).
TEST_P(ExactConvergence, ParabolicCapSpreadingInPlace) {
  const std::string limiter = GetParam();
  const chute::exact::ParabolicCap cap{0.05, 0.25, 0.8, 0.0, k_fixed * g, 0.0};
  const double theta = std::acosh(std::sqrt(1.5)),
               t = cap.L0 / (2 * cap.c0()) * (theta + std::sinh(theta) * std::cosh(theta));
  const double lo = cap.centre(t) - 0.75 * cap.half_length(t), hi = cap.centre(t) + 0.75 * cap.half_length(t);
  std::vector<double> l1, l1w;
  for (int n : {100, 200, 400, 800, 1600}) {
    chute::Scenario s = inclined(1.6, n, limiter, t);
    s.channel.slope = 0.0, s.physics.friction = chute::Friction::none;
    const Errors e = run_against(s, cap, lo, hi);
    l1.push_back(e.l1_h), l1w.push_back(e.l1_h_window);
  }
  print("cap0 L1(h)", limiter, l1);
  print("cap0 |X|<.75L", limiter, l1w);
  for (std::size_t k = 0; k + 1 < l1.size(); ++k) EXPECT_LT(l1[k + 1], l1[k]) << limiter;
  for (std::size_t k = 0; k + 1 < l1w.size(); ++k) EXPECT_LT(l1w[k + 1], l1w[k]) << limiter;
  // measured, 400 -> 800 -> 1600 cells: minmod 1.65, 1.86; woodward and vanleer 2.0-2.1; superbee
  // 2.02, 1.74 (the invariant-domain bound of the fronts trims its overshoots at the dry edges)
  EXPECT_GT(orders(l1w).back(), 1.7) << limiter << ": interior L1 order, 800 -> 1600 cells";
  EXPECT_GT(std::log2(l1w[2] / l1w[4]) / 2.0, 1.7) << limiter << ": mean interior L1 order, 400 -> 1600 cells";
}

INSTANTIATE_TEST_SUITE_P(Limiters, ExactConvergence, ::testing::ValuesIn(chute_test::all_limiter_names()),
                         [](const auto& info) { return info.param; });

}  // namespace
