// Ends of the chute: the silo gate when the flow backs up against it, and the static hold at rest.
#include <gtest/gtest.h>

#include <cmath>

#include "chute/chute.hpp"

namespace {

// On a slope below the bed friction angle the released mass piles up at the gate: the front plate
// must take the pile's pressure (no runaway depth or velocity at the gate, no collapsing step).
TEST(Gate, FlowBackingUpAgainstTheGateStaysBounded) {
  for (const bool net_driving : {true, false}) {
    chute::Scenario s;
    s.channel.slope = 15.0;
    s.physics.net_driving = net_driving;
    s.numerics.cells = 400;
    s.output.times = {2.0, 5.0, 10.0};
    const chute::Result r = chute::simulate(s);
    ASSERT_TRUE(r.complete) << r.message;
    EXPECT_LT(r.steps, 20000) << "the time step collapsed";
    EXPECT_LT(r.h.maxCoeff(), 0.2) << "runaway depth";
    EXPECT_LT(r.u.abs().maxCoeff(), 3.0) << "runaway velocity";
    const auto& se = r.series;
    const std::size_t last = se.size() - 1;
    EXPECT_NEAR(se.volume[last] + se.outflow[last], se.released[last], 1e-12 * se.released[last]);
    EXPECT_NEAR(se.released[last], 0.015, 1e-14);
  }
}

// At rest K may take any value between K_act and K_pass: a layer thinning downstream on 15 deg with
// dh/dx = -0.1 is held (K_act |dh/dx| + tan 15 < tan 22), which K_pass alone could not hold.
TEST(StaticHold, ThinningLayerHeldWithinTheEarthPressureRange) {
  chute::Scenario s;
  s.channel.slope = 15.0;
  s.boundary.upstream = chute::BoundaryKind::wall;
  s.numerics.cells = 200;
  s.output.t_end = 1.0;
  s.output.times = {1.0};
  const auto sh = chute::SavageHutter::from(s);
  const double slope = -0.1, zeta = chute::radians(15.0), delta = chute::radians(22.0);
  ASSERT_LE(std::tan(zeta) - sh.k_active * slope, std::tan(delta));   // held with K_act
  ASSERT_GT(std::tan(zeta) - sh.k_passive * slope, std::tan(delta));  // not with K_pass
  Eigen::ArrayXd h(s.numerics.cells), u = Eigen::ArrayXd::Zero(s.numerics.cells);
  const double dx = s.channel.length / s.numerics.cells;
  for (int j = 0; j < s.numerics.cells; ++j) h[j] = std::max(0.0, 0.15 + slope * (j + 0.5) * dx);
  chute::Simulation sim(s, chute::initial_state(s, h, u));
  const chute::Result r = chute::simulate(sim, [](double, long long) { return true; });
  ASSERT_TRUE(r.complete);
  EXPECT_GT(r.steps, 100);
  EXPECT_TRUE((r.h.row(0).transpose() == h).all()) << "the layer moved";
  EXPECT_TRUE((r.u.row(0) == 0.0).all());
}

}  // namespace
