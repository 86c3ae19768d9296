// Runs the paper's benchmark on a coarse grid with chute's numerics alone (no TOML, no HDF5) and
// prints what tests/cmake/consumer.cmake checks: the steps, the mass balance and the build's revision.
#include <chute/chute.hpp>
#include <chute/io/provenance.hpp>  // this build: no TOML, no HDF5 either

#include <cmath>
#include <cstdio>

int main() {
  chute::Scenario s;  // defaults: Pudasaini & Kroener 2008, sec. III
  s.numerics.cells = 100;
  s.output.t_end = 2.0;
  const chute::Result r = chute::simulate(s);
  const chute::Series& series = r.series;
  const std::size_t last = series.size() - 1;
  const double imbalance = std::abs(series.volume[last] + series.outflow[last] - series.released[last]);
  std::printf("steps %lld\ncomplete %d\nimbalance %.3g\nrevision %s\n", r.steps, int(r.complete),
              imbalance / series.released[last], chute::this_build().git_revision.c_str());
  return r.complete && r.steps > 0 && imbalance <= 1e-12 * series.released[last] ? 0 : 1;
}
