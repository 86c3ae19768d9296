/// The `run` command of both command lines, `chute_sim run` and `chute run`: a run session
/// (io/run_session.hpp) with the stop signals SIGINT, SIGTERM and SIGHUP, a progress line on a
/// terminal, and the messages a run ends with. The two programs differ only in the messages' prefix.
#pragma once

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "chute/io/files.hpp"
#include "chute/io/run_session.hpp"
#include "chute/io/scenario_toml.hpp"
#include "chute/progress.hpp"

namespace chute {

/// A command line that cannot be carried out as given (exit status 2), such as a checkpoint that is
/// the output file.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// The signals that stop a run as Ctrl-C does: the terminal's, a batch system's time limit, a closed
/// session. While a StopSignals lives, the first one asks the run to stop after the current step (its
/// handler then resets, so that a second one ends the process at once); the handlers it replaced are
/// put back when it ends, so that an embedding process (Python) keeps its own. A signal that comes
/// while a file is written (Hold) waits for the write and is then taken: none is ever lost.
class StopSignals {
 public:
  static constexpr int stopping[] = {SIGINT, SIGTERM, SIGHUP};

  StopSignals() {
    received_ = 0;
    struct sigaction action {};
    action.sa_handler = request_stop;
    action.sa_flags = SA_RESETHAND;
    sigemptyset(&action.sa_mask);
    for (std::size_t k = 0; k < std::size(stopping); ++k) sigaction(stopping[k], &action, &before_[k]);
  }
  ~StopSignals() {
    for (std::size_t k = 0; k < std::size(stopping); ++k) sigaction(stopping[k], &before_[k], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// The signal that asked the run to stop, or 0. Also after the StopSignals has ended.
  static int received() { return received_; }
  static const char* name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP"; }

  /// Holds the stop signals while a file is written, so that none can leave it half done.
  class Hold {
   public:
    Hold() {
      sigemptyset(&set_);
      for (int sig : stopping) sigaddset(&set_, sig);
      pthread_sigmask(SIG_BLOCK, &set_, &old_);
    }
    ~Hold() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }  // a signal held meanwhile is taken here
    Hold(const Hold&) = delete;
    Hold& operator=(const Hold&) = delete;

   private:
    sigset_t set_, old_;
  };

 private:
  static void request_stop(int sig) {
    if (received_ == 0) received_ = sig;
  }
  static inline volatile std::sig_atomic_t received_ = 0;
  struct sigaction before_[std::size(stopping)]{};
};

/// What `run` was asked to do: the command line's arguments.
struct RunCommand {
  std::string scenario;                // scenario file; with restart optional, and then it must match
  std::string output;                  // -o
  std::string restart;                 // --restart: a checkpoint, or the output of an interrupted run
  std::string checkpoint;              // --checkpoint; default OUTPUT with .checkpoint.h5
  std::vector<std::string> overrides;  // --set key=value
  bool quiet = false;                  // -q: no progress line, no summary
};

/// How the command ended: the exit status (0 complete, 1 the run stopped early), and the stop signal
/// the process is to end by, as the shell expects (0: none).
struct CommandEnd {
  int status = 0;
  int signal = 0;
};

/// "out/run.h5" -> "out/run.checkpoint.h5".
inline std::string default_checkpoint(const std::string& output) {
  const std::filesystem::path p(output);
  return (p.parent_path() / (p.stem().string() + ".checkpoint.h5")).string();
}

/// Runs the command; `print` writes text to the standard error (each message one line, "prefix: ...").
/// What is wrong before the run is thrown: UsageError and ScenarioError (exit status 2), OutputError
/// and other exceptions (1). A run stopped by a signal has written its output so far with the state to
/// continue from; a signal that comes after the last step leaves the complete output and is still
/// obeyed. The caller then ends the process by CommandEnd::signal.
inline CommandEnd run_command(RunCommand o, const std::string& prefix,
                              const std::function<void(const std::string&)>& print) {
  if (o.scenario.empty() && o.restart.empty()) throw UsageError("give a scenario file or --restart CHECKPOINT");
  if (o.output.empty()) throw UsageError("-o/--output: the file name is empty");
  if (!o.restart.empty() && !o.overrides.empty())
    throw ScenarioError("--set " + o.overrides.front() +
                        ": not allowed with --restart, which continues the "
                        "checkpoint's scenario unchanged");
  if (o.checkpoint.empty()) o.checkpoint = default_checkpoint(o.output);
  if (files::same_file(o.checkpoint, o.output))
    throw UsageError("--checkpoint " + o.checkpoint + " is the output file; allowed: another file");
  const RunFiles files{o.output, o.checkpoint, o.scenario, o.restart};
  std::vector<Override> given;
  for (const auto& item : o.overrides) given.emplace_back(item);
  RunSession session = o.restart.empty() ? RunSession(load_scenario(o.scenario, o.overrides), o.scenario, given, files)
                                         : RunSession::resume(files);
  const std::string source = o.restart.empty() ? o.scenario : o.restart;
  const auto say = [&](const std::string& line) { print(prefix + ": " + line + "\n"); };
  if (!session.other_build_warning().empty()) say("warning: " + session.other_build_warning());

  using Clock = std::chrono::steady_clock;
  const bool drawn = !o.quiet && isatty(STDERR_FILENO);
  const double t_end = session.scenario().output.t_end, t_start = session.simulation().time();
  const Clock::time_point start = Clock::now();
  Clock::time_point last = start;
  RunHooks hooks;
  hooks.proceed = [&](double t, long long steps) {  // the progress line, redrawn at most five times a second
    if (drawn && Clock::now() - last > std::chrono::milliseconds(200)) {
      last = Clock::now();
      const double elapsed = std::chrono::duration<double>(last - start).count();
      print("\r" + progress_text(t, t_end, steps, elapsed, t_start) + "\x1b[K");
    }
    return StopSignals::received() == 0;
  };
  hooks.writing = [](const std::function<void()>& write) {
    StopSignals::Hold hold;
    write();
  };
  hooks.checkpoint_failed = [&](const std::string& why) {
    say("warning: " + why + " (the run goes on; later failures are not reported)");
  };
  hooks.stopped_by = [] { return std::string(StopSignals::name(StopSignals::received())); };
  Result result;
  {
    StopSignals signals;
    result = session.run(hooks);
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (drawn) print("\r\x1b[K");
  const int sig = StopSignals::received();  // also one that came while the output was written
  if (!result.complete) {
    const bool stopped = result.message.rfind("interrupted by ", 0) == 0;
    say(source + ": " + result.message + " (output so far in " + o.output + ", complete = 0" +
        (stopped ? "; continue with --restart " + o.output : std::string()) + ")");
    return {1, sig};
  }
  if (sig != 0) {  // after the last step: the output is complete, and the request to stop still holds
    say(source + ": " + StopSignals::name(sig) + " after the run completed (output complete in " + o.output + ")");
    return {1, sig};
  }
  if (!o.quiet) print(run_summary(source, result.steps, session.scenario().numerics.cells, seconds, o.output) + "\n");
  return {0, 0};
}

/// Ends the process by `sig` with its default action (status 128 + sig in the shell), as a program
/// stopped by a signal is expected to.
[[noreturn]] inline void end_by_signal(int sig) {
  std::signal(sig, SIG_DFL);
  std::raise(sig);
  std::_Exit(128 + sig);
}

}  // namespace chute
