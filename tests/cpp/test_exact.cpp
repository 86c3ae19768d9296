// Tests of the exact solutions in chute/exact.hpp: each property is checked against an
// independent route (other parametrisation, brute-force quadrature, conservation laws).
#include "chute/exact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace chute::exact;

namespace {

constexpr double g = 9.81;

struct Case {
  double hl, hr, beta;
};
const std::vector<Case> wet_cases = {
    {1.0, 0.5, g}, {1.0, 0.1, g}, {10.0, 1.0, g}, {2.0, 1e-3, 0.3 * g}, {1.0, 0.999, g}};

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
    const std::vector<std::pair<double, double>> cells = {{xa - 0.03, xa + 0.05},
                                                          {xb - 0.04, xb + 0.02},
                                                          {xs - 0.01, xs + 0.07},
                                                          {0.5 * (xa + xb) - 0.1, 0.5 * (xa + xb) + 0.1},
                                                          {xa - 0.2, xs + 0.3}};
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

namespace {

/// Residuals of eq. (1) with constant K and net acceleration a, by centred differences of an exact
/// solution's point values: h_t + (h u)_x and u_t + u u_x + beta h_x - a, relative to the terms' size
/// or, where the solution is uniform, to the typical sizes h_scale/t_scale and u_scale/t_scale.
template <class Solution>
std::pair<double, double> pde_residuals(const Solution& s, double beta, double a, double x, double t, double h_scale,
                                        double u_scale, double t_scale, double eps = 1e-5) {
  const State c = s.at(x, t), xp = s.at(x + eps, t), xm = s.at(x - eps, t), tp = s.at(x, t + eps),
              tm = s.at(x, t - eps);
  const double ht = (tp.h - tm.h) / (2 * eps), ut = (tp.u - tm.u) / (2 * eps);
  const double qx = (xp.h * xp.u - xm.h * xm.u) / (2 * eps), ux = (xp.u - xm.u) / (2 * eps),
               hx = (xp.h - xm.h) / (2 * eps);
  const double mass_scale = std::abs(ht) + std::abs(qx) + h_scale / t_scale;
  const double mom_scale = std::abs(ut) + std::abs(c.u * ux) + std::abs(beta * hx) + std::abs(a) + u_scale / t_scale;
  return {std::abs(ht + qx) / mass_scale, std::abs(ut + c.u * ux + beta * hx - a) / mom_scale};
}

}  // namespace

TEST(SimpleWave, SolvesTheEquationsAlongCharacteristicsBeforeBreaking) {
  const double beta = 0.631 * g * std::cos(M_PI / 6),
               a = g * std::sin(M_PI / 6) - g * std::cos(M_PI / 6) * std::tan(22 * M_PI / 180);
  const SimpleWave w{0.1, 0.1, 0.05, 0.3, beta, a};
  const double tb = w.breaking_time();
  EXPECT_NEAR(tb, 0.05 / (3 * std::sqrt(2.0) * std::exp(-0.5) * 0.1 * std::sqrt(beta * 0.1)), 1e-15);
  for (double t : {0.0, 0.2 * tb, 0.5 * tb, 0.8 * tb})
    for (double x = 0.1; x < 0.9; x += 0.0137) {
      // the characteristic through (x, t) starts at its foot with c0 and is straight in the moving frame
      const double xi = w.foot(x, t), c = w.c0(xi);
      EXPECT_NEAR(xi + (3 * c - 2 * w.c_inf()) * t + 0.5 * a * t * t, x, 1e-13) << t << " " << x;
      // 1-Riemann invariant u - a t - 2c uniform
      const State s = w.at(x, t);
      EXPECT_NEAR(s.u - a * t - 2 * std::sqrt(beta * s.h), -2 * w.c_inf(), 1e-13);
      if (t > 0.0) {
        const auto [mass, momentum] = pde_residuals(w, beta, a, x, t, 0.1, w.c_inf(), 0.05 / w.c_inf());
        EXPECT_LT(mass, 1e-6) << t << " " << x;
        EXPECT_LT(momentum, 1e-6) << t << " " << x;
      }
    }
  // cell averages: Gauss against a fine midpoint sum; the excess volume is carried unchanged
  const double t = 0.8 * tb;
  for (double x : {0.2, 0.31, 0.45}) {
    double h = 0.0, m = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const State s = w.at(x + (i + 0.5) * 0.01 / n, t);
      h += s.h / n, m += s.h * s.u / n;
    }
    EXPECT_NEAR(w.cell_average_h(x, x + 0.01, t), h, 1e-12);
    EXPECT_NEAR(w.cell_average_m(x, x + 0.01, t), m, 1e-12);
  }
  auto volume = [&](double tt) {
    double v = 0.0;
    for (int i = 0; i < 4000; ++i) v += (w.cell_average_h(-1.0 + i * 5e-4, -1.0 + (i + 1) * 5e-4, tt) - 0.1) * 5e-4;
    return v;
  };
  EXPECT_NEAR(volume(t), volume(0.0), 1e-12);
}

TEST(ParabolicCap, SpreadingSolvesTheOdeAndTheEquations) {
  const double zeta = M_PI / 6, delta = 22 * M_PI / 180;
  const double beta = 0.631 * g * std::cos(zeta), a = g * std::sin(zeta) - g * std::cos(zeta) * std::tan(delta);
  const ParabolicCap cap{0.05, 0.25, 0.4, 1.5, beta, a};
  // (E18) by an independent route: RK4 on Lddot = 2 beta h0 L0 / L^2 from rest, dt = 1e-5
  double L = cap.L0, v = 0.0, t = 0.0;
  const double C = 2 * beta * cap.h0 * cap.L0, dt = 1e-5;
  auto acc = [C](double l) { return C / (l * l); };
  for (int k = 0; k < 40000; ++k) {
    const double k1x = v, k1v = acc(L), k2x = v + 0.5 * dt * k1v, k2v = acc(L + 0.5 * dt * k1x);
    const double k3x = v + 0.5 * dt * k2v, k3v = acc(L + 0.5 * dt * k2x), k4x = v + dt * k3v, k4v = acc(L + dt * k3x);
    L += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v), t += dt;
    if (k % 10000 == 9999) {
      EXPECT_NEAR(cap.half_length(t), L, 1e-12) << t;
      EXPECT_NEAR(cap.spreading_rate(t), v, 1e-12) << t;
    }
  }
  EXPECT_LT(cap.spreading_rate(100.0), 2 * cap.c0());
  EXPECT_GT(cap.spreading_rate(100.0), 0.998 * 2 * cap.c0());
  EXPECT_EQ(cap.half_length(0.0), cap.L0);
  // the PDE, mass and the moving centre; u > 0 on the support, so sgn(u) = 1 and (E15) holds
  for (double tt : {0.1, 0.25, 0.4}) {
    EXPECT_GT(cap.min_velocity(tt), 0.0);
    const double xc = cap.centre(tt), Lt = cap.half_length(tt);
    for (double xi : {-0.9, -0.5, -0.1, 0.0, 0.3, 0.7, 0.95}) {
      const auto [mass, momentum] = pde_residuals(cap, beta, a, xc + xi * Lt, tt, cap.h0, cap.c0(), cap.L0 / cap.c0());
      EXPECT_LT(mass, 1e-6) << tt << " " << xi;
      EXPECT_LT(momentum, 1e-6) << tt << " " << xi;
    }
    double volume = 0.0, momentum = 0.0;
    for (int i = 0; i < 997; ++i) {
      const double lo = xc - 1.2 * Lt + i * 2.4 * Lt / 997, hi = lo + 2.4 * Lt / 997;
      volume += cap.cell_average_h(lo, hi, tt) * (hi - lo), momentum += cap.cell_average_m(lo, hi, tt) * (hi - lo);
    }
    EXPECT_LT(rel(volume, 4.0 / 3.0 * cap.h0 * cap.L0), 1e-13) << tt;
    EXPECT_LT(rel(momentum, volume * cap.centre_velocity(tt)), 1e-12) << tt;  // u is linear, odd about x_c
    // cell averages against a midpoint sum, a cell across the rear edge included
    for (double lo : {xc - Lt - 0.004, xc - 0.3 * Lt, xc + 0.8 * Lt}) {
      double h = 0.0, m = 0.0;
      for (int i = 0; i < 100000; ++i) {
        const State s = cap.at(lo + (i + 0.5) * 0.01 / 100000, tt);
        h += s.h / 100000, m += s.h * s.u / 100000;
      }
      EXPECT_NEAR(cap.cell_average_h(lo, lo + 0.01, tt), h, 1e-9);
      EXPECT_NEAR(cap.cell_average_m(lo, lo + 0.01, tt), m, 1e-9);
    }
  }
}

TEST(ReflectedBore, FluxFormWithAKJumpDiffersFromOneKInsideTheJump) {
  const double h1 = 0.03, u1 = 1.5, beta_act = 0.631 * g, beta_pass = 3.056 * g;
  // the same K on both sides: (E20) is (E10)
  EXPECT_LT(rel(flux_form_heap_depth(h1, u1, beta_pass, beta_pass), ReflectedBore(h1, u1, beta_pass).heap_depth()),
            1e-12);
  const double h2 = flux_form_heap_depth(h1, u1, beta_act, beta_pass);
  const double s = -h1 * u1 / (h2 - h1);
  EXPECT_LT(std::abs(-s * h1 * u1 - (0.5 * beta_pass * h2 * h2 - h1 * u1 * u1 - 0.5 * beta_act * h1 * h1)) /
                (beta_pass * h2 * h2),
            1e-13);
  // the flux form's smaller upstream pressure (K_act) pushes less momentum into the jump: a lower heap
  const double one_k = ReflectedBore(h1, u1, beta_pass).heap_depth();
  EXPECT_LT(h2, 0.97 * one_k);
  std::printf("[ K jump ] h1 %.3f u1 %.2f: heap %.5f (one K, passive, inside the jump) vs %.5f (flux form), %+.2f %%\n",
              h1, u1, one_k, h2, 100 * (h2 / one_k - 1));
}
