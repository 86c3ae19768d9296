// chute_sim: runs a scenario file (TOML) with the NOC Savage-Hutter solver and writes HDF5.
//   chute_sim run SCENARIO.toml -o OUT.h5 [--set key=value ...] [--quiet]
//   chute_sim check SCENARIO.toml [--set key=value ...] [--print]
//   chute_sim bench [SCENARIO.toml] [--set key=value ...] [--repeat N]
// Exit status: 0 success, 1 the run or the output failed, 2 the command line or the scenario is wrong.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "chute/chute.hpp"
#include "chute/io/hdf5.hpp"
#include "chute/io/scenario_toml.hpp"

namespace {

using Clock = std::chrono::steady_clock;

chute::Scenario read_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return path.empty() ? chute::parse_scenario("", "<defaults>", overrides) : chute::load_scenario(path, overrides);
}

/// A one-line progress report on stderr, redrawn at most five times a second.
struct Progress {
  bool enabled;
  double t_end;
  Clock::time_point last = Clock::now();
  bool operator()(double t, long long steps) {
    if (enabled && Clock::now() - last > std::chrono::milliseconds(200)) {
      last = Clock::now();
      std::fprintf(stderr, "\rt = %8.4f / %g s  %3.0f%%  %lld steps", t, t_end, 100.0 * t / t_end, steps);
    }
    return true;
  }
  void done() const {
    if (enabled) std::fprintf(stderr, "\r%60s\r", "");
  }
};

int run(const std::string& path, const std::string& out, const std::vector<std::string>& overrides, bool quiet) {
  const chute::Scenario s = read_scenario(path, overrides);
  chute::check_writable(out);  // refuse before spending the run
  chute::Simulation sim(s);
  Progress progress{!quiet && isatty(STDERR_FILENO), s.output.t_end};
  const auto start = Clock::now();
  chute::Result result = chute::simulate(sim, progress);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  progress.done();
  result.scenario_toml = chute::to_toml(s);
  chute::write_result(out, result, CHUTE_VERSION);
  if (!result.complete) {
    std::cerr << "chute_sim: " << path << ": " << result.message << " (output so far in " << out << ", complete = 0)\n";
    return 1;
  }
  if (!quiet)
    std::fprintf(stderr, "%s: %lld steps x %d cells in %.2f s (%.1f M cell-steps/s) -> %s\n", path.c_str(),
                 result.steps, s.numerics.cells, seconds, result.steps * double(s.numerics.cells) / seconds / 1e6,
                 out.c_str());
  return 0;
}

int check(const std::string& path, const std::vector<std::string>& overrides, bool print) {
  const chute::Scenario s = read_scenario(path, overrides);
  if (print)
    std::cout << chute::to_toml(s);
  else
    std::cout << path << ": ok (" << s.numerics.cells << " cells, " << s.numerics.limiter << ", t_end = " << s.output.t_end
              << " s)\n";
  return 0;
}

/// Runs the scenario `repeat` times and reports the median wall and CPU times and cell-steps per second.
int bench(const std::string& path, const std::vector<std::string>& overrides, int repeat) {
  const chute::Scenario s = read_scenario(path, overrides);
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

int main(int argc, char** argv) {
  CLI::App app{"chute_sim " CHUTE_VERSION ": granular chute flows (Savage-Hutter equations, NOC scheme)"};
  app.set_version_flag("--version", "chute_sim " CHUTE_VERSION);
  app.require_subcommand(1);
  std::string path, out;
  std::vector<std::string> overrides;
  bool quiet = false, print = false;
  int repeat = 5;
  const auto add_set = [&](CLI::App* cmd) {
    cmd->add_option("--set", overrides, "override a scenario key: key=value (value in TOML syntax)")->take_all();
  };

  CLI::App* run_cmd = app.add_subcommand("run", "run a scenario and write HDF5");
  run_cmd->add_option("scenario", path, "scenario file (TOML)")->required();
  run_cmd->add_option("-o,--output", out, "output file (HDF5)")->required();
  run_cmd->add_flag("-q,--quiet", quiet, "no progress line or summary");
  add_set(run_cmd);

  CLI::App* check_cmd = app.add_subcommand("check", "validate a scenario without running it");
  check_cmd->add_option("scenario", path, "scenario file (TOML)")->required();
  check_cmd->add_flag("--print", print, "print the scenario with every value, defaults included");
  add_set(check_cmd);

  CLI::App* bench_cmd = app.add_subcommand("bench", "time a scenario (default: the paper's benchmark)");
  bench_cmd->add_option("scenario", path, "scenario file (TOML); omitted: the built-in defaults");
  bench_cmd->add_option("--repeat", repeat, "runs to take the median of")->check(CLI::Range(1, 1000));
  add_set(bench_cmd);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*run_cmd) return run(path, out, overrides, quiet);
    if (*check_cmd) return check(path, overrides, print);
    if (*bench_cmd) return bench(path, overrides, repeat);
  } catch (const chute::ScenarioError& e) {
    std::cerr << "chute_sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "chute_sim: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
