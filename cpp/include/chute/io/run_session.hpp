/// The run session, one for chute_sim, `chute run` and chute.run / chute.resume: a run opened from t = 0
/// or resumed from a checkpoint (read once), checked against its files before it starts, run with
/// periodic checkpoints and a stop request, and its output written (restartable when it was stopped).
/// The front end says how a stop is requested and heard of (RunHooks); io/run_command.hpp is the
/// command line's front end (stop signals, progress line, messages).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "chute/checkpoint.hpp"
#include "chute/driver.hpp"
#include "chute/initial_state.hpp"
#include "chute/io/hdf5.hpp"
#include "chute/io/provenance.hpp"
#include "chute/io/scenario_toml.hpp"
#include "chute/resources.hpp"
#include "chute/result.hpp"
#include "chute/simulation.hpp"

namespace chute {

/// How a front end takes part in a run. Every hook may be left empty.
struct RunHooks {
  /// Called after every time step, (simulated time s, steps so far): false stops the run.
  std::function<bool(double, long long)> proceed;
  /// Runs one file write of the run (a checkpoint, the output), e.g. with the stop signals held.
  std::function<void(const std::function<void()>&)> writing;
  /// Hears of the first checkpoint that cannot be written; the run goes on, later failures are not reported.
  std::function<void(const std::string&)> checkpoint_failed;
  /// After `proceed` stopped the run: the signal that asked for it ("SIGINT", "SIGTERM", "SIGHUP"), or "".
  std::function<std::string()> stopped_by;
};

class RunSession {
 public:
  /// A run of s from t = 0, or from the cell arrays h (m), u (m/s) if given; `source` and `overrides`
  /// name the scenario in messages. Refuses, before anything is allocated or run, a run this machine
  /// cannot hold or initial arrays that do not fit (ScenarioError), and files it may not write (OutputError).
  RunSession(const Scenario& s, const std::string& source, const std::vector<Override>& overrides, RunFiles files,
             const Eigen::ArrayXd* h = nullptr, const Eigen::ArrayXd* u = nullptr)
      : scenario_(s), files_(std::move(files)) {
    check_memory(s, source, overrides);
    check_files();
    if (h && u) {
      try {
        simulation_ = std::make_unique<Simulation>(s, initial_state(s, *h, *u));
      } catch (const std::invalid_argument& e) {  // wrong length, NaN, h < 0
        throw ScenarioError(e.what());
      }
    } else {
      simulation_ = std::make_unique<Simulation>(s);
    }
    start_.result.provenance = segment_provenance({}, false);
  }

  /// Continues the run saved in files.restart (a checkpoint, or the output of an interrupted run),
  /// reading it once; files.scenario, if given, must hold the same scenario (ScenarioError). A file
  /// without a state that fits its scenario is an OutputError "cannot continue from ...".
  static RunSession resume(RunFiles files) { return RunSession(std::move(files)); }

  const Scenario& scenario() const { return scenario_; }
  const Simulation& simulation() const { return *simulation_; }
  /// Why the continued run may differ from the uninterrupted one in its last bits (another build
  /// computed the checkpoint), or "" (a new run, or the same build).
  const std::string& other_build_warning() const { return other_build_; }

  /// Runs (once) to output.t_end or until hooks.proceed stops it, writing checkpoints as
  /// output.checkpoint_interval and output.checkpoint_steps say. Then writes the result to files.output
  /// (if given): with the state to continue from when stopped; when complete, the checkpoint is removed
  /// if this run wrote it. Without an output, a stopped run writes one more checkpoint. A stop by a
  /// signal says so in the message: "interrupted by SIGINT at t = 1.2 s". Returns the result
  /// (incomplete after a fault or a stop).
  Result run(const RunHooks& hooks) {
    const Output& out = scenario_.output;
    const auto written = [&](const std::function<void()>& write) { hooks.writing ? hooks.writing(write) : write(); };
    bool failed = false;  // a checkpoint that cannot be written costs the checkpoint, not the run
    const auto write_checkpoint = [&](const Result& so_far, const ResumeState& resume) {
      written([&] {
        try {
          checkpoint_.write(so_far, resume);
        } catch (const OutputError& e) {
          if (!std::exchange(failed, true) && hooks.checkpoint_failed) hooks.checkpoint_failed(e.what());
        }
      });
    };
    Checkpoints checkpoints;
    if (!files_.checkpoint.empty()) checkpoints = Checkpoints::from(out, write_checkpoint);
    bool stopped = false;
    const auto proceed = [&](double t, long long steps) {
      stopped = hooks.proceed && !hooks.proceed(t, steps);
      return !stopped;
    };
    start_.result.scenario_toml = to_toml(scenario_);  // carried into every checkpoint and the result
    Result result = simulate(*simulation_, proceed, checkpoints, std::move(start_.result));
    result.provenance.finished = utc_now();
    const std::string signal = stopped && hooks.stopped_by ? hooks.stopped_by() : "";
    if (!signal.empty())
      result.message = "interrupted by " + signal + " at t = " + time_text(simulation_->time()) + " s";
    const ResumeState resume = simulation_->resume_state();
    if (!files_.output.empty()) {
      written([&] { write_result(files_.output, result, stopped ? &resume : nullptr); });  // stopped: restartable
      if (result.complete) checkpoint_.remove();  // superseded by the complete output
    } else if (stopped && !files_.checkpoint.empty()) {
      write_checkpoint(result, resume);
    }
    return result;
  }

 private:
  explicit RunSession(RunFiles files) : files_(std::move(files)) {
    const std::string& path = files_.restart;
    start_ = read_checkpoint(path);
    scenario_ = parse_scenario(start_.result.scenario_toml, path + " (scenario of the checkpoint)");
    if (!files_.scenario.empty() && to_toml(load_scenario(files_.scenario)) != start_.result.scenario_toml)
      throw ScenarioError(files_.scenario + ": differs from the scenario of the checkpoint " + path +
                          "; allowed: the same scenario, or none");
    check_memory(scenario_, path);
    check_files();
    try {
      check_checkpoint(scenario_, start_);
      simulation_ = std::make_unique<Simulation>(scenario_, start_.resume);
    } catch (const std::invalid_argument& e) {
      throw OutputError("cannot continue from '" + path + "': " + e.what());
    }
    other_build_ = other_build(path, start_.result.provenance);
    start_.result.provenance = segment_provenance(start_.result.provenance, true);
  }

  /// With an output and no periodic checkpoints, the output takes the state on a stop and no checkpoint
  /// is written; then the files are checked (check_run_files) and the checkpoint file is opened.
  void check_files() {
    const bool periodic = scenario_.output.checkpoint_interval > 0 || scenario_.output.checkpoint_steps > 0;
    if (!files_.output.empty() && !periodic) files_.checkpoint.clear();
    check_run_files(files_);
    checkpoint_ = CheckpointFile(files_.checkpoint, files_.restart);
  }

  Scenario scenario_;
  RunFiles files_;
  Checkpoint start_;  // the result so far (empty for a new run) and the state it continues from
  std::unique_ptr<Simulation> simulation_;
  CheckpointFile checkpoint_;
  std::string other_build_;
};

}  // namespace chute
