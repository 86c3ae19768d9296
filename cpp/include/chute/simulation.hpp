/// The time loop: adaptive steps from the CFL condition dt = C dx / max(|u| + sqrt(beta h)), landing
/// exactly on the requested output times, the silo gate and the two ends, and observers that receive
/// snapshots and series rows (the scheme itself never writes anything).
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "chute/boundary.hpp"
#include "chute/central_scheme.hpp"
#include "chute/diagnostics.hpp"
#include "chute/limiters.hpp"
#include "chute/materials.hpp"
#include "chute/result.hpp"
#include "chute/savage_hutter.hpp"
#include "chute/scenario.hpp"

namespace chute {

/// A fault of the numerical solution (NaN, collapsing time step): the run stops, output so far is kept.
struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One row of the series group.
struct Sample {
  double time = 0.0;
  double released = 0.0;  // m^3 through the gate
  double outflow = 0.0;   // m^3 through outflow ends
  Diagnostics diagnostics;
};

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
    w.u[i] = h > s.numerics.dry_depth ? u : 0.0;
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
  w.u.segment(State::ghosts, n) = (h > s.numerics.dry_depth).select(u, 0.0);
  w.momentum() = w.depth() * w.u.segment(State::ghosts, n);
  return w;
}

class Simulation {
 public:
  explicit Simulation(const Scenario& s) : Simulation(s, initial_state(s)) {}
  Simulation(const Scenario& s, State initial)
      : scenario_(s), physics_(SavageHutter::from(s)), state_(std::move(initial)), gate_(s.inflow, s.channel.width),
        gauge_{s.channel.width, s.output.front_depth, s.material.density, physics_.k_passive * physics_.g_normal,
               s.boundary.downstream == BoundaryKind::wall},
        tracers_(release_volumes(s), s.numerics.cells) {}

  /// Runs from t = 0 to output.t_end. The observer provides
  ///   void snapshot(double t, const State&, const MaterialTracers&);   at t = 0 if requested, each
  ///                                            output time and t_end
  ///   void sample(const Sample&);              every output.series_interval (and at 0 and t_end)
  ///   bool proceed(double t, long long steps); after every step; false stops the run
  /// Returns true when t_end was reached.
  template <class Observer>
  bool run(Observer& observer) {
    bool finished = false;
    with_limiter(scenario_.numerics.limiter, [&](auto limiter) {
      CentralScheme<decltype(limiter)> scheme(physics_, state_.cells);
      finished = integrate(scheme, observer);
    });
    return finished;
  }

  const State& state() const { return state_; }
  double time() const { return t_; }
  long long steps() const { return steps_; }
  const SavageHutter& physics() const { return physics_; }
  const Events& events() const { return events_; }  // so far
  const MaterialTracers& tracers() const { return tracers_; }
  const std::vector<MaterialRelease>& materials() const { return scenario_.inflow.materials; }

 private:
  /// m^2 per unit width of each material, in release order.
  static std::vector<double> release_volumes(const Scenario& s) {
    std::vector<double> out;
    for (const auto& m : s.inflow.materials) out.push_back(m.volume * 1e-3 / s.channel.width);
    return out;
  }

  End end_for(BoundaryKind kind, double dt) const {
    switch (kind) {
      case BoundaryKind::inflow: return gate_.end_for_step(t_, dt);
      case BoundaryKind::wall: return {End::Type::wall};
      case BoundaryKind::outflow: return {End::Type::outflow};
    }
    return {};
  }

  /// The impact, checked at t = 0 and after every step (O(1) until it happens).
  void watch_impact() {
    if (std::isnan(events_.impact_time) && front_at_end(state_, gauge_.front_depth))
      events_.impact_time = t_, events_.impact_velocity = impact_velocity(state_);
  }

  /// One series row to the observer. A row is at rest when the gate is closed (or there is none) and
  /// u_mean < output.stop_speed; the stop time is the first row of the last run of rows at rest.
  template <class Observer>
  void send_sample(Observer& observer) {
    const double width = scenario_.channel.width;
    const Diagnostics d = diagnose(state_, gauge_);
    const bool gate_open = scenario_.boundary.upstream == BoundaryKind::inflow && gate_.open();
    const bool at_rest = !gate_open && d.u_mean < scenario_.output.stop_speed;
    if (!at_rest)
      events_.stop_time = undefined;
    else if (std::isnan(events_.stop_time))
      events_.stop_time = t_;
    observer.sample(Sample{t_, gate_.released() * width, outflow_ * width, d});
  }

  template <class Scheme, class Observer>
  bool integrate(Scheme& scheme, Observer& observer) {
    const Output& out = scenario_.output;
    std::vector<double> times = out.times;
    if (times.empty() || times.back() < out.t_end) times.push_back(out.t_end);
    std::size_t next = 0;
    if (times[next] <= 0.0) observer.snapshot(t_, state_, tracers_), ++next;
    watch_impact();
    send_sample(observer);
    double next_sample = out.series_interval;
    const double dx = state_.dx;
    scheme.measure(state_);
    while (next < times.size()) {
      const double target = times[next];
      // the CFL speed includes the gate's state, which enters through the ghost cells
      double speed = scheme.max_speed();
      if (scenario_.boundary.upstream == BoundaryKind::inflow && gate_.open()) {
        const HydrographPoint g = gate_.at(t_);
        speed = std::max(speed, physics_.max_speed(g.depth, g.velocity));
      }
      if (!std::isfinite(speed)) throw NumericalError(fault("a non-finite wave speed"));
      double dt = speed > 0.0 ? scenario_.numerics.cfl * dx / speed : target - t_;
      const bool lands = t_ + dt >= target * (1.0 - 1e-14) || dt >= target - t_;
      if (lands) dt = target - t_;
      if (!(dt > 1e-14 * std::max(1.0, target)) && !lands)
        throw NumericalError(fault("a time step collapsing to " + std::to_string(dt) + " s"));
      const End up = end_for(scenario_.boundary.upstream, dt);
      const End down = end_for(scenario_.boundary.downstream, dt);
      const EndTransfer moved = scheme.step(state_, dt, up, down);
      if (tracers_.active()) tracers_.advance(scheme.interface_flux(), state_.depth(), gate_.released(), dx);
      if (up.type == End::Type::gate) gate_.add_released(moved.upstream);
      if (up.type == End::Type::outflow) outflow_ -= moved.upstream;
      if (down.type == End::Type::outflow) outflow_ -= moved.downstream;
      t_ = lands ? target : t_ + dt;
      ++steps_;
      watch_impact();
      if (lands) observer.snapshot(t_, state_, tracers_), ++next;
      if (t_ >= next_sample || next == times.size()) {
        send_sample(observer);
        while (next_sample <= t_ && out.series_interval > 0.0) next_sample += out.series_interval;
      }
      if (!observer.proceed(t_, steps_)) return false;
    }
    return true;
  }

  std::string fault(const std::string& what) const {
    return "numerical fault at t = " + std::to_string(t_) + " s after " + std::to_string(steps_) + " steps: " + what;
  }

  Scenario scenario_;
  SavageHutter physics_;
  State state_;
  SiloGate gate_;
  Gauge gauge_;
  Events events_;
  MaterialTracers tracers_;  // inactive unless inflow.materials is given
  double t_ = 0.0;
  long long steps_ = 0;
  double outflow_ = 0.0;  // m^2 (per unit width) that left through outflow ends
};

/// Collects snapshots and series into a Result (the observer used by the CLI and the bindings).
struct Recorder {
  Result result;
  std::vector<Eigen::ArrayXd> h, u;

  std::vector<Eigen::ArrayXXd> strata;

  void snapshot(double t, const State& w, const MaterialTracers& tracers) {
    result.time.push_back(t);
    h.emplace_back(w.depth());
    u.emplace_back(w.velocity());
    if (tracers.active()) strata.push_back(tracers.strata());
  }
  void sample(const Sample& s) {
    Series& r = result.series;
    const Diagnostics& d = s.diagnostics;
    r.time.push_back(s.time), r.released.push_back(s.released), r.outflow.push_back(s.outflow);
    r.volume.push_back(d.volume), r.u_max.push_back(d.u_max), r.x_u_max.push_back(d.x_u_max);
    r.u_mean.push_back(d.u_mean), r.h_wall.push_back(d.h_wall), r.front.push_back(d.front);
    r.shock.push_back(d.shock), r.shock_depth.push_back(d.shock_depth);
    r.support.push_back(d.support), r.deposited.push_back(d.deposited);
    r.wall_force.push_back(d.wall_force), r.wall_pressure.push_back(d.wall_pressure);
  }
  bool proceed(double, long long) { return true; }

  Result finish(const Simulation& sim) {
    const int n = sim.state().cells;
    result.x.resize(n);
    for (int j = 0; j < n; ++j) result.x[j] = sim.state().centre(j);
    result.h.resize(static_cast<Eigen::Index>(h.size()), n);
    result.u.resize(static_cast<Eigen::Index>(u.size()), n);
    for (std::size_t k = 0; k < h.size(); ++k) result.h.row(k) = h[k].transpose(), result.u.row(k) = u[k].transpose();
    for (const auto& m : sim.materials()) result.materials.push_back(m.name);
    const auto layers = static_cast<Eigen::Index>(result.materials.size());
    result.strata.resize(static_cast<Eigen::Index>(strata.size()) * layers, n);
    for (std::size_t k = 0; k < strata.size(); ++k) result.strata.middleRows(Eigen::Index(k) * layers, layers) = strata[k];
    result.series.shock_speed = rate(result.series.time, result.series.shock);
    result.events = sim.events();
    result.steps = sim.steps();
    return std::move(result);
  }
};

/// Runs a scenario to t_end and returns everything recorded; a numerical fault gives an incomplete
/// result carrying the message. `progress` (optional) is called after every step; returning false stops.
template <class Progress>
Result simulate(Simulation& sim, Progress&& progress) {
  struct : Recorder {
    std::remove_reference_t<Progress>* p;
    bool proceed(double t, long long steps) { return (*p)(t, steps); }
  } recorder;
  recorder.p = &progress;
  try {
    recorder.result.complete = sim.run(recorder);
    if (!recorder.result.complete) recorder.result.message = "interrupted at t = " + std::to_string(sim.time()) + " s";
  } catch (const NumericalError& e) {
    recorder.result.complete = false;
    recorder.result.message = e.what();
  }
  return recorder.finish(sim);
}

inline Result simulate(const Scenario& s) {
  Simulation sim(s);
  return simulate(sim, [](double, long long) { return true; });
}

}  // namespace chute
