/// Boundary conditions at the two ends of the chute: the silo gate (prescribed inflow that closes
/// once the released volume has entered, paper sec. III), a reflecting wall, and free outflow.
/// Ends are imposed through three ghost cells; the scheme then replaces the mass flux through
/// a gate or a wall by its exact value so that released and retained volumes are exact.
#pragma once

#include <algorithm>
#include <vector>

#include "chute/scenario.hpp"
#include "chute/state.hpp"

namespace chute {

/// What one end of the channel does during one time step.
struct End {
  enum class Type { wall, outflow, gate } type = Type::wall;
  double depth = 0.0;     // m, gate opening h_s (gate only)
  double velocity = 0.0;  // m/s, u_s (gate only)
  double share = 1.0;     // fraction of the step during which the gate is open (the last step closes it)
};

/// The silo: delivers q = h_s u_s per unit width (or a hydrograph's q(t)) until `capacity` has entered.
class SiloGate {
 public:
  SiloGate() = default;
  SiloGate(const Inflow& inflow, double width)
      : constant_{0.0, inflow.depth, inflow.velocity}, table_(inflow.hydrograph),
        capacity_(inflow.volume * 1e-3 / width) {}

  /// Gate state at time t: the constant opening, or the hydrograph interpolated linearly in time
  /// (held at its first and last rows outside the table).
  HydrographPoint at(double t) const {
    if (table_.empty()) return constant_;
    if (t <= table_.front().time) return table_.front();
    if (t >= table_.back().time) return table_.back();
    const auto hi = std::upper_bound(table_.begin(), table_.end(), t,
                                     [](double v, const HydrographPoint& p) { return v < p.time; });
    const auto lo = hi - 1;
    const double a = (t - lo->time) / (hi->time - lo->time);
    return {t, lo->depth + a * (hi->depth - lo->depth), lo->velocity + a * (hi->velocity - lo->velocity)};
  }

  /// The end condition for the step [t, t + dt], evaluated at its midpoint; closes the gate as
  /// soon as the remaining volume is delivered, so the released volume equals the capacity.
  End end_for_step(double t, double dt) const {
    if (released_ >= capacity_) return {End::Type::wall};
    const HydrographPoint g = at(t + 0.5 * dt);
    const double q = g.depth * g.velocity;
    if (q <= 0.0) return {End::Type::wall};
    return {End::Type::gate, g.depth, g.velocity, std::min(1.0, (capacity_ - released_) / (q * dt))};
  }

  void add_released(double area) { released_ = std::min(capacity_, released_ + area); }
  double released() const { return released_; }   // m^2 (volume per unit width)
  bool open() const { return released_ < capacity_; }

 private:
  HydrographPoint constant_{};
  std::vector<HydrographPoint> table_;
  double capacity_ = 0.0;
  double released_ = 0.0;
};

/// Fills the ghost cells of one end: for a wall the mirror image of the deviation from a balanced
/// state whose depth rises by `rise` per cell (h_j+1 - h_j; 0 is the plain mirror): the ghost depth
/// continues that linear profile beyond the wall, h_ghost = h_image + rise (x_ghost - x_image)/dx,
/// never below 0, and m and u are odd; copies of the last cell for outflow (zero gradient); the gate
/// state for an open gate.
inline void fill_ghosts(State& w, const End& end, bool upstream, double rise = 0.0) {
  const int g = State::ghosts;
  const double outward = upstream ? -1.0 : 1.0;
  for (int k = 0; k < g; ++k) {
    const int ghost = upstream ? g - 1 - k : w.end() + k;
    const int mirror = upstream ? g + k : w.end() - 1 - k;
    const int edge = upstream ? g : w.end() - 1;
    switch (end.type) {
      case End::Type::wall:
        w.h[ghost] = std::max(w.h[mirror] + outward * (2 * k + 1) * rise, 0.0);
        w.m[ghost] = -w.m[mirror], w.u[ghost] = -w.u[mirror];
        break;
      case End::Type::outflow:
        w.h[ghost] = w.h[edge], w.m[ghost] = w.m[edge], w.u[ghost] = w.u[edge];
        break;
      case End::Type::gate:
        w.h[ghost] = end.depth, w.m[ghost] = end.depth * end.velocity, w.u[ghost] = end.velocity;
        break;
    }
  }
}

}  // namespace chute
