/// Initial states: the depth and velocity on the cells at t = 0, from the scenario's `initial` table
/// (a dam break or a block of material at rest or moving) or from arrays given by the caller.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "chute/scenario.hpp"
#include "chute/state.hpp"

namespace chute {

/// Initial depth and velocity on the cells, from the scenario's `initial` table.
inline State initial_state(const Scenario& s) {
  const int n = s.numerics.cells;
  State w(n, s.channel.length / n);
  const InitialState& ini = s.initial;
  for (int j = 0; j < n; ++j) {
    const double x = w.centre(j);
    double h = 0.0, u = 0.0;
    if (ini.kind == InitialKind::dam_break) h = x < ini.position ? ini.depth_left : ini.depth_right, u = ini.velocity;
    if (ini.kind == InitialKind::block && x >= ini.from && x < ini.to) h = ini.depth, u = ini.velocity;
    const int i = w.first() + j;
    w.h[i] = h;
    w.u[i] = h > s.numerics.dry_ratio * depth_scale(s) ? u : 0.0;
    w.m[i] = h * w.u[i];
  }
  return w;
}

/// Initial state from arrays of cell values (h in m, u in m/s), e.g. from Python.
inline State initial_state(const Scenario& s, const Eigen::ArrayXd& h, const Eigen::ArrayXd& u) {
  const int n = s.numerics.cells;
  if (h.size() != n || u.size() != n)
    throw std::invalid_argument("initial h and u must have numerics.cells = " + std::to_string(n) + " values, got " +
                                std::to_string(h.size()) + " and " + std::to_string(u.size()));
  if (!h.allFinite() || !u.allFinite() || (h < 0.0).any())
    throw std::invalid_argument("initial h must be finite and >= 0, u finite");
  State w(n, s.channel.length / n);
  w.depth() = h;
  w.u.segment(State::ghosts, n) = (h > s.numerics.dry_ratio * depth_scale(s, h.maxCoeff())).select(u, 0.0);
  w.momentum() = w.depth() * w.u.segment(State::ghosts, n);
  return w;
}

}  // namespace chute
