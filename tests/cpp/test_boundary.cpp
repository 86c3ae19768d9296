// Ends of the chute: the silo gate when the flow backs up against it, and the static hold at rest.
#include <gtest/gtest.h>

#include <cmath>

#include "chute/chute.hpp"

namespace {

// On a slope below the bed friction angle the released mass piles up at the gate: the front plate
// must take the pile's pressure (no runaway depth or velocity at the gate, no collapsing step), with
// every inflow model. The flux gate forces all 15 l in; the state and reservoir gates let in what the
// flow takes, never more than the silo holds.
TEST(Gate, FlowBackingUpAgainstTheGateStaysBounded) {
  for (const auto model : {chute::InflowModel::flux, chute::InflowModel::state, chute::InflowModel::reservoir})
    for (const bool net_driving : {true, false}) {
      chute::Scenario s;
      s.channel.slope = 15.0;
      s.physics.net_driving = net_driving;
      s.inflow.model = model;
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
      if (model == chute::InflowModel::flux) {
        EXPECT_NEAR(se.released[last], 0.015, 1e-14);
      } else {
        EXPECT_LE(se.released[last], 0.015 * (1 + 1e-14));
      }
    }
}

// The reservoir's drowned-orifice law: free discharge u_s while the gate is not buried, zero once
// the deposit reaches the silo's material height H, u_s sqrt((H - h_b) / (H - h_s)) between; by
// default H is the head of the free discharge, h_s + u_s^2 / (2 g cos zeta).
TEST(Gate, ReservoirThrottlesTheDischargeAsTheDepositBuriesTheOpening) {
  chute::Inflow inflow;
  inflow.model = chute::InflowModel::reservoir;
  inflow.silo_height = 0.16;
  const chute::SiloGate gate(inflow, 0.1, 6.0);
  const chute::HydrographPoint g{0.0, 0.06, 0.37};
  EXPECT_EQ(gate.discharge_velocity(g, 0.0), 0.37);
  EXPECT_EQ(gate.discharge_velocity(g, 0.06), 0.37);
  EXPECT_NEAR(gate.discharge_velocity(g, 0.11), 0.37 * std::sqrt(0.5), 1e-15);
  EXPECT_EQ(gate.discharge_velocity(g, 0.16), 0.0);
  EXPECT_EQ(gate.discharge_velocity(g, 0.5), 0.0);
  const chute::End buried = gate.end_for_step(0.0, 1e-3, 0.2);
  EXPECT_EQ(buried.type, chute::End::Type::wall);  // nothing flows out of a buried silo
  inflow.silo_height = 0.0;
  const chute::SiloGate torricelli(inflow, 0.1, 6.0);
  const double head = 0.06 + 0.37 * 0.37 / 12.0;
  EXPECT_EQ(torricelli.discharge_velocity(g, 0.0), 0.37);
  EXPECT_NEAR(torricelli.discharge_velocity(g, 0.5 * (0.06 + head)), 0.37 * std::sqrt(0.5), 1e-14);
  EXPECT_EQ(torricelli.discharge_velocity(g, head), 0.0);
}

// The state gate: the flow takes what it will through the opening, and the step that empties the silo
// lets in exactly the rest. On the paper's 50 deg chute the thin, fast stream draws more than
// h_s u_s through the gate, so the 15 l have entered before the nominal 6.76 s, and the excess grows
// with the opening faster than linearly (the paper, sec. IV D: the deposited mass "seems to diverge").
TEST(Gate, StateGateDeliversWhatTheFlowDrawsAndExactlyTheSilo) {
  std::vector<double> excess;
  for (const double depth : {0.04, 0.06, 0.10}) {
    chute::Scenario s;
    s.inflow.model = chute::InflowModel::state;
    s.inflow.depth = depth;
    s.numerics.cells = 400;
    s.output.t_end = 10.0;
    s.output.times = {10.0};
    s.output.series_interval = 0.01;
    const chute::Result r = chute::simulate(s);
    ASSERT_TRUE(r.complete) << r.message;
    const auto& se = r.series;
    EXPECT_NEAR(se.released.back(), 0.015, 1e-15) << depth;  // the silo empties exactly
    std::size_t k = 0;
    while (se.time[k] < 2.0) ++k;
    const double nominal = depth * 0.37 * se.time[k] * s.channel.width;  // h_s u_s t
    excess.push_back(se.released[k] / nominal - 1.0);
    EXPECT_GT(excess.back(), 0.0) << depth;
  }
  // measured (400 cells, t = 2 s): see docs/physics.md, "The silo gate"
  EXPECT_GT(excess[1], excess[0]);
  EXPECT_GT(excess[2], excess[1]);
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
  const auto sh = chute::physics_of(s);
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
