/// HDF5 output: write and read a chute::Result. The only header that includes HDF5.
///
/// Layout (netCDF-4 compatible, opens with xarray.open_dataset(path, engine="h5netcdf")):
///   /x     float64 (x)        dimension scale "x",    units m
///   /time  float64 (time)     dimension scale "time", units s
///   /h, /u float64 (time, x)  row-major, scales attached
///   /series/time  float64 (time), dimension scale "time" of the group, units s
///   /series/<name>  float64 (time), units and long_name attributes, for each of series_columns()
///   root attributes: scenario, message (scalar variable-length UTF-8 strings),
///                    steps, cells (int64), complete (int8, 0 or 1),
///                    <name> (float64, NaN if it did not happen) for each of event_attributes(),
///                    provenance: chute_version, build_type, git_revision, compiler, host, started,
///                    finished (strings, times UTC ISO 8601), restarts (int64)
///   with inflow.materials: /material (names, dimension scale), /strata (time, material, x) the
///            tracer columns, /isochrons (material, x) the deposit layers' tops, /isochron_time (material)
///   root attribute checkpoint (checkpoints only): a string that marks the file as one a run may replace
///   /resume  (checkpoints and interrupted runs only) the state to continue from: datasets h, m, u
///            (padded cells), tracers (material, cell), isochrons (material, cell) and isochron_time
///            (material) as taken so far; attributes for each of resume_reals() and resume_counts()
///   checksums: every numeric dataset chunked (whole rows up to 1 MiB) with the Fletcher-32 filter; the
///            root and /resume attribute 'checksums' (string): "chute checksums 1", then one line
///            "<dataset|attribute> <path> <16 hex digits>" per item read back (Digest of its values),
///            compared on every read; then check_contents / check_resume against the stored scenario.
///            Files without them (earlier versions) get only the checks against the scenario.
/// Not thread-safe: the serial HDF5 library must not be used from two threads at once.
#pragma once

#include <fcntl.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "chute/io/files.hpp"
#include "chute/io/scenario_toml.hpp"
#include "chute/resources.hpp"
#include "chute/result.hpp"
#include "chute/state.hpp"

namespace chute {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

namespace h5detail {

/// The HDF5 error stack as "outermost (innermost)" on one line, or "" when empty: white space runs
/// (HDF5's messages carry the newline of a timestamp) become one space, and a system error is its text
/// ("No space left on device") rather than HDF5's report of the call.
inline std::string stack_text() {
  std::vector<std::string> msgs;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, [](unsigned, const H5E_error2_t* e, void* out) -> herr_t {
    if (e->desc && *e->desc) static_cast<std::vector<std::string>*>(out)->push_back(e->desc);
    return 0;
  }, &msgs);
  if (msgs.empty()) return "";
  std::string outer = msgs.front(), inner = msgs.back();
  const std::string tag = "error message = '";
  if (const std::size_t at = inner.find(tag); at != std::string::npos)
    inner = inner.substr(at + tag.size(), inner.find('\'', at + tag.size()) - at - tag.size());
  outer = outer.substr(0, outer.find(", errno = "));
  std::string text = msgs.size() == 1 ? inner : outer + " (" + inner + ")", out;
  for (const char c : text)
    if (!std::isspace(static_cast<unsigned char>(c)))
      out += c;
    else if (!out.empty() && out.back() != ' ')
      out += ' ';
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

[[noreturn]] inline void fail(const std::string& what) {
  const std::string detail = stack_text();
  throw std::runtime_error(detail.empty() ? what : what + ": " + detail);
}

inline herr_t check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
  return status;
}

/// Owns one hid_t and closes it with the matching H5?close.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) fail(what);
  }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  operator hid_t() const { return id_; }
  /// Close now and report failure (for files: the final flush happens here).
  void close(const std::string& what) { check(close_(std::exchange(id_, -1)), what); }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Turns off HDF5's automatic error printing for the lifetime of the object.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &fn_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, fn_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t fn_ = nullptr;
  void* data_ = nullptr;
};

inline Handle utf8_string_type() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create string type");
  check(H5Tset_size(t, H5T_VARIABLE), "cannot create string type");
  check(H5Tset_cset(t, H5T_CSET_UTF8), "cannot create string type");
  return t;
}

/// Creation properties of every numeric dataset chute writes: HDF5's Fletcher-32 checksum on each chunk, so
/// that every HDF5 reader (chute, h5py, netCDF, xarray) refuses a damaged chunk instead of returning
/// it. Chunks are whole rows up to 1 MiB (HDF5's default chunk cache), a row split only when it is
/// larger. An empty dataset has no chunk (nothing to damage) and stays contiguous.
inline Handle checksummed(const std::vector<hsize_t>& dims, std::size_t value_bytes) {
  const std::string what = "cannot set the dataset's chunks and checksum";
  Handle p(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, what);
  if (dims.empty() || std::find(dims.begin(), dims.end(), hsize_t(0)) != dims.end()) return p;
  std::vector<hsize_t> chunk(dims.size());
  hsize_t room = std::max<hsize_t>(1, (hsize_t(1) << 20) / value_bytes);  // values per chunk
  for (std::size_t d = dims.size(); d-- > 0;) {
    chunk[d] = std::min(dims[d], room);
    room = std::max<hsize_t>(1, room / chunk[d]);
  }
  check(H5Pset_chunk(p, int(dims.size()), chunk.data()), what);
  check(H5Pset_fletcher32(p), what);
  return p;
}

/// Whether dataset `name` of loc carries the Fletcher-32 filter (written by a version with checksums).
inline bool has_fletcher32(hid_t loc, const char* name) {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) return false;
  Handle d(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose, std::string("cannot open dataset '") + name + "'");
  Handle p(H5Dget_create_plist(d), H5Pclose, std::string("cannot read the filters of dataset '") + name + "'");
  const int filters = H5Pget_nfilters(p);
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0, config = 0;
    std::size_t values = 0;
    if (H5Pget_filter2(p, unsigned(i), &flags, &values, nullptr, 0, nullptr, &config) == H5Z_FILTER_FLETCHER32)
      return true;
  }
  return false;
}

/// Scalar attribute of file type ftype from a value of memory type mtype.
inline void put_attr(hid_t obj, const char* name, hid_t ftype, hid_t mtype, const void* value) {
  const std::string what = std::string("cannot write attribute '") + name + "'";
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, what);
  Handle a(H5Acreate2(obj, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, what);
  check(H5Awrite(a, mtype, value), what);
}

inline void put_attr(hid_t obj, const char* name, const std::string& s) {
  const char* p = s.c_str();
  const Handle type = utf8_string_type();
  put_attr(obj, name, type, type, &p);
}

/// Write a float64 dataset of shape dims (data row-major) with units and long_name attributes.
inline Handle put_dataset(hid_t loc, const char* name, const std::vector<hsize_t>& dims,
                          const double* data, const char* units, const char* long_name) {
  const std::string what = std::string("cannot write dataset '") + name + "'";
  Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose, what);
  Handle d(H5Dcreate2(loc, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, checksummed(dims, 8), H5P_DEFAULT),
           H5Dclose, what);
  if (H5Sget_simple_extent_npoints(space) > 0)
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
  put_attr(d, "units", std::string(units));
  put_attr(d, "long_name", std::string(long_name));
  return d;
}

/// The series columns in file order. `long_name` is the file's attribute; `meaning` says it in full for
/// people (Python's Result.describe() and docstrings, README's output table); the definitions are
/// diagnostics.hpp's. A column renamed since earlier files has its `former` name, which reading maps
/// to the new one; one `added` since is absent from earlier files and reads as NaN.
struct Column {
  const char* name;
  std::vector<double> Series::*member;
  const char* units;
  const char* long_name;
  const char* meaning;
  const char* former;  // its name in earlier files, or nullptr
  bool added;          // absent from earlier files: read as NaN
};
inline const std::vector<Column>& series_columns() {
  static const std::vector<Column> cols = {
      {"time", &Series::time, "s", "time of the series sample",
       "time of the row: 0, every output.series_interval, and t_end", nullptr, false},
      {"volume", &Series::volume, "m3", "volume in the channel",
       "material in the channel: the sum of h dx times channel.width", nullptr, false},
      {"released", &Series::released, "m3", "volume released through the upstream boundary",
       "material that has entered through the silo gate so far", nullptr, false},
      {"outflow", &Series::outflow, "m3", "volume that left through the boundaries",
       "material that has left through outflow ends so far", nullptr, false},
      {"u_max", &Series::u_max, "m s-1", "largest speed over cells reached by the flow (deeper than front_ratio H)",
       "largest |u| over the cells reached by the flow (deeper than output.front_ratio H); 0 if none moves", nullptr,
       false},
      {"x_u_max", &Series::x_u_max, "m", "position of u_max (downstream-most on ties)",
       "centre of the downstream-most cell reached by the flow with |u| within 0.1 % of u_max; 0 if none moves",
       nullptr, false},
      {"h_wall", &Series::h_wall, "m", "depth in the cell next to the downstream end",
       "depth of the last cell, next to the downstream end", nullptr, false},
      {"front", &Series::front, "m", "downslope-most point deeper than front_ratio H (0 when dry)",
       "downstream edge of the downstream-most cell reached by the flow; 0 when none is", nullptr, false},
      {"u_mean", &Series::u_mean, "m s-1", "mean speed, sum(h |u|) / sum(h)",
       "mean speed sum(h |u|) / sum(h) over all cells; 0 when the channel is empty", nullptr, false},
      {"shock", &Series::shock, "m", "granular jump position, x_u_max upstream of the jump (NaN: no jump)",
       "the granular jump's position as the paper takes it (sec. V C): x_u_max, when some cell downstream of it is "
       "at least twice as deep and subcritical; NaN without a jump", nullptr, false},
      {"x_steepest_rise", &Series::x_steepest_rise, "m", "position of the steepest depth rise downstream of x_u_max (NaN: no jump)",
       "with a jump, the cell interface with the largest depth rise downstream of x_u_max, the jump's face (a "
       "position; earlier files call it shock_depth); NaN without a jump", "shock_depth", false},
      {"shock_speed", &Series::shock_speed, "m s-1", "time derivative of shock (NaN where undefined)",
       "rate of change of shock, by central differences over the rows; NaN at the first and last rows and next to NaN",
       nullptr, false},
      {"support", &Series::support, "m", "distance from the downstream end to the shock (NaN: no jump)",
       "the deposit's extent from the downstream end (paper sec. IV B): channel.length - shock with a jump; without "
       "one, a heap against the wall that is subcritical back to a shallow toe: channel.length - toe; else NaN "
       "(deposit_length needs neither)", nullptr, false},
      {"deposited", &Series::deposited, "m3", "volume at rest",
       "volume of the cells reached by the flow that are at rest (u = 0 exactly)", nullptr, false},
      {"deposit_length", &Series::deposit_length, "m", "bed length under the deposit at rest",
       "bed length under the deposit at rest: dx times the cells deeper than output.front_ratio H with u = 0; needs "
       "no jump and no wall (NaN in files written before it existed)", nullptr, true},
      {"wall_force", &Series::wall_force, "N m-1", "force on the downstream wall per unit width (NaN: no wall)",
       "force on the downstream wall per metre of channel width, density (beta h^2 / 2 + h u^2) in the last cell "
       "with beta = K_pass g cos(zeta); NaN unless boundary.downstream = \"wall\"", nullptr, false},
      {"wall_pressure", &Series::wall_pressure, "Pa", "mean pressure over the wall's wetted height (NaN: no wall)",
       "mean pressure over the wall's wetted height, wall_force / h_wall (0 when dry); NaN unless a wall", nullptr,
       false}};
  return cols;
}

/// The events in file order (root attributes): name, member, units, long_name, and meaning in full.
struct EventAttribute {
  const char* name;
  double Events::*member;
  const char* units;
  const char* long_name;
  const char* meaning;
};
inline const std::vector<EventAttribute>& event_attributes() {
  static const std::vector<EventAttribute> attrs = {
      {"impact_time", &Events::impact_time, "s", "first time the front reaches the downstream end",
       "first time one of the last two cells is reached by the flow, to one time step; NaN if never"},
      {"impact_velocity", &Events::impact_velocity, "m s-1", "mean velocity of the last 5% of the channel then",
       "mean velocity sum(h u) / sum(h) of the last 5 % of the channel at impact_time; NaN if no impact"},
      {"stop_time", &Events::stop_time, "s", "time from which on the gate is closed and every cell deeper than rest_ratio H is at rest (|u| <= rest_froude sqrt(g H))",
       "the first series row from which on the gate is closed and every cell deeper than output.rest_ratio H is "
       "no faster than output.rest_froude sqrt(g H); NaN if the last row is not"}};
  return attrs;
}

/// Provenance string attributes in file order.
inline const std::vector<std::pair<const char*, std::string Provenance::*>>& provenance_attributes() {
  static const std::vector<std::pair<const char*, std::string Provenance::*>> attrs = {
      {"chute_version", &Provenance::version}, {"build_type", &Provenance::build_type},
      {"git_revision", &Provenance::git_revision}, {"compiler", &Provenance::compiler},
      {"host", &Provenance::host}, {"started", &Provenance::started}, {"finished", &Provenance::finished}};
  return attrs;
}

/// The scalars of the resume group: float64 members, then the int64 ones.
inline const std::vector<std::pair<const char*, double ResumeState::*>>& resume_reals() {
  static const std::vector<std::pair<const char*, double ResumeState::*>> attrs = {
      {"time", &ResumeState::time},         {"next_sample", &ResumeState::next_sample},
      {"speed", &ResumeState::speed},       {"released", &ResumeState::released},
      {"outflow", &ResumeState::outflow},   {"initial_volume", &ResumeState::initial_volume}};
  return attrs;
}
inline const std::vector<std::pair<const char*, long long ResumeState::*>>& resume_counts() {
  static const std::vector<std::pair<const char*, long long ResumeState::*>> attrs = {
      {"steps", &ResumeState::steps}, {"next_output", &ResumeState::next_output}};
  return attrs;
}

// ---- checksums of the contents ----

/// A 64-bit digest of a sequence of 64-bit words. Each word is mixed into the state by a bijection
/// (the splitmix64 finaliser), so one changed word always changes the digest and more changes leave it
/// the same with a chance of about 2^-64. Numbers enter by their bits (NaN payloads, signed zeros).
class Digest {
 public:
  Digest& word(std::uint64_t w) {
    std::uint64_t z = h_ ^ w;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    h_ = (z ^ (z >> 31)) + 0x9E3779B97F4A7C15ULL;
    return *this;
  }
  Digest& real(double v) {
    std::uint64_t w = 0;
    std::memcpy(&w, &v, sizeof w);
    return word(w);
  }
  Digest& reals(const double* v, std::size_t n) {
    word(n);
    for (std::size_t i = 0; i < n; ++i) real(v[i]);
    return *this;
  }
  Digest& reals(const std::vector<double>& v) { return reals(v.data(), v.size()); }
  Digest& reals(const Eigen::ArrayXd& v) { return reals(v.data(), std::size_t(v.size())); }
  Digest& reals(const Eigen::ArrayXXd& a) { return word(std::uint64_t(a.rows())).reals(a.data(), std::size_t(a.size())); }
  Digest& text(const std::string& s) {  // the length, then the bytes eight to a word
    word(s.size());
    for (std::size_t i = 0; i < s.size(); i += 8) {
      std::uint64_t w = 0;
      for (std::size_t k = 0; k < 8 && i + k < s.size(); ++k)
        w |= std::uint64_t(static_cast<unsigned char>(s[i + k])) << (8 * k);
      word(w);
    }
    return *this;
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0x6A09E667F3BCC908ULL;
};

/// One item of a group that chute reads back (a dataset or an attribute) and the digest of its values.
struct Checksum {
  std::string kind, path;  // "dataset", "series/time"
  std::uint64_t digest;
  std::string name() const { return kind + " '" + path + "'"; }
};

/// The digest of everything read_result returns, item by item. write_contents stores it as the root
/// attribute 'checksums'; read_contents computes it again from what it read and compares.
inline std::vector<Checksum> contents_checksums(const Result& r) {
  std::vector<Checksum> out;
  const auto item = [&](const char* kind, std::string path, const Digest& d) { out.push_back({kind, std::move(path), d.value()}); };
  item("dataset", "x", Digest().reals(r.x));
  item("dataset", "time", Digest().reals(r.time));
  item("dataset", "h", Digest().reals(r.h));
  item("dataset", "u", Digest().reals(r.u));
  if (!r.materials.empty()) {
    Digest names;
    names.word(r.materials.size());
    for (const auto& m : r.materials) names.text(m);
    item("dataset", "material", names);
    item("dataset", "strata", Digest().reals(r.strata));
    if (r.isochrons.size() > 0) {
      item("dataset", "isochrons", Digest().reals(r.isochrons));
      item("dataset", "isochron_time", Digest().reals(r.isochron_time));
    }
  }
  for (const auto& c : series_columns()) item("dataset", std::string("series/") + c.name, Digest().reals(r.series.*c.member));
  item("attribute", "scenario", Digest().text(r.scenario_toml));
  item("attribute", "message", Digest().text(r.message));
  item("attribute", "steps", Digest().word(std::uint64_t(r.steps)));
  item("attribute", "complete", Digest().word(r.complete ? 1 : 0));
  for (const auto& e : event_attributes()) item("attribute", e.name, Digest().real(r.events.*e.member));
  for (const auto& [name, member] : provenance_attributes()) item("attribute", name, Digest().text(r.provenance.*member));
  item("attribute", "restarts", Digest().word(std::uint64_t(r.provenance.restarts)));
  return out;
}

/// The same for the resume group (its attribute 'checksums').
inline std::vector<Checksum> resume_checksums(const ResumeState& s) {
  std::vector<Checksum> out;
  const auto item = [&](const char* kind, std::string path, const Digest& d) { out.push_back({kind, std::move(path), d.value()}); };
  for (const auto& [name, member] : resume_reals()) item("attribute", name, Digest().real(s.*member));
  for (const auto& [name, member] : resume_counts()) item("attribute", name, Digest().word(std::uint64_t(s.*member)));
  for (const auto& e : event_attributes()) item("attribute", e.name, Digest().real(s.events.*e.member));
  item("dataset", "h", Digest().reals(s.h));
  item("dataset", "m", Digest().reals(s.m));
  item("dataset", "u", Digest().reals(s.u));
  item("dataset", "tracers", Digest().reals(s.tracers));
  item("dataset", "isochrons", Digest().reals(s.isochrons));
  item("dataset", "isochron_time", Digest().reals(s.isochron_time));
  return out;
}

constexpr const char* checksums_header = "chute checksums 1";

/// The 'checksums' attribute: a header line, then "<kind> <path> <16 hex digits>" per item.
inline std::string checksums_text(const std::vector<Checksum>& items) {
  std::string out = std::string(checksums_header) + "\n";
  for (const Checksum& c : items) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(c.digest));
    out += c.kind + " " + c.path + " " + hex + "\n";
  }
  return out;
}

/// The items of a 'checksums' attribute; a line that is not one (a damaged attribute) is an error.
inline std::vector<Checksum> parse_checksums(const std::string& text) {
  const auto damaged = [](std::size_t line) {
    return std::runtime_error("attribute 'checksums' is damaged (line " + std::to_string(line) + ")");
  };
  std::vector<Checksum> out;
  std::size_t line = 0;
  for (std::size_t at = 0; at < text.size(); ++line) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) throw damaged(line + 1);
    const std::string row = text.substr(at, end - at);
    at = end + 1;
    if (line == 0) {
      if (row != checksums_header) throw damaged(1);
      continue;
    }
    const std::size_t a = row.find(' '), b = row.rfind(' ');
    if (a == std::string::npos || b == a || row.size() - b != 17) throw damaged(line + 1);
    Checksum c{row.substr(0, a), row.substr(a + 1, b - a - 1), 0};
    const bool plain = std::all_of(c.path.begin(), c.path.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '/';
    });
    char* stop = nullptr;
    const std::string hex = row.substr(b + 1);
    c.digest = std::strtoull(hex.c_str(), &stop, 16);
    if ((c.kind != "dataset" && c.kind != "attribute") || c.path.empty() || !plain || *stop != '\0' ||
        !std::all_of(hex.begin(), hex.end(), [](char ch) { return std::isxdigit(static_cast<unsigned char>(ch)); }) ||
        std::any_of(out.begin(), out.end(), [&](const Checksum& o) { return o.name() == c.name(); }))
      throw damaged(line + 1);
    out.push_back(std::move(c));
  }
  if (line == 0) throw damaged(1);
  return out;
}

inline void validate(const Result& r) {
  if (r.scenario_toml.empty())
    throw std::runtime_error("the result carries no scenario (Result::scenario_toml, to_toml of the scenario run): "
                             "a file without it could not be read back");
  const auto nt = Eigen::Index(r.time.size()), nx = r.x.size();
  if (r.h.rows() != nt || r.h.cols() != nx || r.u.rows() != nt || r.u.cols() != nx)
    throw std::runtime_error("h and u must be (snapshots, cells)");
  const auto layers = Eigen::Index(r.materials.size());
  if (layers > 0 && (r.strata.rows() != nt * layers || r.strata.cols() != nx))
    throw std::runtime_error("strata must be (snapshots * materials, cells)");
  if (r.isochrons.size() > 0 && (r.isochrons.rows() != layers || r.isochrons.cols() != nx))
    throw std::runtime_error("isochrons must be (materials, cells)");
  if (r.isochron_time.size() != (r.isochrons.size() > 0 ? std::size_t(layers) : 0))
    throw std::runtime_error("isochron_time must have one value per material with the isochrons");
  for (const auto& c : series_columns())
    if ((r.series.*c.member).size() != r.series.size())
      throw std::runtime_error(std::string("series '") + c.name + "' has the wrong length");
}

/// File or group creation property list that tracks creation order (keeps variables and
/// attributes in the order written).
inline Handle ordered(hid_t cls) {
  Handle p(H5Pcreate(cls), H5Pclose, "cannot create property list");
  const unsigned order = H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED;
  check(H5Pset_link_creation_order(p, order), "cannot set link creation order");
  check(H5Pset_attr_creation_order(p, order), "cannot set attribute creation order");
  return p;
}

/// Materials released in sequence: `material` (names, a dimension scale), `strata` (time, material,
/// x), the tracer shares of each column stacked in release order, and the deposit's layers
/// `isochrons` (material, x) with `isochron_time` (material) (materials.hpp).
inline void write_strata(hid_t file, const Result& r, hid_t time_scale, hid_t x_scale) {
  const hsize_t nt = r.time.size(), nm = r.materials.size(), nx = hsize_t(r.x.size());
  std::vector<const char*> names;
  for (const auto& m : r.materials) names.push_back(m.c_str());
  const std::string what = "cannot write dataset 'material'";
  const Handle type = utf8_string_type();
  Handle space(H5Screate_simple(1, &nm, nullptr), H5Sclose, what);
  // variable-length strings take no filters: the names are covered by the 'checksums' attribute only
  Handle m(H5Dcreate2(file, "material", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, what);
  check(H5Dwrite(m, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, names.data()), what);
  put_attr(m, "long_name", std::string("released material, in release order"));
  check(H5DSset_scale(m, "material"), "cannot make 'material' a dimension scale");
  using RowMajor = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajor top = r.strata;
  Handle d = put_dataset(file, "strata", {nt, nm, nx}, top.data(), "m",
                         "materials' depth shares of each column stacked in release order (depth-averaged "
                         "composition, not layers)");
  check(H5DSattach_scale(d, time_scale, 0), "cannot attach 'time' to strata");
  check(H5DSattach_scale(d, m, 1), "cannot attach 'material' to strata");
  check(H5DSattach_scale(d, x_scale, 2), "cannot attach 'x' to strata");
  if (r.isochrons.size() == 0) return;
  const RowMajor iso = r.isochrons;
  Handle i = put_dataset(file, "isochrons", {nm, nx}, iso.data(), "m",
                         "top of each material's deposit layer above the bed: the resting deposit's surface when "
                         "the releases up to it had come to rest (nested; layer k between isochrons k-1 and k)");
  check(H5DSattach_scale(i, m, 0), "cannot attach 'material' to isochrons");
  check(H5DSattach_scale(i, x_scale, 1), "cannot attach 'x' to isochrons");
  Handle it = put_dataset(file, "isochron_time", {nm}, r.isochron_time.data(), "s",
                          "time each isochron was taken (the final time: the deposit's volume never reached it, "
                          "and for the last)");
  check(H5DSattach_scale(it, m, 0), "cannot attach 'material' to isochron_time");
}

/// A float64 dataset of any rank without units (the resume group is for the program, not for people).
inline void put_raw(hid_t loc, const char* name, const std::vector<hsize_t>& dims, const double* data) {
  const std::string what = std::string("cannot write dataset 'resume/") + name + "'";
  Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose, what);
  Handle d(H5Dcreate2(loc, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, checksummed(dims, 8), H5P_DEFAULT), H5Dclose, what);
  if (H5Sget_simple_extent_npoints(space) > 0) check(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
}

inline void write_resume(hid_t file, const ResumeState& r) {
  Handle g(H5Gcreate2(file, "resume", H5P_DEFAULT, ordered(H5P_GROUP_CREATE), H5P_DEFAULT), H5Gclose,
           "cannot create group 'resume'");
  for (const auto& [name, member] : resume_reals()) put_attr(g, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &(r.*member));
  for (const auto& [name, member] : resume_counts()) put_attr(g, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &(r.*member));
  for (const auto& e : event_attributes()) put_attr(g, e.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &(r.events.*e.member));
  const hsize_t n = hsize_t(r.h.size());
  put_raw(g, "h", {n}, r.h.data());
  put_raw(g, "m", {n}, r.m.data());
  put_raw(g, "u", {n}, r.u.data());
  using RowMajor = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajor tracers = r.tracers;
  put_raw(g, "tracers", {hsize_t(tracers.rows()), hsize_t(tracers.cols())}, tracers.data());
  const RowMajor isochrons = r.isochrons;
  put_raw(g, "isochrons", {hsize_t(isochrons.rows()), hsize_t(isochrons.cols())}, isochrons.data());
  put_raw(g, "isochron_time", {hsize_t(r.isochron_time.size())}, r.isochron_time.data());
  put_attr(g, "checksums", checksums_text(resume_checksums(r)));
}

inline void write_contents(hid_t file, const Result& r) {
  using RowMajor = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const hsize_t nt = r.time.size(), nx = hsize_t(r.x.size()), ns = r.series.size();
  Handle x = put_dataset(file, "x", {nx}, r.x.data(), "m", "cell centre, along the bed from the gate");
  Handle t = put_dataset(file, "time", {nt}, r.time.data(), "s", "snapshot time");
  check(H5DSset_scale(x, "x"), "cannot make 'x' a dimension scale");
  check(H5DSset_scale(t, "time"), "cannot make 'time' a dimension scale");
  const RowMajor h = r.h, u = r.u;
  for (auto [name, data, units, long_name] :
       {std::tuple{"h", h.data(), "m", "bed-normal flow depth"},
        std::tuple{"u", u.data(), "m s-1", "depth-averaged velocity along the bed"}}) {
    Handle d = put_dataset(file, name, {nt, nx}, data, units, long_name);
    check(H5DSattach_scale(d, t, 0), "cannot attach 'time' to " + std::string(name));
    check(H5DSattach_scale(d, x, 1), "cannot attach 'x' to " + std::string(name));
  }

  if (!r.materials.empty()) write_strata(file, r, t, x);

  Handle g(H5Gcreate2(file, "series", H5P_DEFAULT, ordered(H5P_GROUP_CREATE), H5P_DEFAULT),
           H5Gclose, "cannot create group 'series'");
  std::vector<Handle> cols;
  for (const auto& c : series_columns())
    cols.push_back(put_dataset(g, c.name, {ns}, (r.series.*c.member).data(), c.units, c.long_name));
  check(H5DSset_scale(cols[0], "time"), "cannot make 'series/time' a dimension scale");
  for (std::size_t i = 1; i < cols.size(); ++i)
    check(H5DSattach_scale(cols[i], cols[0], 0), "cannot attach 'series/time'");

  const long long cells = r.x.size();
  const signed char complete = r.complete ? 1 : 0;
  put_attr(file, "scenario", r.scenario_toml);
  put_attr(file, "steps", H5T_STD_I64LE, H5T_NATIVE_LLONG, &r.steps);
  put_attr(file, "cells", H5T_STD_I64LE, H5T_NATIVE_LLONG, &cells);
  put_attr(file, "complete", H5T_STD_I8LE, H5T_NATIVE_SCHAR, &complete);
  put_attr(file, "message", r.message);
  for (const auto& e : event_attributes())
    put_attr(file, e.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &(r.events.*e.member));
  for (const auto& [name, member] : provenance_attributes()) put_attr(file, name, r.provenance.*member);
  put_attr(file, "restarts", H5T_STD_I64LE, H5T_NATIVE_LLONG, &r.provenance.restarts);
  put_attr(file, "checksums", checksums_text(contents_checksums(r)));
}

// ---- reading ----

inline Handle open_attr(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) throw std::runtime_error(std::string("missing attribute '") + name + "'");
  const std::string what = std::string("cannot read attribute '") + name + "'";
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, what);
  Handle space(H5Aget_space(a), H5Sclose, what);
  if (H5Sget_simple_extent_npoints(space) != 1)
    throw std::runtime_error(std::string("attribute '") + name + "' is not a single value");
  return a;
}

inline std::string get_string(hid_t obj, const char* name) {
  const std::string what = std::string("cannot read string attribute '") + name + "'";
  Handle a = open_attr(obj, name);
  Handle ftype(H5Aget_type(a), H5Tclose, what);
  if (H5Tget_class(ftype) != H5T_STRING) throw std::runtime_error(what + ": not a string");
  Handle mtype(H5Tget_native_type(ftype, H5T_DIR_DEFAULT), H5Tclose, what);
  if (H5Tis_variable_str(ftype) > 0) {
    char* p = nullptr;
    check(H5Aread(a, mtype, &p), what);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t size = H5Tget_size(ftype);
  if (size == 0 || size > (std::size_t(1) << 30)) throw std::runtime_error(what + ": a fixed length of " +
                                                                          std::to_string(size) + " bytes");
  std::string s(size, '\0');
  check(H5Aread(a, mtype, s.data()), what);
  s.resize(std::strlen(s.c_str()));  // fixed-length strings may be NUL-padded
  return s;
}

inline long long get_int(hid_t obj, const char* name) {
  Handle a = open_attr(obj, name);
  Handle type(H5Aget_type(a), H5Tclose, "cannot read attribute type");
  if (H5Tget_class(type) != H5T_INTEGER)
    throw std::runtime_error(std::string("attribute '") + name + "' is not an integer");
  long long v = 0;
  check(H5Aread(a, H5T_NATIVE_LLONG, &v), std::string("cannot read attribute '") + name + "'");
  return v;
}

inline double get_double(hid_t obj, const char* name) {
  Handle a = open_attr(obj, name);
  Handle type(H5Aget_type(a), H5Tclose, "cannot read attribute type");
  if (H5Tget_class(type) != H5T_FLOAT) throw std::runtime_error(std::string("attribute '") + name + "' is not a float");
  double v = 0.0;
  check(H5Aread(a, H5T_NATIVE_DOUBLE, &v), std::string("cannot read attribute '") + name + "'");
  return v;
}

/// The number of values in `space`, refused before allocating them if 8 bytes each cannot fit in the
/// memory left (a foreign or damaged file may declare any shape).
inline std::size_t fitting_points(hid_t space, const std::string& path, const std::string& what) {
  const hssize_t points = H5Sget_simple_extent_npoints(space);
  if (points < 0) fail(what);
  if (const AvailableMemory have = available_memory(); 8.0 * double(points) > have.bytes)
    throw std::runtime_error("dataset '" + path + "' has " + std::to_string(points) + " values (" +
                             bytes_text(8.0 * double(points)) + "), more than the " + bytes_text(have.bytes) +
                             " available (limited by " + have.limit + ")");
  return std::size_t(points);
}

/// Read a numeric dataset of the given rank as float64; shape goes to dims.
inline std::vector<double> get_dataset(hid_t loc, const std::string& path, const char* name, int rank,
                                       std::vector<hsize_t>& dims) {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) throw std::runtime_error("missing dataset '" + path + "'");
  const std::string what = "cannot read dataset '" + path + "'";
  Handle d(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose, what);
  Handle space(H5Dget_space(d), H5Sclose, what);
  Handle type(H5Dget_type(d), H5Tclose, what);
  if (H5Tget_class(type) != H5T_FLOAT && H5Tget_class(type) != H5T_INTEGER)
    throw std::runtime_error("dataset '" + path + "' is not numeric");
  if (H5Sget_simple_extent_ndims(space) != rank)
    throw std::runtime_error("dataset '" + path + "' has rank " +
                             std::to_string(H5Sget_simple_extent_ndims(space)) + ", expected " +
                             std::to_string(rank));
  dims.assign(std::size_t(rank), 0);
  check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), what);
  std::vector<double> v(fitting_points(space, path, what));
  if (!v.empty() && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
    if (stack_text().find("Fletcher32") != std::string::npos)
      throw std::runtime_error("dataset '" + path + "' does not match its checksum (HDF5's Fletcher-32 filter): the file "
                               "is damaged");
    fail(what);
  }
  return v;
}

inline void read_strata(hid_t file, Result& r) {
  const std::string what = "cannot read dataset 'material'";
  Handle m(H5Dopen2(file, "material", H5P_DEFAULT), H5Dclose, what);
  Handle space(H5Dget_space(m), H5Sclose, what);
  Handle ftype(H5Dget_type(m), H5Tclose, what);
  if (H5Tget_class(ftype) != H5T_STRING || !H5Tis_variable_str(ftype) || H5Sget_simple_extent_ndims(space) != 1)
    throw std::runtime_error("dataset 'material' is not a list of names");
  std::vector<char*> names(fitting_points(space, "material", what));
  const Handle type = utf8_string_type();
  if (!names.empty()) check(H5Dread(m, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, names.data()), what);
  for (char* n : names) r.materials.emplace_back(n ? n : "");
  H5Dvlen_reclaim(type, space, H5P_DEFAULT, names.data());
  std::vector<hsize_t> dims;
  const std::vector<double> top = get_dataset(file, "strata", "strata", 3, dims);
  if (dims != std::vector<hsize_t>{r.time.size(), r.materials.size(), hsize_t(r.x.size())})
    throw std::runtime_error("strata must have shape (time, material, x)");
  using RowMajor = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  r.strata = Eigen::Map<const RowMajor>(top.data(), Eigen::Index(dims[0] * dims[1]), Eigen::Index(dims[2]));
  if (H5Lexists(file, "isochrons", H5P_DEFAULT) <= 0) return;  // a file of a build without isochrons
  const std::vector<double> iso = get_dataset(file, "isochrons", "isochrons", 2, dims);
  if (dims != std::vector<hsize_t>{r.materials.size(), hsize_t(r.x.size())})
    throw std::runtime_error("isochrons must have shape (material, x)");
  r.isochrons = Eigen::Map<const RowMajor>(iso.data(), Eigen::Index(dims[0]), Eigen::Index(dims[1]));
  r.isochron_time = get_dataset(file, "isochron_time", "isochron_time", 1, dims);
  if (dims[0] != r.materials.size()) throw std::runtime_error("isochron_time must have shape (material)");
}

/// Whether the file was written by a version with checksums: 'checksums' in the root, or Fletcher-32 on
/// its datasets (so that a damaged name of that attribute cannot make the file pass for an earlier one).
inline bool written_with_checksums(hid_t file) {
  if (H5Aexists(file, "checksums") > 0) return true;
  for (const char* name : {"x", "time", "h", "u"})
    if (has_fletcher32(file, name)) return true;
  return false;
}

/// Compares the items read from group g with its 'checksums' attribute. A group without one was written
/// by an earlier version (nothing to compare), unless `required` (the file was written with checksums).
inline void verify_checksums(hid_t g, const std::vector<Checksum>& read, bool required) {
  const std::string changed = ": the file is damaged, or was changed after it was written";
  if (H5Aexists(g, "checksums") <= 0) {
    if (required) throw std::runtime_error("missing attribute 'checksums' (its datasets have checksums)" + changed);
    return;
  }
  const std::vector<Checksum> stored = parse_checksums(get_string(g, "checksums"));
  const auto find = [](const std::vector<Checksum>& in, const Checksum& c) {
    return std::find_if(in.begin(), in.end(), [&](const Checksum& o) { return o.kind == c.kind && o.path == c.path; });
  };
  for (const Checksum& c : read) {
    const auto it = find(stored, c);
    if (it == stored.end()) throw std::runtime_error(c.name() + " is not in the file's checksums" + changed);
    if (it->digest != c.digest) throw std::runtime_error(c.name() + " does not match its checksum" + changed);
  }
  for (const Checksum& c : stored)
    if (find(read, c) == read.end()) throw std::runtime_error(c.name() + " is missing (the file's checksums list it)" + changed);
}

/// The scenario a file holds; "the scenario it holds is not valid: ..." if it does not parse.
inline Scenario stored_scenario(const Result& r, const std::string& path) {
  try {
    return parse_scenario(r.scenario_toml, path);
  } catch (const ScenarioError& e) {
    throw std::runtime_error(std::string("the scenario it holds is not valid: ") + e.what());
  }
}

/// "attribute 'name' = v" for messages (v in full: it reads back as the same number).
inline std::string stated(const char* kind, const std::string& name, double v) {
  return std::string(kind) + " '" + name + "' = " + scenario_io::number(v);
}

/// Refuses a result that no run of its own scenario `s` records: a damaged file that passed its checksums
/// (a file of an earlier version has none), or one written from a Result that does not fit its scenario.
/// The message names the dataset or attribute and what is allowed.
inline void check_contents(const Result& r, const Scenario& s) {
  using scenario_io::number;
  const auto refuse = [](const std::string& why) { throw std::runtime_error(why); };
  const int n = s.numerics.cells;
  if (r.x.size() != n)
    refuse("dataset 'x' has " + std::to_string(r.x.size()) + " cells, its scenario " + std::to_string(n) +
           " (numerics.cells)");
  const State grid(n, s.channel.length / n);
  for (int j = 0; j < n; ++j)
    if (!(r.x[j] == grid.centre(j)))
      refuse("dataset 'x' is not its scenario's cell centres: x[" + std::to_string(j) + "] = " + number(r.x[j]) +
             " m, channel.length / numerics.cells gives " + number(grid.centre(j)) + " m");
  std::vector<std::string> names;
  for (const auto& m : s.inflow.materials) names.push_back(m.name);
  if (r.materials != names)
    refuse("dataset 'material' does not hold its scenario's inflow.materials names (" + std::to_string(r.materials.size()) +
           " names, the scenario has " + std::to_string(names.size()) + ")");
  const std::vector<double> times = snapshot_times(s.output);
  if (r.time.size() > times.size())
    refuse("dataset 'time' has " + std::to_string(r.time.size()) + " snapshots, its scenario " +
           std::to_string(times.size()) + " (output.times, and output.t_end)");
  for (std::size_t k = 0; k < r.time.size(); ++k)
    if (!(r.time[k] == times[k]))
      refuse("dataset 'time' has snapshot " + std::to_string(k) + " at " + number(r.time[k]) + " s, its scenario at " +
             number(times[k]) + " s (output.times, then output.t_end)");
  for (Eigen::Index i = 0; i < r.h.rows(); ++i)
    for (Eigen::Index j = 0; j < r.h.cols(); ++j) {
      if (!(std::isfinite(r.h(i, j)) && r.h(i, j) >= 0.0))
        refuse(stated("dataset", "h", r.h(i, j)) + " m in snapshot " + std::to_string(i) + ", cell " + std::to_string(j) +
               ": allowed finite depths >= 0");
      if (!std::isfinite(r.u(i, j)))
        refuse(stated("dataset", "u", r.u(i, j)) + " m/s in snapshot " + std::to_string(i) + ", cell " +
               std::to_string(j) + ": allowed finite velocities");
    }
  for (const auto& [name, a] : {std::pair{"strata", &r.strata}, std::pair{"isochrons", &r.isochrons}})
    if (!a->allFinite()) refuse(std::string("dataset '") + name + "' has a value that is not finite");
  for (const double t : r.isochron_time)
    if (!(t >= 0.0 && t <= s.output.t_end))
      refuse(stated("dataset", "isochron_time", t) + " s: allowed 0 <= t <= output.t_end = " + number(s.output.t_end));
  const std::vector<double>& rows = r.series.time;
  if (rows.empty()) refuse("dataset 'series/time' is empty: every run records a row at t = 0");
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (!(k == 0 ? rows[0] == 0.0 : rows[k] > rows[k - 1]) || !(rows[k] <= s.output.t_end))
      refuse("dataset 'series/time' has row " + std::to_string(k) + " at " + number(rows[k]) +
             " s: allowed 0 first, then increasing times up to output.t_end = " + number(s.output.t_end) + " s");
  if (r.steps < 0 || std::uint64_t(r.steps) < rows.size() - 1)
    refuse("attribute 'steps' = " + std::to_string(r.steps) + ": allowed at least the series rows after the first (" +
           std::to_string(rows.size() - 1) + ")");
  if (r.complete && (r.time.size() != times.size() || rows.back() != s.output.t_end))
    refuse("attribute 'complete' = 1, but the snapshots or the series stop before output.t_end = " +
           number(s.output.t_end) + " s");
  for (const auto& e : event_attributes()) {
    const double v = r.events.*e.member;
    const bool time = std::string(e.units) == "s";
    if (!(std::isnan(v) || (time ? v >= 0.0 && v <= s.output.t_end : std::isfinite(v))))
      refuse(stated("attribute", e.name, v) + " " + e.units + ": allowed NaN (it did not happen) or " +
             (time ? "0 <= t <= output.t_end = " + number(s.output.t_end) : std::string("a finite value")));
  }
  if (r.provenance.restarts < 0) refuse("attribute 'restarts' = " + std::to_string(r.provenance.restarts) + ": allowed >= 0");
}

inline Result read_contents(hid_t file) {
  using RowMajor = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Result r;
  std::vector<hsize_t> dx, dt, dh, du;
  const std::vector<double> x = get_dataset(file, "x", "x", 1, dx);
  r.x = Eigen::Map<const Eigen::ArrayXd>(x.data(), Eigen::Index(x.size()));
  r.time = get_dataset(file, "time", "time", 1, dt);
  const std::vector<double> h = get_dataset(file, "h", "h", 2, dh), u = get_dataset(file, "u", "u", 2, du);
  const std::vector<hsize_t> expect = {dt[0], dx[0]};
  if (dh != expect || du != expect) throw std::runtime_error("h and u must have shape (time, x)");
  const auto nt = Eigen::Index(dt[0]), nx = Eigen::Index(dx[0]);
  r.h = Eigen::Map<const RowMajor>(h.data(), nt, nx);
  r.u = Eigen::Map<const RowMajor>(u.data(), nt, nx);

  if (H5Lexists(file, "material", H5P_DEFAULT) > 0) read_strata(file, r);

  if (H5Lexists(file, "series", H5P_DEFAULT) <= 0) throw std::runtime_error("missing group 'series'");
  Handle g(H5Gopen2(file, "series", H5P_DEFAULT), H5Gclose, "cannot open group 'series'");
  // the columns as the file names them: a renamed one under its former name, one added since absent
  std::vector<std::pair<std::string, std::string>> stored_as;  // checksum path now, in the file ("" absent)
  for (const auto& c : series_columns()) {
    const bool here = H5Lexists(g, c.name, H5P_DEFAULT) > 0;
    const bool former = !here && c.former && H5Lexists(g, c.former, H5P_DEFAULT) > 0;
    const std::string path = std::string("series/") + c.name;
    if (!here && !former && c.added) {
      r.series.*c.member = std::vector<double>(r.series.size(), std::numeric_limits<double>::quiet_NaN());
      stored_as.emplace_back(path, "");
      continue;
    }
    const char* name = former ? c.former : c.name;
    if (former) stored_as.emplace_back(path, std::string("series/") + name);
    std::vector<hsize_t> d;
    r.series.*c.member = get_dataset(g, std::string("series/") + name, name, 1, d);
    if (d[0] != r.series.size()) throw std::runtime_error("series datasets differ in length");
  }

  r.scenario_toml = get_string(file, "scenario");
  r.message = get_string(file, "message");
  r.steps = get_int(file, "steps");
  const long long cells = get_int(file, "cells"), complete = get_int(file, "complete");
  if (complete != 0 && complete != 1)
    throw std::runtime_error("attribute 'complete' = " + std::to_string(complete) + ": allowed 0 or 1");
  r.complete = complete == 1;
  for (const auto& e : event_attributes()) r.events.*e.member = get_double(file, e.name);
  for (const auto& [name, member] : provenance_attributes())
    if (H5Aexists(file, name) > 0) r.provenance.*member = get_string(file, name);
  if (H5Aexists(file, "restarts") > 0) r.provenance.restarts = get_int(file, "restarts");
  std::vector<Checksum> items = contents_checksums(r);
  for (const auto& column : stored_as) {  // (path now, path in the file)
    const auto it =
        std::find_if(items.begin(), items.end(), [&](const Checksum& c) { return c.path == column.first; });
    if (column.second.empty())
      items.erase(it);
    else
      it->path = column.second;
  }
  verify_checksums(file, items, written_with_checksums(file));
  if (cells != r.x.size())
    throw std::runtime_error("attribute 'cells' = " + std::to_string(cells) + " differs from the " +
                             std::to_string(r.x.size()) + " values of dataset 'x'");
  return r;
}

/// The resume group's scalars and padded arrays (write_resume).
inline ResumeState read_resume_group(hid_t g) {
  ResumeState s;
  for (const auto& [name, member] : resume_reals()) s.*member = get_double(g, name);
  for (const auto& [name, member] : resume_counts()) s.*member = get_int(g, name);
  for (const auto& e : event_attributes()) s.events.*e.member = get_double(g, e.name);
  std::vector<hsize_t> dims;
  for (auto [name, array] : {std::pair{"h", &s.h}, std::pair{"m", &s.m}, std::pair{"u", &s.u}}) {
    const std::vector<double> v = get_dataset(g, std::string("resume/") + name, name, 1, dims);
    *array = Eigen::Map<const Eigen::ArrayXd>(v.data(), Eigen::Index(v.size()));
  }
  const std::vector<double> q = get_dataset(g, "resume/tracers", "tracers", 2, dims);
  using RowMajor = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  s.tracers = Eigen::Map<const RowMajor>(q.data(), Eigen::Index(dims[0]), Eigen::Index(dims[1]));
  if (H5Lexists(g, "isochrons", H5P_DEFAULT) <= 0) return s;  // a checkpoint of a build without isochrons
  const std::vector<double> iso = get_dataset(g, "resume/isochrons", "isochrons", 2, dims);
  s.isochrons = Eigen::Map<const RowMajor>(iso.data(), Eigen::Index(dims[0]), Eigen::Index(dims[1]));
  const std::vector<double> it = get_dataset(g, "resume/isochron_time", "isochron_time", 1, dims);
  s.isochron_time = Eigen::Map<const Eigen::ArrayXd>(it.data(), Eigen::Index(it.size()));
  return s;
}

/// Refuses a resume state that the run of scenario `s` recording result `r` cannot have reached: each field
/// in the range the time loop keeps it in (a damaged checkpoint that passed its checksums, or one of an
/// earlier version, which has none). Simulation(s, state) checks the arrays' sizes.
inline void check_resume(const ResumeState& st, const Result& r, const Scenario& s) {
  using scenario_io::number;
  const auto refuse = [](const std::string& why) { throw std::runtime_error(why); };
  const Output& out = s.output;
  if (st.steps != r.steps)
    refuse("attribute 'steps' = " + std::to_string(st.steps) + " differs from the result's steps = " +
           std::to_string(r.steps));
  if (st.next_output != static_cast<long long>(r.time.size()))
    refuse("attribute 'next_output' = " + std::to_string(st.next_output) + ": allowed the result's " +
           std::to_string(r.time.size()) + " snapshots");
  const std::vector<double> times = snapshot_times(out);
  const double t = st.time, last = std::max(r.series.time.back(), r.time.empty() ? 0.0 : r.time.back());
  const bool all = std::size_t(st.next_output) == times.size();  // then the run has landed on t_end
  if (!(t >= last && (all ? t == out.t_end : t < times[std::size_t(st.next_output)])))
    refuse(stated("attribute", "time", t) + " s: allowed from the last snapshot or series row at " + number(last) + " s " +
           (all ? "to output.t_end = " + number(out.t_end) + " s"
                : "to before the next snapshot at " + number(times[std::size_t(st.next_output)]) + " s"));
  const double interval = out.series_interval, next = st.next_sample;
  if (!(interval > 0.0 ? next > t && next <= t + interval : next == 0.0))
    refuse(stated("attribute", "next_sample", next) + " s: allowed " +
           (interval > 0.0 ? "time < next_sample <= time + output.series_interval = " + number(t) + " + " + number(interval) + " s"
                           : std::string("0 with output.series_interval = 0")));
  if (!(std::isfinite(st.speed) && st.speed >= 0.0))
    refuse(stated("attribute", "speed", st.speed) + " m/s: allowed a finite speed >= 0");
  for (const auto& [name, v] : {std::pair{"released", st.released}, std::pair{"outflow", st.outflow}})
    if (!std::isfinite(v)) refuse(stated("attribute", name, v) + ": allowed a finite volume");
  if (std::memcmp(&st.initial_volume, &r.series.volume.front(), sizeof(double)) != 0)
    refuse(stated("attribute", "initial_volume", st.initial_volume) + " m3 differs from the first series row's volume " +
           number(r.series.volume.front()) + " m3");
  for (const auto& e : event_attributes())
    if (std::memcmp(&(st.events.*e.member), &(r.events.*e.member), sizeof(double)) != 0)
      refuse(stated("attribute", e.name, st.events.*e.member) + " " + e.units + " differs from the result's " +
             number(r.events.*e.member));
  for (const auto& [name, a] : {std::pair{"h", &st.h}, std::pair{"m", &st.m}, std::pair{"u", &st.u}})
    if (!a->allFinite()) refuse(std::string("dataset '") + name + "' has a value that is not finite");
  if ((st.h < 0.0).any()) refuse("dataset 'h' has a negative depth");
  for (const auto& [name, a] : {std::pair{"tracers", &st.tracers}, std::pair{"isochrons", &st.isochrons}})
    if (!a->allFinite()) refuse(std::string("dataset '") + name + "' has a value that is not finite");
  for (Eigen::Index k = 0; k < st.isochron_time.size(); ++k)
    if (const double v = st.isochron_time[k]; !(std::isnan(v) || (v >= 0.0 && v <= t)))
      refuse(stated("dataset", "isochron_time", v) + " s: allowed NaN (not taken) or 0 <= t <= time = " + number(t) + " s");
}

inline ResumeState read_resume(hid_t file, const Result& r) {
  if (H5Lexists(file, "resume", H5P_DEFAULT) <= 0)
    throw std::runtime_error(std::string("it holds no state to continue from (only checkpoints and the output of "
                                         "interrupted runs do; this one is ") +
                             (r.complete ? "complete)" : "from a run stopped by: " + r.message + ")"));
  Handle g(H5Gopen2(file, "resume", H5P_DEFAULT), H5Gclose, "cannot open group 'resume'");
  try {
    ResumeState s = read_resume_group(g);
    verify_checksums(g, resume_checksums(s), written_with_checksums(file) || has_fletcher32(g, "h"));
    check_resume(s, r, stored_scenario(r, "<scenario>"));
    return s;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("group 'resume': ") + e.what());
  }
}

}  // namespace h5detail

namespace h5detail {

/// The root attribute that marks a checkpoint (CheckpointFile): a file that a run may replace and remove.
constexpr const char* checkpoint_mark = "checkpoint";
constexpr double open_seconds = 5.0;  // s an HDF5 file may take to open before it counts as damaged

/// Creates `tmp`, which must not exist, and writes r into it (with `resume` the state to continue from,
/// with `checkpoint` the mark); calls created() once the file exists; returns "" or why it failed.
/// H5F_ACC_EXCL makes HDF5's sec2 driver open with O_CREAT | O_EXCL: the file is a new one, never an
/// existing file or the target of a link planted at the name.
inline std::string write_new_file(const std::string& tmp, const Result& r, const ResumeState* resume, bool checkpoint,
                                  const std::function<void(FileId)>& created) {
  try {
    QuietErrors quiet;
    Handle fcpl = ordered(H5P_FILE_CREATE);
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_EXCL, fcpl, H5P_DEFAULT), H5Fclose, "cannot create '" + tmp + "'");
    void* fd = nullptr;
    struct stat st {};
    check(H5Fget_vfd_handle(file, H5P_DEFAULT, &fd), "cannot create '" + tmp + "'");
    if (::fstat(*static_cast<int*>(fd), &st) != 0) fail("cannot create '" + tmp + "'");
    created({st.st_dev, st.st_ino});
    write_contents(file, r);
    if (resume) write_resume(file, *resume);
    if (checkpoint)
      put_attr(file, checkpoint_mark, std::string("a run's checkpoint: replaced as the run goes on, removed when it completes"));
    file.close("cannot finish '" + tmp + "'");
    // on disk before it replaces anything: a crash after the rename must not leave an empty file
    const int sync = ::open(tmp.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (sync < 0 || ::fsync(sync) != 0) {
      const std::string why = "cannot flush '" + tmp + "' to disk: " + std::strerror(errno);
      if (sync >= 0) ::close(sync);
      return why;
    }
    ::close(sync);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

/// Writes r to a new temporary file next to `path` and renames it onto `path` if `why_not()` finds
/// nothing against that, before and after the write. The file is written in a child process where one
/// can be made: a write that fails in H5Fclose (disk full, ulimit -f) leaves HDF5 1.10 with a
/// half-closed file that crashes it at exit, and the child takes that state with it. Only the
/// temporary file is ever removed. Throws std::runtime_error; returns the identity of the new file.
inline FileId write_atomically(const std::string& path, const Result& r, const ResumeState* resume, bool checkpoint,
                               const std::function<std::string()>& why_not) {
  validate(r);
  if (const std::string why = why_not(); !why.empty()) throw std::runtime_error(why);
  std::string tmp = files::temporary_name(path);
  for (int attempt = 0; files::entry_id(tmp) && attempt < 100; ++attempt) tmp = files::temporary_name(path);
  FileId created;
  std::string error = "the writing process ended before it finished";
  const files::ChildOutcome child = files::in_child([&](int fd) {
    const std::string why = write_new_file(tmp, r, resume, checkpoint, [&](FileId id) {
      files::send(fd, "created " + std::to_string(id.dev) + " " + std::to_string(id.ino) + "\n");
    });
    files::send(fd, why.empty() ? "done\n" : "failed " + why + "\n");
  });
  if (!child.ran) {  // no child process (no memory for one): written here
    error = write_new_file(tmp, r, resume, checkpoint, [&](FileId id) { created = id; });
  } else {
    std::istringstream report(child.text);
    for (std::string word; report >> word;) {
      if (word == "created") {
        unsigned long long dev = 0, ino = 0;
        report >> dev >> ino;
        created = {dev_t(dev), ino_t(ino)};
      } else if (word == "done") {
        error.clear();
      } else if (word == "failed") {
        std::getline(report >> std::ws, error);
      }
    }
    if (child.signal != 0 && !error.empty())
      error = std::string("the writing process crashed (") + ::strsignal(child.signal) + ")";
  }
  // a file at the name that the child did not report is still ours: the name was free and unguessable
  const auto give_up = [&](const std::string& why) {
    files::remove_own(tmp, created ? created : files::entry_id(tmp));
    throw std::runtime_error(why);
  };
  if (!error.empty()) give_up(error);
  if (files::entry_id(tmp) != created)  // not the file written: left alone
    throw std::runtime_error("its temporary file '" + tmp + "' was moved or replaced while it was written");
  if (const std::string why = why_not(); !why.empty()) give_up(why);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) give_up("cannot rename '" + tmp + "' onto it: " + std::strerror(errno));
  files::sync_folder(files::folder_of(path));
  return created;
}

/// "checkpoint", "state" (a resume group, no mark), "result", "HDF5" (another program's) or "other".
inline std::string file_kind(const std::string& path) {
  QuietErrors quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) return "other";
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open as HDF5");
  if (H5Aexists(file, checkpoint_mark) > 0) return "checkpoint";
  if (H5Lexists(file, "resume", H5P_DEFAULT) > 0) return "state";
  return H5Aexists(file, "scenario") > 0 ? "result" : "HDF5";
}

/// Why the file at `path` is not a checkpoint that a run may replace, or "" if it is one. Opened in
/// a child process where one can be made, as a damaged file can crash HDF5.
inline std::string why_not_checkpoint(const std::string& path) {
  const auto kind_here = [&] {
    try {
      return file_kind(path);
    } catch (const std::exception&) {
      return std::string("damaged");
    }
  };
  const files::ChildOutcome child = files::in_child([&](int fd) { files::send(fd, kind_here()); }, open_seconds);
  const std::string kind = !child.ran ? kind_here() : child.text.empty() ? "damaged" : child.text;
  const std::string allowed = " (allowed: a new file, or a checkpoint of a chute run)";
  if (kind == "checkpoint") return "";
  if (kind == "state")
    return "it holds a run's state but is not marked as a checkpoint: the output of an interrupted run, or a checkpoint "
           "of an older chute; continue from it with --restart, or remove it" + allowed;
  if (kind == "result") return "it is a chute result, not a checkpoint" + allowed;
  if (kind == "HDF5") return "it is another program's HDF5 file, not a chute checkpoint" + allowed;
  if (kind == "damaged") return "it is a damaged HDF5 file, not a chute checkpoint" + allowed;
  return "it is not a chute checkpoint (not HDF5)" + allowed;
}

}  // namespace h5detail

/// Check before a run that `path` can be written: a new file in a writable folder, or a regular file
/// the user may write; the temporary file that write_result makes next to it can be created.
inline void check_writable(const std::string& path) {
  if (const std::string why = files::why_not_writable(path, true); !why.empty())
    throw OutputError("cannot write '" + path + "': " + why);
}

/// The files of a run, names as given ("" for none).
struct RunFiles {
  std::string output;      // written at the end
  std::string checkpoint;  // replaced by each checkpoint during the run (CheckpointFile)
  std::string scenario;    // read before the run: never written
  std::string restart;     // the file the run continues from: output and checkpoint may replace it
};

/// Check before a run that it may write its files: each a new file or a regular file the user may
/// write, in a folder where its temporary file can be created; not the scenario file, nor each other;
/// an existing checkpoint only a chute checkpoint (or the file the run continues from). Throws
/// OutputError naming the file and the reason.
inline void check_run_files(const RunFiles& f) {
  const auto refuse = [](const std::string& path, const std::string& why) {
    if (!why.empty()) throw OutputError("cannot write '" + path + "': " + why);
  };
  for (const std::string* path : {&f.output, &f.checkpoint}) {
    if (path->empty()) continue;
    refuse(*path, files::why_not_writable(*path, true));
    if (files::file_id(f.scenario) && files::file_id(f.scenario) == files::file_id(*path))  // an input is a file
      refuse(*path, "the run's scenario is read from it; allowed: another file");
  }
  if (f.checkpoint.empty()) return;
  if (files::same_file(f.checkpoint, f.output)) refuse(f.checkpoint, "it is the output file; allowed: another file");
  if (files::entry_id(f.checkpoint) && !files::same_file(f.checkpoint, f.restart))
    refuse(f.checkpoint, h5detail::why_not_checkpoint(f.checkpoint));
}

/// Write atomically: to a new file with a random name next to `path` (see h5detail::write_atomically),
/// then renamed onto `path`, which may be new or a regular file the user may write. On failure `path`
/// is untouched, the temporary file is removed, and OutputError names the path and the problem. With
/// `resume`, the file can be continued: read_checkpoint(path).
inline void write_result(const std::string& path, const Result& r, const ResumeState* resume = nullptr) {
  try {
    h5detail::write_atomically(path, r, resume, false, [&] { return files::why_not_writable(path, false); });
  } catch (const std::exception& e) {
    throw OutputError("cannot write '" + path + "': " + e.what());
  }
}

/// A run's checkpoint file. Each checkpoint replaces it atomically, marked as a checkpoint; it may
/// replace a file so marked, the file the run continues from, or nothing, never another file; and it
/// is removed when the run completes only if it is still the file this run wrote.
class CheckpointFile {
 public:
  CheckpointFile() = default;
  /// `restart`: the file the run continues from, which the checkpoints may replace.
  CheckpointFile(std::string path, const std::string& restart) : path_(std::move(path)) {
    if (files::same_file(path_, restart)) replaceable_ = files::entry_id(path_);
  }
  const std::string& path() const { return path_; }

  /// Write the result so far and the state to continue from; OutputError if it cannot be written (the
  /// file at the path is then as it was).
  void write(const Result& so_far, const ResumeState& resume) {
    try {
      replaceable_ = h5detail::write_atomically(path_, so_far, &resume, true, [this] {
        std::string why = files::why_not_writable(path_, false);
        const FileId there = files::entry_id(path_);
        if (why.empty() && there && there != replaceable_) why = h5detail::why_not_checkpoint(path_);
        return why;
      });
      written_ = true;
    } catch (const std::exception& e) {
      throw OutputError("cannot write '" + path_ + "': " + e.what());
    }
  }

  /// The run completed: remove the checkpoint if it is still the file this run wrote last.
  void remove() const {
    if (written_) files::remove_own(path_, replaceable_);
  }

 private:
  std::string path_;
  FileId replaceable_;  // the file at the path that may be replaced: the one written last, or the one continued
  bool written_ = false;
};

namespace h5detail {

inline Result read_file(const std::string& path) {
  QuietErrors quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) fail("not an HDF5 file");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open as HDF5");
  Result r = read_contents(file);
  check_contents(r, stored_scenario(r, path));
  return r;
}

/// Seconds a trial read may take: generous for the file's size (a damaged file can make HDF5 loop).
inline double trial_seconds(std::uintmax_t bytes) { return open_seconds + double(bytes) / 20e6; }

/// Why reading a file failed: its result (`contents`), and its resume group if it has one (`resume`);
/// "" where it worked.
struct TrialRead {
  std::string contents, resume;
};

/// Reads `path` once in a child process and returns why that failed (nothing if no child could be
/// made). HDF5 1.10 can crash or loop on a damaged file (a global heap object whose size runs past its
/// buffer: H5HG_read, found by tests/python/test_load_fuzz.py); in the child a crash or a read past
/// `seconds` becomes a message instead of the end of the caller. A failed read is not repeated in the
/// caller either: HDF5 can leave a damaged file half closed, and then loops at the process's exit.
inline TrialRead trial_read(const std::string& path, double seconds) {
  const files::ChildOutcome child = files::in_child(
      [&](int fd) {
        std::string why;  // the result's, a NUL, the resume group's
        try {
          const Result r = read_file(path);
          why.push_back('\0');
          try {  // the state of a checkpoint too (for read_checkpoint)
            QuietErrors quiet;
            Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open as HDF5");
            if (H5Lexists(file, "resume", H5P_DEFAULT) > 0) read_resume(file, r);
          } catch (const std::exception& e) {
            why += *e.what() ? e.what() : "unknown error";
          }
        } catch (const std::exception& e) {
          why = *e.what() ? e.what() : "unknown error";
          why.push_back('\0');
        }
        files::send(fd, why);
      },
      seconds);
  if (child.timed_out)
    return {"HDF5 did not finish reading it in " + std::to_string(std::lround(seconds)) + " s; the file is damaged", ""};
  if (child.signal != 0)
    return {std::string("HDF5 crashed reading it (") + ::strsignal(child.signal) + "); the file is damaged", ""};
  const std::size_t end = child.text.find('\0');
  if (end == std::string::npos) return {};  // no word from the child (or none could be made): the caller reads
  return {child.text.substr(0, end), child.text.substr(end + 1)};
}

/// Result files this process has begun to read (read_result, read_checkpoint), each counted once however
/// many times HDF5 opens it: for the tests that a run reads its checkpoint once.
inline std::atomic<long long>& files_read() {
  static std::atomic<long long> count{0};
  return count;
}

/// read_result, and in `resume_why` why the trial read could not read the resume group ("" if it could).
inline Result read_result(const std::string& path, std::string& resume_why) {
  ++files_read();
  try {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) throw std::runtime_error("no such file");
    if (fs::is_directory(status)) throw std::runtime_error("it is a folder");
    if (!fs::is_regular_file(status)) throw std::runtime_error("not a regular file");
    const std::uintmax_t size = fs::file_size(path, ec);
    const TrialRead trial = trial_read(path, trial_seconds(ec ? 0 : size));
    if (!trial.contents.empty()) throw std::runtime_error(trial.contents);
    resume_why = trial.resume;
    return read_file(path);
  } catch (const std::exception& e) {
    throw OutputError("cannot read '" + path + "': " + e.what());
  }
}

}  // namespace h5detail

/// Read a file written by write_result. Anything else (missing, truncated, damaged, not HDF5, missing
/// datasets or attributes, a checksum that does not match, contents that do not fit the scenario it
/// holds) throws OutputError naming the path and the problem. The file is read first in a child
/// process (h5detail::trial_read), so that a file that crashes HDF5 or makes it loop is an OutputError
/// too; a good file is read twice.
inline Result read_result(const std::string& path) {
  std::string resume_why;
  return h5detail::read_result(path, resume_why);
}

/// Read a checkpoint (or the output of an interrupted run): the result so far and the state to continue
/// from. OutputError if the file holds no such state or is not a result file.
inline Checkpoint read_checkpoint(const std::string& path) {
  using namespace h5detail;
  std::string resume_why;
  Checkpoint c{h5detail::read_result(path, resume_why), {}};
  try {
    if (!resume_why.empty()) throw std::runtime_error(resume_why);
    QuietErrors quiet;
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open as HDF5");
    c.resume = read_resume(file, c.result);
  } catch (const std::exception& e) {
    throw OutputError("cannot continue from '" + path + "': " + e.what());
  }
  return c;
}

}  // namespace chute
