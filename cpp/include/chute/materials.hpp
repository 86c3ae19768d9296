/// Successive release of several materials through the silo gate and the strata of their deposit
/// (Pudasaini & Kroener 2008, sec. IV E, Fig. 8). Each material is a passive tracer: its depth
/// share q_k (m) moves with the scheme's own interface fluxes, carrying the composition of the
/// upstream (donor) cell, so that each material is conserved to round-off. The deposit's strata
/// stack the materials of a column in the order they were released, the first on the bed.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <vector>

namespace chute {

class MaterialTracers {
 public:
  MaterialTracers() = default;
  /// volumes: m^2 per unit width, released one after another in this order.
  MaterialTracers(const std::vector<double>& volumes, int cells)
      : q_(Eigen::ArrayXXd::Zero(static_cast<Eigen::Index>(volumes.size()), cells)),
        transfer_(static_cast<Eigen::Index>(volumes.size()), cells + 1) {
    double total = 0.0;
    for (double v : volumes) ends_.push_back(total += v);
  }

  bool active() const { return !ends_.empty(); }
  int count() const { return static_cast<int>(ends_.size()); }

  /// Transports the tracers over one step. phi: depth through the interfaces x_{j-1/2}, j = 0..n,
  /// per cell width (positive downstream); h_new: cell depths after the step; released: the gate's
  /// released volume per width before the step; dx: cell width (m).
  void advance(const Eigen::Ref<const Eigen::ArrayXd>& phi, const Eigen::Ref<const Eigen::ArrayXd>& h_new,
               double released, double dx) {
    const int n = static_cast<int>(h_new.size());
    for (int i = 0; i <= n; ++i) {
      const int donor = phi[i] > 0.0 ? i - 1 : i;  // cell the flux comes from; -1 is the gate
      if (donor < 0) {
        for (int k = 0; k < count(); ++k) transfer_(k, i) = from_gate(k, released, phi[i] * dx) / dx;
        continue;
      }
      if (donor == n) {  // inflow through a downstream outflow end carries no tracked material
        transfer_.col(i).setZero();
        continue;
      }
      const int j = donor;
      const double h_old = h_new[j] + phi[j + 1] - phi[j];  // the donor's depth before the step
      for (int k = 0; k < count(); ++k) transfer_(k, i) = h_old > 0.0 ? phi[i] * q_(k, j) / h_old : 0.0;
    }
    q_ += transfer_.leftCols(n) - transfer_.rightCols(n);
  }

  /// Depth share of each material (m), (material, cell): what a checkpoint stores.
  const Eigen::ArrayXXd& depths() const { return q_; }
  void restore(const Eigen::ArrayXXd& depths) { q_ = depths; }

  /// Strata: the top of each layer above the bed (m), (material, cell), layers in release order.
  Eigen::ArrayXXd strata() const {
    Eigen::ArrayXXd top = q_;
    for (int k = 1; k < count(); ++k) top.row(k) += top.row(k - 1);
    return top;
  }

 private:
  /// The part of the gate's delivery [released, released + volume] that belongs to material k.
  double from_gate(int k, double released, double volume) const {
    const double lo = k == 0 ? 0.0 : ends_[k - 1], hi = ends_[k];
    return std::max(0.0, std::min(hi, released + volume) - std::max(lo, released));
  }

  std::vector<double> ends_;   // m^2, cumulative released volume at which each material ends
  Eigen::ArrayXXd q_;          // m, (material, cell)
  Eigen::ArrayXXd transfer_;   // m, (material, interface): depth of each material through x_{j-1/2}
};

}  // namespace chute
