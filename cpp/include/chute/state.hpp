/// The discrete state: cell averages of depth h and momentum m = hu on a uniform grid of cell
/// centres x_j = (j + 1/2) dx, padded with ghost cells that the boundary conditions fill.
#pragma once

#include <Eigen/Core>

namespace chute {

struct State {
  static constexpr int ghosts = 3;  // the NOC stencil reaches three cells beyond a boundary

  int cells = 0;
  double dx = 0.0;   // m
  Eigen::ArrayXd h;  // m, padded: index ghosts + j is cell j
  Eigen::ArrayXd m;  // m^2/s
  Eigen::ArrayXd u;  // m/s, desingularised m/h, kept consistent with h and m

  State() = default;
  State(int n, double cell_width)
      : cells(n), dx(cell_width), h(Eigen::ArrayXd::Zero(n + 2 * ghosts)), m(Eigen::ArrayXd::Zero(n + 2 * ghosts)),
        u(Eigen::ArrayXd::Zero(n + 2 * ghosts)) {}

  static constexpr int first() { return ghosts; }
  int end() const { return ghosts + cells; }  // one past the last interior cell

  auto depth() { return h.segment(ghosts, cells); }
  auto depth() const { return h.segment(ghosts, cells); }
  auto momentum() { return m.segment(ghosts, cells); }
  auto momentum() const { return m.segment(ghosts, cells); }
  auto velocity() const { return u.segment(ghosts, cells); }
  double centre(int j) const { return (j + 0.5) * dx; }  // interior cell j
};

}  // namespace chute
