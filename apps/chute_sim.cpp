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
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "chute/chute.hpp"
#include "chute/io/run_command.hpp"
#include "chute/io/scenario_toml.hpp"
#include "chute/io/sweep_toml.hpp"

namespace {

using Clock = std::chrono::steady_clock;

chute::Scenario read_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return path.empty() ? chute::parse_scenario("", "<defaults>", overrides) : chute::load_scenario(path, overrides);
}

int check(const std::string& path, const std::vector<std::string>& overrides, bool print) {
  const chute::Scenario s = read_scenario(path, overrides);
  chute::check_memory(s, path.empty() ? "<defaults>" : path, overrides);  // refuse a grid this machine cannot hold
  if (print)
    std::cout << chute::to_toml(s);
  else
    std::cout << path << ": ok (" << s.numerics.cells << " cells, " << s.numerics.limiter
              << ", t_end = " << s.output.t_end << " s)\n";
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
              path.empty() ? "<defaults>" : path.c_str(), s.numerics.limiter.c_str(), s.numerics.cells, steps,
              cell_steps);
  std::printf(
      "wall time     median %.3f s of %d runs (min %.3f, max %.3f)\nthroughput    %.1f M cell-steps/s (median)\n",
      median, repeat, seconds.front(), seconds.back(), cell_steps / median / 1e6);
  std::printf(
      "cpu time      median %.3f s of %d runs (min %.3f, max %.3f)\ncpu rate      %.1f M cell-steps per CPU second\n",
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
  chute::RunCommand o;
  o.scenario = plan.scenario;
  o.output = member_file(dir, k, plan.members.size());
  for (const auto& given : plan.overrides(k)) o.overrides.push_back(given.item);
  o.quiet = quiet;
  const chute::CommandEnd end =
      chute::run_command(o, "chute_sim", [](const std::string& text) { std::fputs(text.c_str(), stderr); });
  if (end.signal != 0) chute::end_by_signal(end.signal);
  return end.status;
}

int main(int argc, char** argv) {
  std::signal(SIGXFSZ, SIG_IGN);  // past ulimit -f a write fails with EFBIG (an error message), not the process
  CLI::App app{"chute_sim " CHUTE_VERSION ": granular chute flows (Savage-Hutter equations, NOC scheme)"};
  app.set_version_flag("--version", "chute_sim " CHUTE_VERSION);
  app.require_subcommand(1);
  std::string path;
  std::vector<std::string> overrides;
  chute::RunCommand run_options;
  bool print = false;
  int repeat = 5;
  const auto add_set = [&](CLI::App* cmd) {
    cmd->add_option("--set", overrides, "override a scenario key: key=value (value in TOML syntax); repeatable")
        ->allow_extra_args(false)
        ->take_all();
  };

  CLI::App* run_cmd = app.add_subcommand("run", "run a scenario and write HDF5");
  chute::RunCommand& ro = run_options;
  run_cmd->add_option("scenario", ro.scenario, "scenario file (TOML); with --restart optional, must then match");
  run_cmd->add_option("-o,--output", ro.output, "output file (HDF5)")->required();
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
    if (*run_cmd) {  // io/run_command.hpp, as `chute run`
      const chute::CommandEnd end =
          chute::run_command(ro, "chute_sim", [](const std::string& text) { std::fputs(text.c_str(), stderr); });
      if (end.signal != 0) chute::end_by_signal(end.signal);  // the conventional status: ended by the signal
      return end.status;
    }
    if (*check_cmd) return check(path, overrides, print);
    if (*bench_cmd) return bench(path, overrides, repeat);
    if (*keys_cmd) return keys(key_names);
    if (*sweep_cmd) return sweep(sweep_file, member, count, sweep_dir, sweep_quiet);
  } catch (const CLI::ParseError& e) {
    return usage_error(e);
  } catch (const chute::UsageError& e) {
    std::cerr << "chute_sim: " << e.what() << " (see chute_sim --help)\n";
    return 2;
  } catch (const chute::ScenarioError& e) {
    std::cerr << "chute_sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "chute_sim: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
