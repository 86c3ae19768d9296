/// What a run produces: snapshots of h and u on the cell centres, and the time series of
/// diagnostics. The in-memory form shared by the time loop, the HDF5 writer and the bindings.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace chute {

/// One row per series sample (see Output::series_interval).
struct Series {
  std::vector<double> time;      // s
  std::vector<double> volume;    // m^3 in the channel
  std::vector<double> released;  // m^3 that entered through the upstream boundary
  std::vector<double> outflow;   // m^3 that left through the boundaries
  std::vector<double> u_max;     // m/s, largest |u| over wet cells
  std::vector<double> x_u_max;   // m, where it is
  std::vector<double> h_wall;    // m, depth in the cell next to the downstream end
  std::vector<double> front;     // m, downslope-most wet point (0 when dry)

  std::size_t size() const { return time.size(); }
};

struct Result {
  Eigen::ArrayXd x;                 // m, cell centres
  std::vector<double> time;         // s, snapshot times
  Eigen::ArrayXXd h;                // m, (snapshot, cell), bed-normal depth
  Eigen::ArrayXXd u;                // m/s, (snapshot, cell), depth-averaged velocity
  Series series;
  long long steps = 0;              // time steps taken
  bool complete = false;            // false if the run stopped before t_end
  std::string scenario_toml;        // the scenario with every value, defaults included
  std::string message;              // why an incomplete run stopped (empty when complete)
};

}  // namespace chute
