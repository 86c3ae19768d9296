// The time loop on the paper's benchmark (Pudasaini & Kroener 2008, sec. III): exact mass balance,
// the silo gate closing at the released volume, snapshot times, the front's arrival at the wall,
// a hydrograph's delivered volume, and an open downstream end.
#include "chute/driver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "support.hpp"

using namespace chute;
using chute_test::rel;

namespace {

Scenario paper_case() {
  Scenario s;  // defaults: 2 m at 50 deg, h_s = 6 cm, u_s = 0.37 m/s, 15 l, 10 cm wide, wall downstream
  s.numerics.cells = 400;
  s.output.t_end = 8.0;
  return s;
}

/// volume + outflow == released at every series row, relative to what was released.
void expect_mass_balance(const Series& r, const char* what) {
  ASSERT_GT(r.size(), 2u);
  double worst = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double err = std::abs(r.volume[k] + r.outflow[k] - r.released[k]);
    EXPECT_LE(err, 1e-12 * r.released[k]) << what << " t = " << r.time[k];
    if (r.released[k] > 0.0) worst = std::max(worst, err / r.released[k]);
  }
  std::printf("[ %s ] worst relative mass imbalance over %zu rows: %.2e\n", what, r.size(), worst);
}

/// First series time at which the front (cells deeper than front_depth) reaches x = length.
double arrival(const Series& r, double length) {
  for (std::size_t k = 0; k < r.size(); ++k)
    if (r.front[k] >= length * (1.0 - 1e-12)) return r.time[k];
  return -1.0;
}

}  // namespace

TEST(PaperCase, MassBalanceGateSnapshotsAndFront) {
  Scenario s = paper_case();
  s.inflow.model = InflowModel::flux;  // the exact-volume gate: released = h_s u_s t
  std::vector<double> requested = {0.0, 0.5};
  for (double t : paper_panel_times(s.output.t_end)) requested.push_back(t);
  s.output.times = requested;
  const Result r = simulate(s);
  ASSERT_TRUE(r.complete) << r.message;
  const Series& series = r.series;

  // snapshots exactly at the requested times, then t_end
  std::vector<double> expected = requested;
  expected.push_back(s.output.t_end);
  EXPECT_EQ(r.time, expected);
  EXPECT_EQ(r.h.rows(), static_cast<Eigen::Index>(expected.size()));
  EXPECT_EQ(series.time.front(), 0.0);
  EXPECT_EQ(series.time.back(), s.output.t_end);

  expect_mass_balance(series, "paper case");
  for (double o : series.outflow) EXPECT_EQ(o, 0.0);  // wall downstream, gate upstream

  // The gate delivers q = h_s u_s per unit width until 15 l have entered:
  //   t_close = 0.015 m^3 / (0.06 m * 0.37 m/s * 0.10 m) = 6.7568 s.
  const double width = s.channel.width, q = s.inflow.depth * s.inflow.velocity, volume = 0.015;
  const double t_close = volume / (q * width);
  EXPECT_NEAR(t_close, 6.757, 5e-4);
  EXPECT_LT(rel(series.released.back(), volume), 1e-12);
  std::size_t closed = series.size();
  for (std::size_t k = 0; k < series.size(); ++k) {
    EXPECT_LT(rel(series.released[k], std::min(q * width * series.time[k], volume)), 1e-12) << "t = " << series.time[k];
    if (closed == series.size() && series.released[k] >= volume * (1.0 - 1e-12)) closed = k;
  }
  ASSERT_LT(closed, series.size());
  ASSERT_GT(closed, 0u);
  EXPECT_GE(series.time[closed], t_close);      // not closed early ...
  EXPECT_LT(series.time[closed - 1], t_close);  // ... nor late (rows every 5 ms)
  for (std::size_t k = closed; k < series.size(); ++k) EXPECT_EQ(series.released[k], series.released[closed]);

  // Depth never negative.
  EXPECT_GE(r.h.minCoeff(), 0.0);

  // Front arrival at the wall (2 m). A point mass leaving the gate at u_s with the net acceleration
  // a = g (sin zeta - cos zeta tan delta) = 4.968 m/s^2 arrives at 0.826 s (ballistic). Eq. (1) has a
  // pressure term as well: the front spreading onto the dry bed is a Ritter front, faster by 2c than
  // the flow behind it. With the gate state and K_act (c_s = sqrt(K_act g cos(zeta) h_s) = 0.489 m/s),
  //   2 m = (u_s + 2 c_s) t + a t^2 / 2   gives t = 0.666 s.
  // Measured (front_depth 1e-4): 0.639 / 0.663 / 0.682 / 0.689 s on 200 / 400 / 800 / 1600 cells.
  const SavageHutter p = physics_of(s);
  const double a = p.g_along - p.friction, c_s = std::sqrt(p.k_active * p.g_normal * s.inflow.depth);
  const double b = s.inflow.velocity + 2.0 * c_s;
  const double t_hydraulic = (-b + std::sqrt(b * b + 2.0 * a * s.channel.length)) / a;
  const double t_ballistic =
      (-s.inflow.velocity + std::sqrt(s.inflow.velocity * s.inflow.velocity + 2.0 * a * s.channel.length)) / a;
  const double t_front = arrival(series, s.channel.length);
  std::printf("[ paper case ] front at the wall at %.4f s (hydraulic estimate %.4f s, ballistic %.4f s); %lld steps\n",
              t_front, t_hydraulic, t_ballistic, r.steps);
  EXPECT_NEAR(t_ballistic, 0.826, 1e-3);
  EXPECT_NEAR(t_hydraulic, 0.666, 1e-3);
  EXPECT_GT(t_front, 0.60);
  EXPECT_LT(t_front, 0.75);
}

// Without the pressure term (K -> 0) the front is the point mass of the ballistic estimate.
TEST(PaperCase, FrontWithoutPressureArrivesBallistically) {
  Scenario s = paper_case();
  s.physics.earth_pressure = EarthPressure::fixed;
  s.physics.fixed_k = 1e-4;
  s.output.t_end = 1.1;
  s.output.series_interval = 0.001;
  const Result r = simulate(s);
  ASSERT_TRUE(r.complete) << r.message;
  const double t_front = arrival(r.series, s.channel.length);
  std::printf("[ K -> 0 ] front at the wall at %.4f s (ballistic 0.826 s)\n", t_front);
  EXPECT_GT(t_front, 0.80);
  EXPECT_LT(t_front, 1.05);
}

// A two-row hydrograph: depth and velocity interpolated linearly in time, so q = h u is quadratic;
// held at the last row afterwards. The released volume must be the integral of q until it reaches
// the silo's volume (8 l here: the gate closes after the table, at about 5.0 s).
TEST(Hydrograph, DeliversTheIntegralOfTheInterpolatedDischarge) {
  Scenario s = paper_case();
  s.numerics.cells = 100;
  s.inflow.model = InflowModel::flux;  // the flux gate delivers the hydrograph's q(t) exactly
  s.inflow.hydrograph = {{0.0, 0.06, 0.37}, {3.0, 0.02, 0.6}};
  s.inflow.volume = 8.0;  // litres
  s.output.t_end = 6.0;
  const double width = s.channel.width, capacity = s.inflow.volume * 1e-3 / width;  // m^2
  Simulation sim(s);
  std::vector<double> step_end = {0.0};
  const Result r = simulate(sim, [&](double t, long long) {
    step_end.push_back(t);
    return true;
  });
  ASSERT_TRUE(r.complete) << r.message;

  const auto& tab = s.inflow.hydrograph;
  auto q = [&](double t) {  // m^2/s, the linear interpolation of depth and velocity, multiplied
    if (t >= tab.back().time) return tab.back().depth * tab.back().velocity;
    const double f = t / tab.back().time;
    return (tab[0].depth + f * (tab[1].depth - tab[0].depth)) *
           (tab[0].velocity + f * (tab[1].velocity - tab[0].velocity));
  };
  // Reference: composite trapezoid of q on a fine grid (its own error T^3 |q''| / (12 N^2) < 1e-13 m^2).
  auto delivered = [&](double t) {
    const int n = 20000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += 0.5 * (q(t * i / n) + q(t * (i + 1) / n)) * (t / n);
    return sum;
  };
  double lo = 0.0, hi = s.output.t_end;  // closing time: delivered(t) = capacity, by bisection
  for (int i = 0; i < 60; ++i) (delivered(0.5 * (lo + hi)) < capacity ? lo : hi) = 0.5 * (lo + hi);
  const double t_close = 0.5 * (lo + hi);
  ASSERT_GT(t_close, 3.0);
  ASSERT_LT(t_close, s.output.t_end);

  // The gate samples q at the midpoint of each step, so it delivers the midpoint sum of the actual
  // steps exactly (to round-off), which differs from the integral by sum dt^3 q''/24 = O(dt^2)
  // (plus O(dt^2 |q'|) for the step across the kink at t = 3 s). With dt ~ 2-4 ms on 100 cells and
  // q'' = 2 h' u' = -2.0e-3 m^2/s^3 that is ~1e-10 m^2 against ~1e-3..0.08 m^2 released: at most
  // 1e-7 relative (measured 6e-8, at the first rows); asserted to 1e-6.
  double worst_integral = 0.0, worst_midpoint = 0.0, midpoint = 0.0;
  std::size_t step = 0;
  for (std::size_t k = 0; k < r.series.size(); ++k) {
    const double t = r.series.time[k];
    for (; step + 1 < step_end.size() && step_end[step + 1] <= t; ++step)
      midpoint += q(0.5 * (step_end[step] + step_end[step + 1])) * (step_end[step + 1] - step_end[step]);
    const double got = r.series.released[k];
    const double by_midpoint = std::min(midpoint, capacity) * width, exact = std::min(delivered(t), capacity) * width;
    EXPECT_LE(std::abs(got - by_midpoint), 1e-12 * by_midpoint) << "t = " << t;
    if (k % 10 == 0 || t > t_close - 0.05) {  // the fine trapezoid is costly: every 10th row, and the close
      EXPECT_LE(std::abs(got - exact), 1e-6 * exact) << "t = " << t;
      if (exact > 0.0) worst_integral = std::max(worst_integral, std::abs(got - exact) / exact);
    }
    if (by_midpoint > 0.0) worst_midpoint = std::max(worst_midpoint, std::abs(got - by_midpoint) / by_midpoint);
  }
  std::printf("[ hydrograph ] gate closes at %.4f s; released vs integral of q: %.2e rel, vs midpoint sum: %.2e rel\n",
              t_close, worst_integral, worst_midpoint);
  EXPECT_LT(rel(r.series.released.back(), s.inflow.volume * 1e-3), 1e-12);
  // released grows until the close and is constant after it
  for (std::size_t k = 1; k < r.series.size(); ++k) {
    if (r.series.time[k - 1] > t_close + 1e-6) {
      EXPECT_EQ(r.series.released[k], r.series.released[k - 1]) << "t = " << r.series.time[k];
    } else if (r.series.time[k] < t_close - 1e-6) {
      EXPECT_GT(r.series.released[k], r.series.released[k - 1]) << "t = " << r.series.time[k];
    }
  }
  expect_mass_balance(r.series, "hydrograph");
}

// An open downstream end: material leaves the channel, and it is all accounted for.
TEST(PaperCase, OutflowDownstreamClosesTheMassBalance) {
  Scenario s = paper_case();
  s.boundary.downstream = BoundaryKind::outflow;
  const Result r = simulate(s);
  ASSERT_TRUE(r.complete) << r.message;
  expect_mass_balance(r.series, "outflow end");
  EXPECT_GT(r.series.outflow.back(), 0.0);
  EXPECT_GT(r.series.outflow.back(), 0.9 * 0.015);  // on 50 deg nearly everything leaves by t = 8 s
  for (std::size_t k = 1; k < r.series.size(); ++k)
    EXPECT_GE(r.series.outflow[k], r.series.outflow[k - 1]) << "t = " << r.series.time[k];  // nothing flows back in
  EXPECT_LT(rel(r.series.released.back(), 0.015), 1e-12);
  EXPECT_GE(r.h.minCoeff(), 0.0);
}

// The deposit comes to rest (minmod, 500 cells): from 10 s on every cell deeper than 10 um has
// |u| < 1 mm/s and the cells at the wall are exactly at rest. Before the wall's ghosts continued the
// balanced profile and the projection stopped moving mass against the flow, three cells at the wall
// kept 4e-4 m/s and a film at the toe slid at up to 0.36 m/s in cells deeper than 0.1 mm, for ever;
// before films sliding into the resting toe delivered their own upwind flux, one 31 um cell at the
// toe kept 0.03 m/s with a frozen depth (docs/verification.md, "Deposits coming to rest").
TEST(PaperCase, DepositComesToRest) {
  Scenario s = paper_case();
  s.numerics.cells = 500;
  s.output.t_end = 12.0, s.output.times = {10.0, 11.0, 12.0};
  const Result r = simulate(s);
  ASSERT_TRUE(r.complete) << r.message;
  const Eigen::Index n = r.h.cols();
  for (Eigen::Index k = 0; k < r.h.rows(); ++k) {
    double fastest = 0.0, film = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (r.h(k, j) > 1e-4) fastest = std::max(fastest, std::abs(r.u(k, j)));
      if (r.h(k, j) > 1e-5) film = std::max(film, std::abs(r.u(k, j)));
    }
    std::printf("[ deposit ] t = %.0f s: max|u| over cells deeper than 0.1 mm %.1e m/s, than 10 um %.1e m/s\n",
                r.time[k], fastest, film);
    EXPECT_LT(film, 1e-3) << "t = " << r.time[k];
    for (Eigen::Index j = n - 3; j < n; ++j) EXPECT_EQ(r.u(k, j), 0.0) << "t = " << r.time[k] << " cell " << j;
  }
  expect_mass_balance(r.series, "deposit at rest");
}
