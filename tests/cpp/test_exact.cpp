// Tests of the exact solutions in chute/exact.hpp: each property is checked against an
// independent route (other parametrisation, brute-force quadrature, conservation laws).
#include "chute/exact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace chute::exact;

namespace {

constexpr double g = 9.81;

struct Case { double hl, hr, beta; };
const std::vector<Case> wet_cases = {{1.0, 0.5, g}, {1.0, 0.1, g}, {10.0, 1.0, g}, {2.0, 1e-3, 0.3 * g}, {1.0, 0.999, g}};

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

// Independent route to Stoker's middle depth: parametrise by the shock speed s. A shock
// running at s into still water h_r is a hydraulic jump with Froude number Fr = s/c_r, so
// h_m/h_r = (sqrt(1 + 8 Fr^2) - 1)/2 (Belanger) and u_m = s (1 - h_r/h_m) (mass). Bisection on
// s for u_m + 2 sqrt(beta h_m) = 2 sqrt(beta h_l) (Riemann invariant through the fan).
double stoker_hm_by_shock_speed(double hl, double hr, double beta) {
  const double cr = std::sqrt(beta * hr), cl = std::sqrt(beta * hl);
  auto residual = [&](double s, double& hm) {
    const double Fr = s / cr;
    hm = hr * 0.5 * (std::sqrt(1.0 + 8.0 * Fr * Fr) - 1.0);
    return s * (1.0 - hr / hm) + 2.0 * std::sqrt(beta * hm) - 2.0 * cl;
  };
  double lo = cr, hi = 10.0 * cl + cr, hm = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid, hm) < 0.0 ? lo : hi) = mid;
  }
  residual(0.5 * (lo + hi), hm);
  return hm;
}

// Brute-force cell average of h (or h u) by an n-point midpoint sum of DamBreak::at.
double midpoint_average(const DamBreak& d, double a, double b, double t, bool momentum, int n = 1000000) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const State s = d.at(a + (i + 0.5) * (b - a) / n, t);
    sum += momentum ? s.h * s.u : s.h;
  }
  return sum / n;
}

}  // namespace

TEST(DamBreak, StokerMiddleStateSatisfiesJumpAndFanRelations) {
  for (const Case& c : wet_cases) {
    const DamBreak d(c.hl, c.hr, c.beta);
    const double hm = d.middle_depth(), um = d.middle_velocity(), s = d.shock_speed();
    ASSERT_GT(hm, c.hr);
    ASSERT_LT(hm, c.hl);
    // Rankine-Hugoniot across the shock (right state at rest): mass and momentum.
    EXPECT_LT(rel(s * (hm - c.hr), hm * um), 1e-12);
    EXPECT_LT(rel(s * hm * um, hm * um * um + 0.5 * c.beta * (hm * hm - c.hr * c.hr)), 1e-12);
    // Riemann invariant u + 2c through the fan.
    EXPECT_LT(rel(um + 2.0 * std::sqrt(c.beta * hm), 2.0 * std::sqrt(c.beta * c.hl)), 1e-12);
    // Lax entropy condition for a 2-shock: u_m + c_m > s > u_r + c_r.
    EXPECT_GT(um + std::sqrt(c.beta * hm), s);
    EXPECT_GT(s, std::sqrt(c.beta * c.hr));
    EXPECT_DOUBLE_EQ(d.front_speed(), s);
  }
}

TEST(DamBreak, StokerMatchesIndependentRootSolveAndReferenceValues) {
  for (const Case& c : wet_cases)
    EXPECT_LT(rel(DamBreak(c.hl, c.hr, c.beta).middle_depth(), stoker_hm_by_shock_speed(c.hl, c.hr, c.beta)), 1e-12)
        << c.hl << " " << c.hr;
  // Reference values computed separately at 40 digits (mpmath findroot of (E2) = (E5)).
  // h_m/h_l depends only on h_r/h_l; note h_m = 0.72692 (not 0.7374) for h_r/h_l = 0.5.
  const DamBreak a(1.0, 0.5, g);
  EXPECT_NEAR(a.middle_depth(), 0.72692044618728641, 1e-14);
  EXPECT_NEAR(a.middle_velocity(), 0.92336390197707982, 1e-14);
  EXPECT_NEAR(a.shock_speed(), 2.9579181201875251, 1e-14);
  const DamBreak b(10.0, 1.0, g);
  EXPECT_NEAR(b.middle_depth(), 3.9617481679944290, 1e-13);
  EXPECT_NEAR(b.shock_speed(), 9.8192947753451754, 1e-13);
  const DamBreak tiny(1.0, 1e-10, g);
  EXPECT_LT(rel(tiny.middle_depth(), 2.8134296459174485e-5), 1e-13);
}

TEST(DamBreak, SolutionIsContinuousAcrossFanEdges) {
  for (const Case& c : wet_cases) {
    const DamBreak d(c.hl, c.hr, c.beta, 0.7);
    const double t = 0.8, eps = 1e-9;
    for (double speed : {d.fan_head_speed(), d.fan_tail_speed()}) {
      const double x = d.x0 + speed * t;
      const State l = d.at(x - eps, t), r = d.at(x + eps, t);
      EXPECT_NEAR(l.h, r.h, 1e-8);
      EXPECT_NEAR(l.u, r.u, 1e-8);
    }
    // The fan meets the constant states exactly: (h_l, 0) at its head and (h_m, u_m) at its tail.
    const State head = d.at(d.x0 + d.fan_head_speed() * t, t), tail = d.at(d.x0 + d.fan_tail_speed() * t, t);
    EXPECT_NEAR(head.h, c.hl, 1e-13 * c.hl);
    EXPECT_NEAR(head.u, 0.0, 1e-13);
    EXPECT_NEAR(tail.h, d.middle_depth(), 1e-13 * c.hl);
    EXPECT_NEAR(tail.u, d.middle_velocity(), 1e-13);
    // ... and the shock is a genuine jump.
    const double xs = d.x0 + d.shock_speed() * t;
    EXPECT_DOUBLE_EQ(d.at(xs - eps, t).h, d.middle_depth());
    EXPECT_DOUBLE_EQ(d.at(xs + eps, t).h, c.hr);
  }
}

TEST(DamBreak, RitterIsTheDryLimitOfStoker) {
  const double hl = 1.0, t = 0.5;
  const DamBreak ritter(hl, 0.0, g);
  const double cl = std::sqrt(g * hl);
  EXPECT_DOUBLE_EQ(ritter.front_speed(), 2.0 * cl);
  EXPECT_TRUE(std::isnan(ritter.shock_speed()));
  EXPECT_EQ(ritter.at(2.0 * cl * t + 1e-12, t).h, 0.0);
  EXPECT_NEAR(ritter.at(2.0 * cl * t - 1e-9, t).h, 0.0, 1e-12);
  // Ritter's parabola at a sample point: h = (2c_l - xi)^2/(9g), u = 2(c_l + xi)/3.
  EXPECT_NEAR(ritter.at(0.5 * cl * t, t).h, 1.5 * 1.5 * hl / 9.0, 1e-14);
  EXPECT_NEAR(ritter.at(0.5 * cl * t, t).u, cl, 1e-14);

  // Stoker with h_r = 1e-10: identical in the reservoir and the fan, and close everywhere.
  const DamBreak stoker(hl, 1e-10, g);
  for (double xi : {-2.0 * cl, -cl, -0.3 * cl, 0.0, 0.7 * cl, 1.5 * cl, 1.9 * cl}) {
    const State a = stoker.at(xi * t, t), b = ritter.at(xi * t, t);
    EXPECT_NEAR(a.h, b.h, 1e-12) << xi;
    EXPECT_NEAR(a.u, b.u, 1e-12) << xi;
  }
  // L1 distance of the cell-averaged depths on [-2, 4] shrinks monotonically as h_r -> 0.
  auto l1 = [&](double hr) {
    const DamBreak s(hl, hr, g);
    double e = 0.0;
    const int n = 6000;
    for (int i = 0; i < n; ++i) {
      const double a = -2.0 + 6.0 * i / n, b = -2.0 + 6.0 * (i + 1) / n;
      e += std::abs(s.cell_average_h(a, b, t) - ritter.cell_average_h(a, b, t)) * (b - a);
    }
    return e;
  };
  double prev = l1(1e-2);
  for (double hr : {1e-4, 1e-6, 1e-8, 1e-10}) {
    const double e = l1(hr);
    EXPECT_LT(e, prev) << hr;
    prev = e;
  }
  EXPECT_LT(prev, 1e-5);
}

TEST(DamBreak, CellAveragesMatchBruteForceQuadrature) {
  for (double hr : {0.5, 0.1, 0.0}) {
    const DamBreak d(1.0, hr, g, 0.25);
    const double t = 0.4;
    const double xa = d.x0 + d.fan_head_speed() * t, xb = d.x0 + d.fan_tail_speed() * t;
    const double xs = d.x0 + d.front_speed() * t;
    // Cells straddling each wave edge, one inside the fan, one spanning everything.
    const std::vector<std::pair<double, double>> cells = {
        {xa - 0.03, xa + 0.05}, {xb - 0.04, xb + 0.02}, {xs - 0.01, xs + 0.07},
        {0.5 * (xa + xb) - 0.1, 0.5 * (xa + xb) + 0.1}, {xa - 0.2, xs + 0.3}};
    for (auto [a, b] : cells) {
      EXPECT_NEAR(d.cell_average_h(a, b, t), midpoint_average(d, a, b, t, false), 1e-6) << hr << " " << a;
      EXPECT_NEAR(d.cell_average_m(a, b, t), midpoint_average(d, a, b, t, true), 1e-6) << hr << " " << a;
    }
    // Degenerate and tiny cells reduce to point values.
    const double xm = 0.5 * (xa + xb);
    EXPECT_EQ(d.cell_average_h(xm, xm, t), d.at(xm, t).h);
    EXPECT_NEAR(d.cell_average_h(xm - 1e-7, xm + 1e-7, t), d.at(xm, t).h, 1e-13);
  }
  // At t = 0 the average of a cell across the dam is the length-weighted mean.
  const DamBreak d(1.0, 0.5, g, 0.0);
  EXPECT_NEAR(d.cell_average_h(-0.25, 0.75, 0.0), 0.25 * 1.0 + 0.75 * 0.5, 1e-15);
}

TEST(DamBreak, CellAveragesConserveMassAndMomentum) {
  // On [-L, L] containing all waves: int h dx is constant; int h u dx grows at the net pressure
  // flux, d/dt int h u dx = beta (h_l^2 - h_r^2)/2 (no source, fluid at rest at both ends).
  const double L = 10.0, x0 = 0.3;
  const int n = 997;  // cells not aligned with x0 or any wave
  for (double hr : {0.5, 0.1, 1e-6, 0.0}) {
    const DamBreak d(1.0, hr, g, x0);
    const double mass0 = 1.0 * (x0 + L) + hr * (L - x0);
    for (double t : {0.0, 0.1, 0.77, 1.4}) {  // front at x0 + 2 c_l t < L
      double mass = 0.0, mom = 0.0;
      for (int i = 0; i < n; ++i) {
        const double a = -L + 2.0 * L * i / n, b = -L + 2.0 * L * (i + 1) / n;
        mass += d.cell_average_h(a, b, t) * (b - a);
        mom += d.cell_average_m(a, b, t) * (b - a);
      }
      EXPECT_LT(rel(mass, mass0), 1e-12) << hr << " " << t;
      EXPECT_NEAR(mom, 0.5 * g * (1.0 - hr * hr) * t, 1e-12 * mass0) << hr << " " << t;
    }
  }
}

TEST(DamBreak, RejectsInvalidInput) {
  EXPECT_THROW(DamBreak(0.5, 1.0, g), std::invalid_argument);
  EXPECT_THROW(DamBreak(1.0, -0.1, g), std::invalid_argument);
  EXPECT_THROW(DamBreak(1.0, 0.5, 0.0), std::invalid_argument);
}

TEST(ReflectedBore, SatisfiesJumpConditions) {
  const double h1 = 0.3, beta = 2.7 * g;
  const double c1 = std::sqrt(beta * h1);
  for (double F : {1e-6, 0.01, 0.5, 1.0, 3.0, 30.0, 1e4}) {
    const ReflectedBore r(h1, F * c1, beta);
    const double h2 = r.heap_depth(), s = r.shock_speed(), u1 = r.u1;
    EXPECT_GT(h2, h1);
    EXPECT_LT(s, 0.0);
    EXPECT_GE(s, -c1 * (1.0 + 1e-15));
    EXPECT_LT(s, -c1 / std::sqrt(2.0));
    // (E8) mass and (E9) momentum, each relative to the size of its terms.
    EXPECT_LT(std::abs(s * (h2 - h1) + h1 * u1) / (-s * h2), 1e-12) << F;
    const double lhs = -s * h1 * u1, rhs = 0.5 * beta * h2 * h2 - h1 * u1 * u1 - 0.5 * beta * h1 * h1;
    EXPECT_LT(std::abs(lhs - rhs) / (0.5 * beta * h2 * h2 + h1 * u1 * u1), 1e-12) << F;
  }
  // No inflow: no jump, an acoustic wave at -c1.
  const ReflectedBore still(h1, 0.0, beta);
  EXPECT_DOUBLE_EQ(still.heap_depth(), h1);
  EXPECT_DOUBLE_EQ(still.shock_speed(), -c1);
}

TEST(ReflectedBore, InvertsPrescribedHeap) {
  // Choose h2, get u1 from (E10) u1^2 = beta/2 (h2 - h1)^2 (1/h1 + 1/h2), recover h2 and s.
  const double h1 = 0.5, beta = g;
  for (double h2 : {0.5000001, 0.6, 1.0, 4.0, 100.0}) {
    const double u1 = (h2 - h1) * std::sqrt(0.5 * beta * (1.0 / h1 + 1.0 / h2));
    const ReflectedBore r(h1, u1, beta, 2.0);
    EXPECT_LT(rel(r.heap_depth(), h2), 1e-12) << h2;
    EXPECT_LT(rel(r.shock_speed(), -h1 * u1 / (h2 - h1)), 1e-9) << h2;  // (E8); cancellation in h2 - h1
    // Piecewise-constant field: stream upstream of the shock, heap between shock and wall.
    const double t = 0.3, xs = 2.0 + r.shock_speed() * t;
    EXPECT_DOUBLE_EQ(r.at(xs - 1e-9, t).u, u1);
    EXPECT_DOUBLE_EQ(r.at(xs + 1e-9, t).h, r.heap_depth());
    EXPECT_DOUBLE_EQ(r.at(xs + 1e-9, t).u, 0.0);
  }
  EXPECT_THROW(ReflectedBore(0.5, -1.0, g), std::invalid_argument);
}

TEST(StoppingLayer, DeceleratesUniformlyAndStops) {
  const double deg = M_PI / 180.0;
  const StoppingLayer s{4.0, 20.0 * deg, 30.0 * deg};
  const double a = g * (std::cos(20.0 * deg) * std::tan(30.0 * deg) - std::sin(20.0 * deg));
  EXPECT_NEAR(s.deceleration(), a, 1e-14);
  EXPECT_NEAR(s.deceleration(), 1.9670192300000937, 1e-13);  // mpmath, 30 digits
  const double ts = s.stop_time();
  EXPECT_NEAR(ts, 4.0 / a, 1e-14);
  EXPECT_DOUBLE_EQ(s.velocity(0.0), 4.0);
  EXPECT_NEAR(s.velocity(0.5 * ts), 2.0, 1e-14);
  EXPECT_EQ(s.velocity(ts), 0.0);
  EXPECT_EQ(s.velocity(3.0 * ts), 0.0);
  EXPECT_NEAR(s.distance(ts), 16.0 / (2.0 * a), 1e-13);
  EXPECT_EQ(s.distance(5.0 * ts), s.distance(ts));
  // distance' = velocity (central differences) before stopping.
  for (double t : {0.1, 0.5 * ts, 0.9 * ts})
    EXPECT_NEAR((s.distance(t + 1e-5) - s.distance(t - 1e-5)) / 2e-5, s.velocity(t), 1e-8);
  // Independent: integrate du/dt = g sin(zeta) - g cos(zeta) tan(delta) sign(u) until u <= 0.
  double u = 4.0, x = 0.0, t = 0.0;
  const double dt = 1e-6;
  while (u > 0.0) {
    const double un = u + dt * g * (std::sin(s.zeta) - std::cos(s.zeta) * std::tan(s.delta));
    x += 0.5 * (u + std::max(un, 0.0)) * dt;
    u = un;
    t += dt;
  }
  EXPECT_NEAR(t, ts, 2e-6);
  EXPECT_NEAR(x, s.distance(ts), 1e-5);
  // Steeper than the friction angle: accelerates and never stops.
  const StoppingLayer steep{1.0, 35.0 * deg, 30.0 * deg};
  EXPECT_TRUE(std::isinf(steep.stop_time()));
  EXPECT_GT(steep.velocity(2.0), 1.0);
}
