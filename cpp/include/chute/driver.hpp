/// The run driver: a Simulation run to its end with a Recorder, a progress callback that may stop it, and
/// periodic checkpoints; a numerical fault gives the incomplete result so far with the message.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>

#include "chute/recorder.hpp"
#include "chute/result.hpp"
#include "chute/simulation.hpp"

namespace chute {

/// Periodic checkpoints (output.checkpoint_interval, output.checkpoint_steps): `write` receives the
/// result so far (message "checkpoint at t = ...") and the state to continue from. No `write`: none.
struct Checkpoints {
  std::function<void(Result, const ResumeState&)> write;
  double interval = 0.0;  // s of wall-clock time; 0 = never
  long long steps = 0;    // time steps; 0 = never

  static Checkpoints from(const Output& out, std::function<void(Result, const ResumeState&)> write) {
    return {std::move(write), out.checkpoint_interval, out.checkpoint_steps};
  }
};

/// Runs a scenario to t_end (or on from a checkpoint, with `earlier` its result) and returns everything
/// recorded (`earlier.scenario_toml` and `.provenance` are carried into checkpoints and the result); a
/// numerical fault gives an incomplete result carrying the message. `progress` is called after every
/// step; returning false stops the run (the result says "interrupted"). The run session
/// (io/run_session.hpp) adds the files, the stop signals and the provenance.
template <class Progress>
Result simulate(Simulation& sim, Progress&& progress, const Checkpoints& checkpoints = {}, Result earlier = {}) {
  using Clock = std::chrono::steady_clock;
  struct Observer : Recorder {
    using Recorder::Recorder;
    std::remove_reference_t<Progress>* progress;
    const Checkpoints* checkpoints;
    const Simulation* sim;
    Clock::time_point last = Clock::now();
    long long last_steps = 0;
    bool proceed(double t, long long steps) {
      const Checkpoints& c = *checkpoints;
      if (c.write && ((c.steps > 0 && steps - last_steps >= c.steps) ||
                      (c.interval > 0.0 && Clock::now() - last >= std::chrono::duration<double>(c.interval)))) {
        Result r = so_far(*sim);
        r.message = "checkpoint at t = " + time_text(t) + " s";
        c.write(std::move(r), sim->resume_state());
        last = Clock::now(), last_steps = steps;
      }
      return (*progress)(t, steps);
    }
  };
  Observer recorder(std::move(earlier));
  recorder.progress = &progress, recorder.checkpoints = &checkpoints, recorder.sim = &sim;
  recorder.last_steps = sim.steps();
  // a continued run counts one restart more (the build, host and times: io/provenance.hpp)
  long long& restarts = recorder.result.provenance.restarts;
  restarts = recorder.result.series.time.empty() ? 0 : restarts + 1;
  recorder.result.message.clear();  // of the checkpoint
  try {
    recorder.result.complete = sim.run(recorder);
    if (!recorder.result.complete) recorder.result.message = "interrupted at t = " + time_text(sim.time()) + " s";
  } catch (const NumericalError& e) {
    recorder.result.complete = false;
    recorder.result.message = e.what();
  }
  return recorder.so_far(sim);
}

inline Result simulate(const Scenario& s) {
  Simulation sim(s);
  return simulate(sim, [](double, long long) { return true; });
}

}  // namespace chute
