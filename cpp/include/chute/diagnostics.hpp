/// Diagnostics of one state: volume, largest speed and where it is, depth at the downstream end,
/// and the front (the paper's Fig. 11 and section IV B quantities). Pure functions of the state.
#pragma once

#include <algorithm>
#include <cmath>

#include "chute/state.hpp"

namespace chute {

struct Diagnostics {
  double volume = 0.0;   // m^3 in the channel
  double u_max = 0.0;    // m/s, largest |u| over cells deeper than front_depth
  double x_u_max = 0.0;  // m, centre of that cell
  double h_wall = 0.0;   // m, depth of the last cell (at the downstream wall)
  double front = 0.0;    // m, downstream edge of the downslope-most cell deeper than front_depth (0 if none)
};

/// front_depth: m, a cell counts as reached by the flow above this depth. The scheme's fronts carry
/// a thin numerical precursor (and a deposit's toe a film of ~1e-5 m sliding on the steep bed), so
/// the dry threshold itself would place the front too far ahead and report the film's speed as u_max.
inline Diagnostics diagnose(const State& w, double width, double front_depth) {
  Diagnostics d;
  double area = 0.0;
  int last_wet = -1;
  for (int j = 0; j < w.cells; ++j) {
    const int i = w.first() + j;
    area += w.h[i];
    if (w.h[i] > front_depth && std::abs(w.u[i]) > d.u_max) d.u_max = std::abs(w.u[i]), d.x_u_max = w.centre(j);
    if (w.h[i] > front_depth) last_wet = j;
  }
  d.volume = area * w.dx * width;
  d.h_wall = w.h[w.end() - 1];
  d.front = last_wet < 0 ? 0.0 : (last_wet + 1) * w.dx;
  return d;
}

}  // namespace chute
