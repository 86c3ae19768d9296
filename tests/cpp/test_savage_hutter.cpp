// Point-wise Savage-Hutter physics: earth pressure coefficients, the constants derived from a
// scenario, flux and eigenvalues (against a finite-difference Jacobian), the friction projection.
#include "chute/savage_hutter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "support.hpp"

using namespace chute;
using chute_test::rel;

TEST(EarthPressure, PaperMaterial) {
  // phi = 33 deg, delta = 22 deg (paper sec. III). By hand: cos(phi)/cos(delta) = 0.904539,
  // 1 - c^2 = 0.181809, root = 0.426391, sec^2(phi) = 1.421730:
  //   K_act = 2 * 1.421730 * 0.573609 - 1 = 0.63104,  K_pass = 2 * 1.421730 * 1.426391 - 1 = 3.05594.
  const auto k = savage_hutter_k(radians(33.0), radians(22.0));
  EXPECT_NEAR(k.active, 0.6310, 0.00005);
  EXPECT_NEAR(k.passive, 3.0559, 0.00005);
  EXPECT_LT(k.active, 1.0);
  EXPECT_GT(k.passive, 1.0);
}

TEST(EarthPressure, SmoothBedGivesRankine) {
  // delta = 0: c = cos(phi), root = sin(phi), sec^2 = 1/((1 - s)(1 + s)), hence
  //   K_act = 2/(1 + s) - 1 = (1 - s)/(1 + s),   K_pass = 2/(1 - s) - 1 = (1 + s)/(1 - s),
  // Rankine's coefficients, reciprocal to each other.
  for (double phi_deg : {10.0, 25.0, 33.0, 45.0, 60.0}) {
    const double s = std::sin(radians(phi_deg));
    const auto k = savage_hutter_k(radians(phi_deg), 0.0);
    EXPECT_LT(rel(k.active, (1.0 - s) / (1.0 + s)), 1e-13) << phi_deg;
    EXPECT_LT(rel(k.passive, (1.0 + s) / (1.0 - s)), 1e-13) << phi_deg;
    EXPECT_LT(rel(k.active * k.passive, 1.0), 1e-13) << phi_deg;
  }
}

TEST(EarthPressure, BedAsRoughAsInteriorGivesOneCoefficient) {
  // delta = phi: the root vanishes, K_act = K_pass = 2 sec^2(phi) - 1 = (1 + sin^2 phi)/cos^2 phi.
  for (double phi_deg : {20.0, 33.0, 40.0}) {
    const double phi = radians(phi_deg);
    const auto k = savage_hutter_k(phi, phi);
    EXPECT_EQ(k.active, k.passive) << phi_deg;
    const double s = std::sin(phi), c = std::cos(phi);
    EXPECT_LT(rel(k.active, (1.0 + s * s) / (c * c)), 1e-13) << phi_deg;
  }
  // The coefficients approach each other continuously as delta -> phi.
  const auto near = savage_hutter_k(radians(33.0), radians(32.999));
  EXPECT_LT(near.passive - near.active, 0.05);
  EXPECT_GT(near.passive, near.active);
}

TEST(EarthPressure, BedRougherThanInteriorThrows) {
  EXPECT_THROW(savage_hutter_k(radians(33.0), radians(34.0)), std::invalid_argument);
  EXPECT_THROW(savage_hutter_k(radians(20.0), radians(45.0)), std::invalid_argument);
}

TEST(SavageHutterFrom, PaperDefaults) {
  const Scenario s;  // 50 deg, phi 33, delta 22, Coulomb, net driving on
  const SavageHutter p = SavageHutter::from(s);
  const auto k = savage_hutter_k(radians(33.0), radians(22.0));
  const double zeta = radians(50.0);
  EXPECT_EQ(p.k_active, k.active);
  EXPECT_EQ(p.k_passive, k.passive);
  EXPECT_LT(rel(p.g_normal, 9.81 * std::cos(zeta)), 1e-15);
  EXPECT_LT(rel(p.g_along, 9.81 * std::sin(zeta)), 1e-15);
  EXPECT_LT(rel(p.friction, 9.81 * std::cos(zeta) * std::tan(radians(22.0))), 1e-15);
  EXPECT_EQ(p.h_dry, s.numerics.dry_ratio * s.inflow.depth);  // the depth scale is the gate opening
  EXPECT_EQ(p.k_switch, KSwitch::monotone);
}

TEST(SavageHutterPhysics, MonotoneRuleIsActiveForResolvedExtensionAtAnyRate) {
  SavageHutter p;
  p.k_active = 0.6, p.k_passive = 3.0;
  EXPECT_EQ(p.k(p.extends(1e-300, 1e-300, 1e-300)), 0.6);  // the slowest extension is still extension
  EXPECT_EQ(p.k(p.extends(2.0, 2.0, 2.0)), 0.6);
  EXPECT_EQ(p.k(p.extends(-1e-3, 1e-3, -1e-3)), 3.0);  // a rise between two falls: grid-scale noise
  EXPECT_EQ(p.k(p.extends(1e-3, 1e-3, 0.0)), 3.0);     // the edge of a fan is not yet extending
  EXPECT_EQ(p.k(p.extends(1.0, 0.0, 1.0)), 3.0);       // uniform across the control volume
  EXPECT_EQ(p.k(p.extends(1.0, -1.0, 1.0)), 3.0);      // compressing
  EXPECT_TRUE(p.extends_at_centre(1e-300, 1e-300));
  EXPECT_FALSE(p.extends_at_centre(1.0, -1e-3));
  p.k_switch = KSwitch::sign;  // the plain rule: any rise across the control volume
  EXPECT_EQ(p.k(p.extends(-1e-3, 1e-3, -1e-3)), 0.6);
  EXPECT_EQ(p.k(p.extends(1.0, 0.0, 1.0)), 3.0);
  EXPECT_TRUE(p.extends_at_centre(1.0, -1e-3));
  Scenario s;
  s.physics.k_switch = KSwitch::sign;
  EXPECT_EQ(SavageHutter::from(s).k_switch, KSwitch::sign);
}

TEST(SavageHutterPhysics, ADryFrontExtendsWhereTheMaterialSpreadsOntoTheBed) {
  SavageHutter p;
  p.h_dry = 1e-6;
  EXPECT_GT(p.rise(0.1, 2.0, 0.0, 0.0), 0.0);   // wet cell moving into the dry one downstream
  EXPECT_LT(p.rise(0.1, -2.0, 0.0, 0.0), 0.0);  // moving away from it
  EXPECT_GT(p.rise(0.0, 0.0, 0.1, -2.0), 0.0);  // spreading upstream onto the dry cell
  EXPECT_LT(p.rise(0.0, 0.0, 0.1, 0.5), 0.0);
  EXPECT_EQ(p.rise(0.0, 0.0, 0.0, 0.0), 0.0);   // two dry cells
  EXPECT_EQ(p.rise(0.1, 0.5, 0.2, 0.25), -0.25); // wet cells: the velocity difference
}

TEST(SavageHutterFrom, EachOption) {
  Scenario s;
  s.channel.slope = 30.0;
  s.numerics.dry_ratio = 5e-4;  // 3e-5 m of the 6 cm opening
  const double zeta = radians(30.0);

  s.physics.earth_pressure = EarthPressure::hydrostatic;
  SavageHutter p = SavageHutter::from(s);
  EXPECT_EQ(p.k_active, 1.0);
  EXPECT_EQ(p.k_passive, 1.0);
  EXPECT_EQ(p.h_dry, 3e-5);

  s.physics.earth_pressure = EarthPressure::fixed;
  s.physics.fixed_k = 0.42;
  p = SavageHutter::from(s);
  EXPECT_EQ(p.k_active, 0.42);
  EXPECT_EQ(p.k_passive, 0.42);

  s.physics.friction = Friction::none;
  p = SavageHutter::from(s);
  EXPECT_EQ(p.friction, 0.0);
  EXPECT_LT(rel(p.g_along, 9.81 * std::sin(zeta)), 1e-15);  // gravity still drives

  s.physics.friction = Friction::coulomb;
  s.physics.net_driving = false;  // the paper's s = 0
  p = SavageHutter::from(s);
  EXPECT_EQ(p.g_along, 0.0);
  EXPECT_EQ(p.friction, 0.0);
  EXPECT_LT(rel(p.g_normal, 9.81 * std::cos(zeta)), 1e-15);  // pressure keeps g cos(zeta)

  s.physics.net_driving = true;
  s.physics.gravity = 1.62;
  p = SavageHutter::from(s);
  EXPECT_LT(rel(p.g_normal, 1.62 * std::cos(zeta)), 1e-15);
  EXPECT_LT(rel(p.g_along, 1.62 * std::sin(zeta)), 1e-15);
  EXPECT_LT(rel(p.friction, 1.62 * std::cos(zeta) * std::tan(radians(22.0))), 1e-15);

  s.channel.slope = 0.0;
  p = SavageHutter::from(s);
  EXPECT_EQ(p.g_along, 0.0);
  EXPECT_EQ(p.g_normal, 1.62);
}

TEST(SavageHutterPhysics, EigenvaluesAreThoseOfTheFluxJacobian) {
  SavageHutter p;
  p.g_normal = 9.81 * std::cos(radians(40.0));
  struct Case { double h, m, k; };
  const std::vector<Case> cases = {{0.05, 0.01, 0.631}, {0.2, -0.3, 3.0559}, {1.0, 0.0, 1.0},
                                   {0.01, 0.05, 3.0559}, {0.3, 2.0, 0.42}, {2.5e-3, -1e-4, 1.7}};
  for (const Case& c : cases) {
    Eigen::Matrix2d J;
    const double eh = 1e-6 * c.h, em = 1e-6 * std::max(std::abs(c.m), c.h);
    const auto fh_plus = p.flux(c.h + eh, c.m, c.k), fh_minus = p.flux(c.h - eh, c.m, c.k);
    const auto fm_plus = p.flux(c.h, c.m + em, c.k), fm_minus = p.flux(c.h, c.m - em, c.k);
    J << (fh_plus.mass - fh_minus.mass) / (2 * eh), (fm_plus.mass - fm_minus.mass) / (2 * em),
        (fh_plus.momentum - fh_minus.momentum) / (2 * eh), (fm_plus.momentum - fm_minus.momentum) / (2 * em);
    Eigen::EigenSolver<Eigen::Matrix2d> solver(J);
    ASSERT_EQ(solver.info(), Eigen::Success);
    Eigen::Vector2d lambda = solver.eigenvalues().real();
    EXPECT_LT(solver.eigenvalues().imag().cwiseAbs().maxCoeff(), 1e-9);  // strictly hyperbolic
    std::sort(lambda.data(), lambda.data() + 2);
    const auto e = p.eigenvalues(c.h, c.m, c.k);
    EXPECT_LT(rel(e.slow, lambda[0]), 1e-6) << c.h << " " << c.m << " " << c.k;
    EXPECT_LT(rel(e.fast, lambda[1]), 1e-6) << c.h << " " << c.m << " " << c.k;
    // and the CFL speed bounds both, with the larger K
    p.k_active = c.k, p.k_passive = 0.5 * c.k;
    EXPECT_GE(p.max_speed(c.h, c.m / c.h) * (1 + 1e-15), std::max(std::abs(e.slow), std::abs(e.fast)));
  }
}

TEST(SavageHutterPhysics, FluxOfAStillLayerIsThePressure) {
  SavageHutter p;
  p.g_normal = 9.81 * std::cos(radians(25.0));
  for (double h : {1e-3, 0.06, 0.5})
    for (double k : {0.631, 1.0, 3.0559}) {
      const auto f = p.flux(h, 0.0, k);
      EXPECT_EQ(f.mass, 0.0);
      EXPECT_DOUBLE_EQ(f.momentum, 0.5 * k * p.g_normal * h * h);
      const auto moving = p.flux(h, 0.3 * h, k);  // u = 0.3
      EXPECT_DOUBLE_EQ(moving.mass, 0.3 * h);
      EXPECT_DOUBLE_EQ(moving.momentum, 0.09 * h + 0.5 * k * p.g_normal * h * h);
    }
  // Dry: u := 0, no advective flux.
  EXPECT_EQ(p.velocity(0.5 * p.h_dry, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(p.flux(0.5 * p.h_dry, 1e-9, 1.0).momentum, 0.5 * p.g_normal * 0.25 * p.h_dry * p.h_dry);
}

TEST(SavageHutterPhysics, FrictionProjectionNeverReversesTheMotion) {
  const std::vector<double> momenta = {-5.0, -1.0, -0.25, -1e-12, 0.0, 1e-12, 0.1, 0.25, 1.0, 5.0};
  const std::vector<double> impulses = {0.0, 1e-12, 0.1, 0.25, 1.0, 10.0};
  for (double m : momenta)
    for (double d : impulses) {
      const double r = SavageHutter::apply_friction(m, d);
      EXPECT_GE(r * m, 0.0) << m << " " << d;           // never changes sign
      EXPECT_LE(std::abs(r), std::abs(m)) << m << " " << d;  // never accelerates
      if (std::abs(m) <= d) {
        EXPECT_EQ(r, 0.0) << m << " " << d;  // exactly at rest
      } else {
        EXPECT_DOUBLE_EQ(std::abs(r), std::abs(m) - d) << m << " " << d;
      }
    }
  EXPECT_EQ(SavageHutter::apply_friction(0.25, 0.25), 0.0);
  EXPECT_EQ(SavageHutter::apply_friction(-0.25, 0.25), 0.0);
  EXPECT_EQ(SavageHutter::apply_friction(1.5, 0.0), 1.5);
}
