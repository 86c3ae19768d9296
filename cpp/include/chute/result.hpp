/// What a run produces: snapshots of h and u on the cell centres, and the time series of
/// diagnostics. The in-memory form shared by the time loop, the HDF5 writer and the bindings.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "chute/diagnostics.hpp"

namespace chute {

/// One row per series sample (see Output::series_interval). The diagnostics are defined, with units,
/// in diagnostics.hpp; io/hdf5.hpp series_columns() lists the columns for files and Python.
struct Series {
  std::vector<double> time;      // s
  std::vector<double> released;  // m^3 that entered through the upstream boundary
  std::vector<double> outflow;   // m^3 that left through the boundaries
  std::vector<double> volume, u_max, x_u_max, u_mean, h_wall, front, shock, shock_depth, support, deposited,
      wall_force, wall_pressure;    // Diagnostics
  std::vector<double> shock_speed;  // rate(time, shock), filled when the run ends

  std::size_t size() const { return time.size(); }
};

struct Result {
  Eigen::ArrayXd x;                 // m, cell centres
  std::vector<double> time;         // s, snapshot times
  Eigen::ArrayXXd h;                // m, (snapshot, cell), bed-normal depth
  Eigen::ArrayXXd u;                // m/s, (snapshot, cell), depth-averaged velocity
  Series series;
  std::vector<std::string> materials;  // names of the released materials, in release order (may be empty)
  Eigen::ArrayXXd strata;           // m, (snapshot * materials + k, cell): top of layer k above the bed
  Events events;                    // impact and stop (diagnostics.hpp)
  long long steps = 0;              // time steps taken
  bool complete = false;            // false if the run stopped before t_end
  std::string scenario_toml;        // the scenario with every value, defaults included
  std::string message;              // why an incomplete run stopped (empty when complete)
};

}  // namespace chute
