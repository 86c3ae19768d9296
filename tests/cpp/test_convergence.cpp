// Observed order of the NOC scheme on a smooth solution: a hump in the shallow-water limit (K = 1,
// zeta = 0, no friction) before its waves steepen, by self-convergence (each grid against the next
// finer one restricted to it), for every limiter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "chute/chute.hpp"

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
    h[j] = 1.0 + 0.2 * 0.05 * std::sqrt(M_PI) * (std::erf((j + 1) * dx / 0.1 - 5.0) - std::erf(j * dx / 0.1 - 5.0)) / dx;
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

INSTANTIATE_TEST_SUITE_P(Limiters, SmoothConvergence, ::testing::Values("minmod", "woodward", "superbee", "vanleer"),
                         [](const auto& info) { return info.param; });

}  // namespace
