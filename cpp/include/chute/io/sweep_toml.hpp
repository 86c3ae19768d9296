/// Sweep files (TOML): a base scenario and the members of a sweep, for job arrays that run one member
/// each without Python (`chute_sim sweep SWEEP.toml --member K -o DIR`) and for `chute sweep --plan` /
/// `chute gather`, which read the same file through the bindings.
///
///   scenario = "pudasaini2008.toml"    # the base scenario, relative to this file
///   kind = "product"                   # optional: "product" (with [vary]) or "lhs" / "random" ([[member]])
///   seed = 1                           # optional, the seed a sampled design was drawn with
///   [vary]                             # every combination, the last key varying fastest
///   "material.bed_friction" = [18.0, 20.0, 22.0]
///   "channel.slope" = [45.0, 50.0]
///
/// or, instead of [vary], one [[member]] table per member, each giving the same keys:
///
///   [[member]]
///   "material.bed_friction" = 20.6
///   "channel.slope" = 47.2
#pragma once

#include <toml++/toml.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "chute/io/scenario_toml.hpp"

namespace chute {

/// A sweep: the base scenario's path (resolved against the sweep file's folder), the swept keys, and
/// per member the values as TOML text in the order of `keys`; `shape` is the product's (one entry per
/// key) or {members} for a list of members.
struct SweepPlan {
  std::string source, scenario, kind = "product";
  std::int64_t seed = -1;  // -1: none
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> members;
  std::vector<std::size_t> shape;

  /// Member k's values as `key=value` overrides of the base scenario.
  std::vector<Override> overrides(std::size_t k) const {
    std::vector<Override> out;
    const std::string by = source + " member " + std::to_string(k);
    for (std::size_t j = 0; j < keys.size(); ++j) out.emplace_back(keys[j] + "=" + members[k][j], by);
    return out;
  }
};

namespace sweep_io {

[[noreturn]] inline void fail(const std::string& source, const std::string& what) {
  throw ScenarioError(scenario_io::one_line(source + ": " + what));
}

/// The value as TOML text; only numbers, booleans and strings may be swept.
inline std::string value_text(const toml::node& n, const std::string& where) {
  if (!n.is_number() && !n.is_boolean() && !n.is_string())
    fail(where, "a swept value must be a number, a boolean or a string, got " + scenario_io::describe(n));
  return scenario_io::text(n);
}

/// A table's entries in the order the file gives them (toml++ keeps tables sorted by key; the order of
/// the swept keys is the order of the sweep's dimensions).
inline std::vector<std::pair<std::string, const toml::node*>> in_file_order(const toml::table& table) {
  std::vector<std::pair<std::string, const toml::node*>> entries;
  for (const auto& [name, node] : table) entries.emplace_back(std::string(name.str()), &node);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    const auto &x = a.second->source().begin, &y = b.second->source().begin;
    return x.line != y.line ? x.line < y.line : x.column < y.column;
  });
  return entries;
}

inline void check_key(const std::string& key, const std::string& where) {
  const auto known = scenario_io::keys();
  if (std::find(known.begin(), known.end(), key) == known.end())
    fail(where, "'" + scenario_io::clip(key) + "' is not a scenario key" + scenario_io::key_hint(key));
}

}  // namespace sweep_io

/// Reads a sweep file; ScenarioError naming the file and the key for anything malformed. Members are
/// not checked against the scenario here (each is when it runs, or by check_sweep).
inline SweepPlan read_sweep(const std::string& path) {
  using sweep_io::fail;
  const toml::table root = scenario_io::parse_toml(read_scenario_file(path), path);
  SweepPlan plan;
  plan.source = path;
  for (const auto& [name, node] : root) {
    const std::string key(name.str());
    if (key != "scenario" && key != "kind" && key != "seed" && key != "vary" && key != "member")
      fail(path, "unknown key '" + scenario_io::clip(key) + "'; allowed scenario, kind, seed, [vary], [[member]]");
  }
  const auto* scenario = root["scenario"].as_string();
  if (!scenario || scenario->get().empty())
    fail(path, "scenario: give the base scenario file, scenario = \"FILE.toml\"");
  const std::filesystem::path base(scenario->get());
  plan.scenario = base.is_absolute() ? base.string() : (std::filesystem::path(path).parent_path() / base).string();
  if (const auto* seed = root["seed"].as_integer()) {
    if (seed->get() < 0) fail(path, "seed: allowed a non-negative integer");
    plan.seed = seed->get();
  } else if (root["seed"]) {
    fail(path, "seed: allowed a non-negative integer");
  }
  const auto* vary = root["vary"].as_table();
  const auto* members = root["member"].as_array();
  if ((vary != nullptr) == (members != nullptr) || (root["vary"] && !vary) || (root["member"] && !members))
    fail(path, "give either a [vary] table (every combination) or [[member]] tables (one per member)");
  if (const auto* kind = root["kind"].as_string()) {
    plan.kind = kind->get();
    const bool listed = plan.kind == "lhs" || plan.kind == "random" || plan.kind == "list";
    if (!(plan.kind == "product" && vary) && !(listed && members))
      fail(path, "kind = \"" + scenario_io::clip(plan.kind) +
                     "\": allowed \"product\" with [vary], \"lhs\", "
                     "\"random\" or \"list\" with [[member]]");
  } else if (root["kind"]) {
    fail(path, "kind: allowed \"product\", \"lhs\", \"random\", \"list\"");
  } else {
    plan.kind = vary ? "product" : "list";
  }
  if (vary) {
    std::vector<std::vector<std::string>> axes;
    for (const auto& [key, node] : sweep_io::in_file_order(*vary)) {
      const std::string where = path + " vary." + key;
      sweep_io::check_key(key, path + " vary");
      const auto* values = node->as_array();
      if (!values || values->empty()) fail(where, "give a non-empty array of values");
      std::vector<std::string> axis;
      for (const auto& v : *values) {
        axis.push_back(sweep_io::value_text(v, where));
        if (std::count(axis.begin(), axis.end(), axis.back()) > 1) fail(where, "a value is given twice");
      }
      plan.keys.push_back(key);
      plan.shape.push_back(axis.size());
      axes.push_back(std::move(axis));
    }
    if (plan.keys.empty()) fail(path, "[vary] names no key");
    std::size_t count = 1;
    for (std::size_t n : plan.shape) {
      if (count > std::size_t{10'000'000} / n) fail(path, "[vary] has more than 10 000 000 members");
      count *= n;
    }
    for (std::size_t k = 0; k < count; ++k) {  // the last key varies fastest
      std::vector<std::string> member(axes.size());
      for (std::size_t j = axes.size(), rest = k; j-- > 0; rest /= axes[j].size())
        member[j] = axes[j][rest % axes[j].size()];
      plan.members.push_back(std::move(member));
    }
    return plan;
  }
  for (std::size_t k = 0; k < members->size(); ++k) {
    const std::string where = path + " member " + std::to_string(k);
    const auto* table = (*members)[k].as_table();
    if (!table || table->empty()) fail(where, "a [[member]] table gives each swept key a value");
    std::vector<std::string> keys, values;
    for (const auto& [key, node] : sweep_io::in_file_order(*table)) {
      keys.push_back(key);
      sweep_io::check_key(key, where);
      values.push_back(sweep_io::value_text(*node, where + " " + key));
    }
    if (k == 0) plan.keys = keys;
    if (keys != plan.keys) fail(where, "every [[member]] gives the same keys in the same order as the first");
    plan.members.push_back(std::move(values));
  }
  if (plan.members.empty()) fail(path, "no [[member]] given");
  plan.shape = {plan.members.size()};
  return plan;
}

/// Member k of the sweep as a validated scenario (errors name "<sweep file> member k <key>").
inline Scenario sweep_member(const SweepPlan& plan, std::size_t k) {
  if (k >= plan.members.size())
    sweep_io::fail(plan.source, "member " + std::to_string(k) + " does not exist: allowed 0 to " +
                                    std::to_string(plan.members.size() - 1));
  return parse_scenario_given(read_scenario_file(plan.scenario), plan.scenario, plan.overrides(k));
}

}  // namespace chute
