// chute_sim: runs a scenario file (TOML) with the NOC Savage-Hutter solver and writes HDF5.
//   chute_sim run SCENARIO.toml -o OUT.h5 [--set key=value ...] [--checkpoint FILE] [--quiet]
//   chute_sim run --restart CHECKPOINT.h5 -o OUT.h5 [--checkpoint FILE] [--quiet]
//   chute_sim check SCENARIO.toml [--set key=value ...] [--print]
//   chute_sim bench [SCENARIO.toml] [--set key=value ...] [--repeat N]
//   chute_sim keys [KEY ...]
//   chute_sim sweep SWEEP.toml --member K -o DIR [--quiet]   (one member of a sweep file: DIR/member-K.h5)
//   chute_sim sweep SWEEP.toml --count                       (how many members it has)
// Exit status: 0 success, 1 the run or the output failed, 2 the command line or the scenario is wrong;
// on SIGINT, SIGTERM or SIGHUP the output so far is written (complete = 0, restartable) and the process
// then ends by the same signal, as the shell expects.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "chute/chute.hpp"
#include "chute/io/hdf5.hpp"
#include "chute/io/scenario_toml.hpp"
#include "chute/io/sweep_toml.hpp"
#include "chute/progress.hpp"

namespace {

using Clock = std::chrono::steady_clock;

chute::Scenario read_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return path.empty() ? chute::parse_scenario("", "<defaults>", overrides) : chute::load_scenario(path, overrides);
}

/// The signals that stop a run as Ctrl-C does: the terminal's, a batch system's time limit, a closed session.
constexpr int stop_signals[] = {SIGINT, SIGTERM, SIGHUP};

const char* signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP"; }

/// The signal that asked the run to stop, or 0. The first one stops the run after the current step;
/// the handler then resets, so that a second one ends the process at once.
volatile std::sig_atomic_t stop_signal = 0;

extern "C" void request_stop(int sig) { stop_signal = sig; }

void catch_stop_signals() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (int sig : stop_signals) sigaction(sig, &action, nullptr);
}

/// Holds the stop signals while a file is written, so that no signal can leave it half done.
class BlockStopSignals {
 public:
  BlockStopSignals() {
    sigemptyset(&set_);
    for (int sig : stop_signals) sigaddset(&set_, sig);
    sigprocmask(SIG_BLOCK, &set_, &old_);
  }
  ~BlockStopSignals() { sigprocmask(SIG_SETMASK, &old_, nullptr); }
  BlockStopSignals(const BlockStopSignals&) = delete;
  BlockStopSignals& operator=(const BlockStopSignals&) = delete;

 private:
  sigset_t set_, old_;
};

/// A one-line progress report on stderr (progress.hpp), redrawn at most five times a second; stops the
/// run when a stop signal has arrived.
struct Progress {
  bool enabled;
  double t_end, t_start;
  Clock::time_point start = Clock::now(), last = start;
  bool operator()(double t, long long steps) {
    if (enabled && Clock::now() - last > std::chrono::milliseconds(200)) {
      last = Clock::now();
      const double elapsed = std::chrono::duration<double>(last - start).count();
      std::fprintf(stderr, "\r%s\x1b[K", chute::progress_text(t, t_end, steps, elapsed, t_start).c_str());
    }
    return stop_signal == 0;
  }
  void done() const {
    if (enabled) std::fprintf(stderr, "\r\x1b[K");
  }
};

/// "out/run.h5" -> "out/run.checkpoint.h5".
std::string default_checkpoint(const std::string& out) {
  std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + ".checkpoint.h5")).string();
}

struct RunOptions {
  std::string scenario, out, restart, checkpoint;
  std::vector<std::string> overrides;
  bool quiet = false;
};

int run(RunOptions o) {
  chute::Checkpoint start;
  chute::Scenario s;
  std::string source = o.scenario;
  if (o.restart.empty()) {
    s = read_scenario(o.scenario, o.overrides);
  } else {
    if (!o.overrides.empty())
      throw chute::ScenarioError("--set " + o.overrides.front() + ": not allowed with --restart, which continues the "
                                 "checkpoint's scenario unchanged");
    start = chute::read_checkpoint(o.restart);
    s = chute::parse_scenario(start.result.scenario_toml, o.restart + " (scenario of the checkpoint)");
    if (!o.scenario.empty() && chute::to_toml(read_scenario(o.scenario, {})) != start.result.scenario_toml)
      throw chute::ScenarioError(o.scenario + ": differs from the scenario of the checkpoint " + o.restart +
                                 "; allowed: the same scenario, or none");
    source = o.restart;
    const chute::Provenance now = chute::this_build(), then = start.result.provenance;
    if (then.git_revision != now.git_revision || then.compiler != now.compiler || then.build_type != now.build_type)
      std::cerr << "chute_sim: warning: " << o.restart << " was computed by build " << then.git_revision << " ("
                << then.compiler << ", " << then.build_type << "), this is " << now.git_revision << " (" << now.compiler
                << ", " << now.build_type << "): the continued run is bitwise the uninterrupted one only for the same "
                << "source and flags\n";
  }
  chute::check_memory(s, source.empty() ? "<defaults>" : source, o.overrides);  // before allocating the grid
  if (o.checkpoint.empty()) o.checkpoint = default_checkpoint(o.out);
  if (chute::files::same_file(o.checkpoint, o.out))
    throw CLI::ValidationError("--checkpoint", o.checkpoint + " is the output file; allowed: another file");
  const bool checkpoints = s.output.checkpoint_interval > 0 || s.output.checkpoint_steps > 0;
  // refused before spending the run: what cannot be written, what the run reads, what is not ours
  chute::check_run_files({o.out, checkpoints ? o.checkpoint : "", o.scenario, o.restart});

  const auto make_simulation = [&] {
    if (o.restart.empty()) return chute::Simulation(s);
    try {
      chute::check_checkpoint(s, start);
      return chute::Simulation(s, start.resume);
    } catch (const std::invalid_argument& e) {
      throw chute::OutputError("cannot continue from '" + o.restart + "': " + e.what());
    }
  };
  chute::Simulation sim = make_simulation();
  chute::CheckpointFile checkpoint(o.checkpoint, o.restart);
  bool warned = false;
  // a checkpoint that cannot be written costs the checkpoint, not the run (said once, not at every one)
  const auto write_checkpoint = [&](chute::Result so_far, const chute::ResumeState& resume) {
    BlockStopSignals hold;
    try {
      checkpoint.write(so_far, resume);
    } catch (const chute::OutputError& e) {
      if (!std::exchange(warned, true))
        std::cerr << "chute_sim: warning: " << e.what() << " (the run goes on; later failures are not reported)\n";
    }
  };
  Progress progress{!o.quiet && isatty(STDERR_FILENO), s.output.t_end, sim.time()};
  catch_stop_signals();
  const auto clock = Clock::now();
  start.result.scenario_toml = chute::to_toml(s);  // carried into every checkpoint and the result
  chute::Result result = chute::simulate(sim, progress, chute::Checkpoints::from(s.output, write_checkpoint),
                                         std::move(start.result));
  const double seconds = std::chrono::duration<double>(Clock::now() - clock).count();
  progress.done();
  // interrupted: stopped by a signal, not by a fault, before the end (a signal after the last step changes nothing)
  const int sig = !result.complete && result.message.rfind("interrupted", 0) == 0 ? int(stop_signal) : 0;
  if (sig != 0)
    result.message = std::string("interrupted by ") + signal_name(sig) + " at t = " + chute::time_text(sim.time()) + " s";
  {
    BlockStopSignals hold;
    const chute::ResumeState resume = sim.resume_state();
    chute::write_result(o.out, result, sig != 0 ? &resume : nullptr);  // an interrupted run can be continued
  }
  if (result.complete) checkpoint.remove();  // superseded by the complete output, if this run wrote it
  if (!result.complete) {
    std::cerr << "chute_sim: " << source << ": " << result.message << " (output so far in " << o.out
              << ", complete = 0" << (sig != 0 ? "; continue with --restart " + o.out : std::string()) << ")\n";
    if (sig != 0) {
      signal(sig, SIG_DFL);
      raise(sig);  // the conventional status: terminated by the signal
    }
    return 1;
  }
  if (!o.quiet) std::cerr << chute::run_summary(source, result.steps, s.numerics.cells, seconds, o.out) << "\n";
  return 0;
}

int check(const std::string& path, const std::vector<std::string>& overrides, bool print) {
  const chute::Scenario s = read_scenario(path, overrides);
  chute::check_memory(s, path.empty() ? "<defaults>" : path, overrides);  // refuse a grid this machine cannot hold
  if (print)
    std::cout << chute::to_toml(s);
  else
    std::cout << path << ": ok (" << s.numerics.cells << " cells, " << s.numerics.limiter << ", t_end = " << s.output.t_end
              << " s)\n";
  return 0;
}

/// The scenario keys: every key as a Markdown table, or the named ones with their default, unit, what
/// is allowed and what they mean (an unknown key is a ScenarioError naming the closest).
int keys(const std::vector<std::string>& names) {
  if (names.empty()) std::cout << chute::key_table_markdown();
  for (const auto& name : names) std::cout << chute::key_text(chute::describe_key(name));
  return 0;
}

/// Runs the scenario `repeat` times and reports the median wall and CPU times and cell-steps per second.
int bench(const std::string& path, const std::vector<std::string>& overrides, int repeat) {
  const chute::Scenario s = read_scenario(path, overrides);
  chute::check_memory(s, path.empty() ? "<defaults>" : path, overrides);  // refuse a grid this machine cannot hold
  std::vector<double> seconds, cpu;
  long long steps = 0;
  for (int r = 0; r < repeat; ++r) {
    chute::Simulation sim(s);
    const auto start = Clock::now();
    const std::clock_t cpu_start = std::clock();  // process CPU time: robust on a shared machine
    const chute::Result result = chute::simulate(sim, [](double, long long) { return true; });
    cpu.push_back(double(std::clock() - cpu_start) / CLOCKS_PER_SEC);
    seconds.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    steps = result.steps;
  }
  std::sort(seconds.begin(), seconds.end());
  std::sort(cpu.begin(), cpu.end());
  const double median = seconds[seconds.size() / 2], cpu_median = cpu[cpu.size() / 2];
  const double cell_steps = double(steps) * s.numerics.cells;
  std::printf("scenario      %s\nlimiter       %s\ncells         %d\nsteps         %lld\ncell-steps    %.3e\n",
              path.empty() ? "<defaults>" : path.c_str(), s.numerics.limiter.c_str(), s.numerics.cells, steps, cell_steps);
  std::printf("wall time     median %.3f s of %d runs (min %.3f, max %.3f)\nthroughput    %.1f M cell-steps/s (median)\n",
              median, repeat, seconds.front(), seconds.back(), cell_steps / median / 1e6);
  std::printf("cpu time      median %.3f s of %d runs (min %.3f, max %.3f)\ncpu rate      %.1f M cell-steps per CPU second\n",
              cpu_median, repeat, cpu.front(), cpu.back(), cell_steps / cpu_median / 1e6);
  return 0;
}

}  // namespace

/// DIR/member-K.h5, K zero-padded to the digits of the last member so that the files sort in order.
std::string member_file(const std::string& dir, std::size_t k, std::size_t members) {
  const std::size_t width = std::to_string(members - 1).size();
  std::string index = std::to_string(k);
  index.insert(0, width - index.size(), '0');
  return (std::filesystem::path(dir) / ("member-" + index + ".h5")).string();
}

/// One member of a sweep file (chute/io/sweep_toml.hpp), run as `chute_sim run` runs a scenario, into
/// DIR/member-K.h5 (DIR is made if missing); `chute gather` assembles the members' files.
int sweep(const std::string& path, long long member, bool count, const std::string& dir, bool quiet) {
  const chute::SweepPlan plan = chute::read_sweep(path);
  if (count) {
    std::cout << plan.members.size() << "\n";
    return 0;
  }
  if (member < 0) throw CLI::RequiredError("--member (or --count)");
  if (dir.empty()) throw CLI::RequiredError("-o,--output (the folder for the members' files)");
  const auto k = static_cast<std::size_t>(member);
  chute::sweep_member(plan, k);  // the member's own errors, naming the sweep file and the member
  std::error_code error;
  std::filesystem::create_directory(dir, error);  // several members may start at once: EEXIST is no error
  if (!std::filesystem::is_directory(dir))
    throw std::runtime_error("cannot write into '" + dir + "': " + (error ? error.message() : "it is not a folder"));
  RunOptions o;
  o.scenario = plan.scenario;
  o.out = member_file(dir, k, plan.members.size());
  for (const auto& given : plan.overrides(k)) o.overrides.push_back(given.item);
  o.quiet = quiet;
  return run(o);
}

int main(int argc, char** argv) {
  std::signal(SIGXFSZ, SIG_IGN);  // past ulimit -f a write fails with EFBIG (an error message), not the process
  CLI::App app{"chute_sim " CHUTE_VERSION ": granular chute flows (Savage-Hutter equations, NOC scheme)"};
  app.set_version_flag("--version", "chute_sim " CHUTE_VERSION);
  app.require_subcommand(1);
  std::string path;
  std::vector<std::string> overrides;
  RunOptions run_options;
  bool print = false;
  int repeat = 5;
  const auto add_set = [&](CLI::App* cmd) {
    cmd->add_option("--set", overrides, "override a scenario key: key=value (value in TOML syntax); repeatable")
        ->allow_extra_args(false)
        ->take_all();
  };

  CLI::App* run_cmd = app.add_subcommand("run", "run a scenario and write HDF5");
  RunOptions& ro = run_options;
  run_cmd->add_option("scenario", ro.scenario, "scenario file (TOML); with --restart optional, must then match");
  run_cmd->add_option("-o,--output", ro.out, "output file (HDF5)")->required();
  run_cmd->add_option("--restart", ro.restart, "continue from a checkpoint or the output of an interrupted run");
  run_cmd->add_option("--checkpoint", ro.checkpoint,
                      "checkpoint file, written every output.checkpoint_interval s / checkpoint_steps steps "
                      "(default: OUTPUT with .checkpoint.h5; removed when the run completes)");
  run_cmd->add_flag("-q,--quiet", ro.quiet, "no progress line or summary");
  run_cmd->add_option("--set", ro.overrides, "override a scenario key: key=value (value in TOML syntax); repeatable")
      ->allow_extra_args(false)
      ->take_all();

  CLI::App* check_cmd = app.add_subcommand("check", "validate a scenario without running it");
  check_cmd->add_option("scenario", path, "scenario file (TOML)")->required();
  check_cmd->add_flag("--print", print, "print the scenario with every value, defaults included");
  add_set(check_cmd);

  CLI::App* bench_cmd = app.add_subcommand("bench", "time a scenario (default: the paper's benchmark)");
  bench_cmd->add_option("scenario", path, "scenario file (TOML); omitted: the built-in defaults");
  bench_cmd->add_option("--repeat", repeat, "runs to take the median of")->check(CLI::Range(1, 1000));
  add_set(bench_cmd);

  std::vector<std::string> key_names;
  CLI::App* keys_cmd = app.add_subcommand("keys", "the scenario keys: default, unit, allowed values, meaning");
  keys_cmd->add_option("key", key_names, "dotted keys to describe (default: every key, as a Markdown table)");

  std::string sweep_file, sweep_dir;
  long long member = -1;
  bool count = false, sweep_quiet = false;
  CLI::App* sweep_cmd = app.add_subcommand("sweep", "run one member of a sweep file (for job arrays)");
  sweep_cmd->add_option("sweep", sweep_file, "sweep file (TOML: scenario, [vary] or [[member]])")->required();
  sweep_cmd->add_option("--member", member, "the member to run, from 0 (e.g. $SLURM_ARRAY_TASK_ID)")
      ->check(CLI::NonNegativeNumber);
  sweep_cmd->add_flag("--count", count, "print the number of members and exit");
  sweep_cmd->add_option("-o,--output", sweep_dir, "folder for the member's file member-K.h5");
  sweep_cmd->add_flag("-q,--quiet", sweep_quiet, "no progress line or summary");

  // --help and --version print as CLI11 prints them; a usage error is one line, status 2
  const auto usage_error = [&](const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "chute_sim: " << chute::scenario_io::one_line(e.what()) << " (see chute_sim --help)\n";
    return 2;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return usage_error(e);
  }
  try {
    if (*run_cmd) {
      if (ro.scenario.empty() && ro.restart.empty()) throw CLI::RequiredError("scenario (or --restart)");
      if (ro.out.empty()) throw CLI::ValidationError("-o,--output", "the file name is empty");
      return run(ro);
    }
    if (*check_cmd) return check(path, overrides, print);
    if (*bench_cmd) return bench(path, overrides, repeat);
    if (*keys_cmd) return keys(key_names);
    if (*sweep_cmd) return sweep(sweep_file, member, count, sweep_dir, sweep_quiet);
  } catch (const CLI::ParseError& e) {
    return usage_error(e);
  } catch (const chute::ScenarioError& e) {
    std::cerr << "chute_sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "chute_sim: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
