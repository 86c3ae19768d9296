/// The one-dimensional Savage-Hutter equations of Pudasaini & Kroener (2008), eq. (1):
///   dh/dt + d(hu)/dx = 0,   d(hu)/dt + d(hu^2)/dx + K d(g cos(zeta) h^2 / 2)/dx = h (g sin(zeta) - friction),
/// with the anisotropic earth pressure coefficient K (active/passive, Savage & Hutter 1989) and
/// Coulomb bed friction g cos(zeta) tan(delta) acting against the motion. Point-wise physics only.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "chute/scenario.hpp"

namespace chute {

inline constexpr double pi = 3.14159265358979323846;
inline double radians(double degrees) { return degrees * pi / 180.0; }

/// Active and passive earth pressure coefficients (paper, section II):
///   K_act/pass = 2 sec^2(phi) (1 -/+ sqrt(1 - cos^2(phi) sec^2(delta))) - 1,
/// phi the internal and delta the bed friction angle (radians). Complex for delta > phi.
struct EarthPressureCoefficients {
  double active;
  double passive;
};

inline EarthPressureCoefficients savage_hutter_k(double phi, double delta) {
  const double c = std::cos(phi) / std::cos(delta);
  const double radicand = 1.0 - c * c;
  if (!(radicand >= -1e-15))
    throw std::invalid_argument("earth pressure coefficient is complex: bed friction exceeds internal friction");
  const double root = std::sqrt(std::max(radicand, 0.0));
  const double sec2 = 1.0 / (std::cos(phi) * std::cos(phi));
  return {2.0 * sec2 * (1.0 - root) - 1.0, 2.0 * sec2 * (1.0 + root) - 1.0};
}

/// The model's constants for one channel and material, everything the scheme needs per cell.
struct SavageHutter {
  double k_active = 1.0;    // earth pressure coefficient where the flow extends (du/dx > 0)
  double k_passive = 1.0;   // where it compresses or is at rest (du/dx <= 0)
  double g_normal = 9.81;   // m/s^2, g cos(zeta): scales the pressure, beta = K g cos(zeta)
  double g_along = 0.0;     // m/s^2, g sin(zeta) (zero when net driving is switched off)
  double friction = 0.0;    // m/s^2, g cos(zeta) tan(delta): bound of the Coulomb bed friction
  double h_dry = 1e-6;      // m, below this depth a cell is dry and u := 0
  double active_strain = 0.5;  // 1/s, du/dx above which the flow counts as extending (K active)

  static SavageHutter from(const Scenario& s) {
    SavageHutter p;
    const double zeta = radians(s.channel.slope);
    const double g = s.physics.gravity;
    switch (s.physics.earth_pressure) {
      case EarthPressure::savage_hutter: {
        const auto k = savage_hutter_k(radians(s.material.internal_friction), radians(s.material.bed_friction));
        p.k_active = k.active;
        p.k_passive = k.passive;
        break;
      }
      case EarthPressure::hydrostatic: p.k_active = p.k_passive = 1.0; break;
      case EarthPressure::fixed: p.k_active = p.k_passive = s.physics.fixed_k; break;
    }
    p.g_normal = g * std::cos(zeta);
    if (s.physics.net_driving) {
      p.g_along = g * std::sin(zeta);
      if (s.physics.friction == Friction::coulomb) p.friction = g * std::cos(zeta) * std::tan(radians(s.material.bed_friction));
    }
    p.h_dry = s.numerics.dry_depth;
    p.active_strain = s.physics.active_strain_rate;
    return p;
  }

  /// K for a control volume of width dx across which the velocity changes by du: active where the
  /// flow extends, du/dx > active_strain, passive where it compresses, is uniform or at rest. The
  /// small threshold keeps velocity noise of a settling deposit from flipping K (docs/physics.md).
  double k(double du, double dx) const { return du > active_strain * dx ? k_active : k_passive; }

  /// Desingularised velocity: m/h on wet cells, 0 on dry ones.
  double velocity(double h, double m) const { return h > h_dry ? m / h : 0.0; }

  /// Largest characteristic speed |u| + sqrt(beta h) with the larger (passive) beta, for the CFL bound.
  double max_speed(double h, double u) const {
    return std::abs(u) + std::sqrt(std::max(k_active, k_passive) * g_normal * std::max(h, 0.0));
  }

  /// Flux f(w) = (m, m^2/h + beta h^2 / 2) of eq. (1) for a given K (used where K is uniform).
  struct Flux {
    double mass, momentum;
  };
  Flux flux(double h, double m, double k_coefficient) const {
    const double u = velocity(h, m);
    return {m, m * u + 0.5 * k_coefficient * g_normal * h * h};
  }

  /// Eigenvalues u -/+ sqrt(beta h) of the Jacobian df/dw.
  struct Speeds {
    double slow, fast;
  };
  Speeds eigenvalues(double h, double m, double k_coefficient) const {
    const double u = velocity(h, m), c = std::sqrt(k_coefficient * g_normal * std::max(h, 0.0));
    return {u - c, u + c};
  }

  /// Coulomb friction as a projection (implicit in time, so it can never reverse the motion):
  /// the trial momentum m_trial is reduced by the impulse bound `impulse` = dt h g cos(zeta) tan(delta)
  /// towards zero and set exactly to zero when |m_trial| <= impulse (the material stops and stays).
  static double apply_friction(double m_trial, double impulse) {
    return std::copysign(std::max(std::abs(m_trial) - impulse, 0.0), m_trial);
  }
};

}  // namespace chute
