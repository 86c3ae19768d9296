/// Provenance of a run: this build (version, build type, git revision, compiler), the host it runs on
/// and the wall-clock time, UTC. The run session stamps each run segment with it; the numerics never
/// ask the system for a host name or the date.
#pragma once

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <string>

#include "chute/result.hpp"

namespace chute {

/// The current time, UTC, as ISO 8601 to the second: "2026-12-15T09:30:00Z".
inline std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  return std::string(buf, std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm));
}

/// This build, from the definitions the CMake target chute::chute sets (git revision at configure time).
inline Provenance this_build() {
  Provenance p;
#ifdef CHUTE_VERSION
  p.version = CHUTE_VERSION;
#endif
#ifdef CHUTE_BUILD_TYPE
  p.build_type = CHUTE_BUILD_TYPE;
#endif
  if (chute_git_revision != nullptr) p.git_revision = chute_git_revision;  // result.hpp: taken at build time
#if defined(__clang__)
  p.compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
  p.compiler = "gcc " __VERSION__;
#endif
  for (std::string* field : {&p.version, &p.build_type, &p.git_revision, &p.compiler})
    if (field->empty()) *field = "unknown";
  char host[256] = {};
  p.host = gethostname(host, sizeof host - 1) == 0 ? host : "unknown";
  return p;
}

/// The provenance of a run segment: this build and host, started now for a new run, kept from
/// `before` for a continued one (with its count of restarts, which simulate() counts up).
inline Provenance segment_provenance(const Provenance& before, bool resumed) {
  Provenance p = this_build();
  p.started = resumed ? before.started : utc_now();
  p.restarts = before.restarts;
  return p;
}

/// Why a continued run may not be bitwise the uninterrupted one: the checkpoint `path` was computed by
/// another build (revision, compiler or build type); "" for the same build.
inline std::string other_build(const std::string& path, const Provenance& then) {
  const Provenance now = this_build();
  if (then.git_revision == now.git_revision && then.compiler == now.compiler && then.build_type == now.build_type)
    return "";
  const auto known = [](const std::string& s) {
    return s.empty() ? std::string("unknown") : s;
  };  // files of old versions
  return path + " was computed by build " + known(then.git_revision) + " (" + known(then.compiler) + ", " +
         known(then.build_type) + "), this is " + now.git_revision + " (" + now.compiler + ", " + now.build_type +
         "): the continued run is bitwise the uninterrupted one only for the same source and flags";
}

}  // namespace chute
