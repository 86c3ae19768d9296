// Successive release of materials and the strata of the deposit (paper sec. IV E, Fig. 8).
#include <gtest/gtest.h>

#include <cstdio>

#include "chute/chute.hpp"
#include "chute/io/hdf5.hpp"
#include "chute/io/scenario_toml.hpp"

namespace {

const char* five_colours = R"(
[inflow]
materials = [{name = "grey", volume = 3.0}, {name = "blue", volume = 3.0}, {name = "green", volume = 3.0},
             {name = "yellow", volume = 3.0}, {name = "red", volume = 3.0}]
[numerics]
cells = 400
[output]
t_end = 9.0
times = [2.0, 4.0, 9.0]
)";

TEST(Materials, VolumeIsTheSumUnlessGiven) {
  const chute::Scenario s = chute::parse_scenario(five_colours, "fig8.toml");
  ASSERT_EQ(s.inflow.materials.size(), 5u);
  EXPECT_DOUBLE_EQ(s.inflow.volume, 15.0);
  EXPECT_EQ(chute::parse_scenario(chute::to_toml(s)).inflow.materials, s.inflow.materials);
  try {
    chute::parse_scenario(five_colours, "fig8.toml", {"inflow.volume=12.0"});
    FAIL() << "a volume that is not the materials' sum must be refused";
  } catch (const chute::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("inflow.materials add up to 15"), std::string::npos) << e.what();
  }
  EXPECT_THROW(
      chute::parse_scenario("[inflow]\nmaterials = [{name = \"a\", volume = 1.0}, {name = \"a\", volume = 2.0}]"),
      chute::ScenarioError);
  EXPECT_THROW(chute::parse_scenario("[inflow]\nmaterials = [{name = \"a\", volume = -1.0}]"), chute::ScenarioError);
  EXPECT_THROW(chute::parse_scenario("[inflow]\nmaterials = [{name = \"a\"}]"), chute::ScenarioError);
}

TEST(Materials, EachIsConservedAndTheStrataFollowTheRelease) {
  const chute::Scenario s = chute::parse_scenario(five_colours, "fig8.toml");
  const chute::Result r = chute::simulate(s);
  ASSERT_TRUE(r.complete) << r.message;
  const Eigen::Index layers = 5, last = Eigen::Index(r.time.size()) - 1, n = r.x.size();
  ASSERT_EQ(r.strata.rows(), Eigen::Index(r.time.size()) * layers);
  const Eigen::ArrayXXd top = r.strata.middleRows(last * layers, layers);
  const double dx = s.channel.length / n, per_material = 3e-3 / s.channel.width;  // m^2 per unit width
  std::vector<double> centroid;
  for (Eigen::Index k = 0; k < layers; ++k) {
    const Eigen::ArrayXd layer =
        k == 0 ? Eigen::ArrayXd(top.row(0).transpose()) : Eigen::ArrayXd((top.row(k) - top.row(k - 1)).transpose());
    EXPECT_NEAR(layer.sum() * dx, per_material, 1e-12 * per_material) << "material " << r.materials[k];
    EXPECT_GT(layer.minCoeff(), -1e-12) << "material " << r.materials[k];
    centroid.push_back((layer * r.x).sum() / layer.sum());
  }
  // the top layer is the whole depth, and later materials lie further upslope (the heap grows upstream)
  EXPECT_LT((top.row(layers - 1).transpose() - r.h.row(last).transpose()).abs().maxCoeff(), 1e-12);
  for (std::size_t k = 1; k < centroid.size(); ++k) EXPECT_LT(centroid[k], centroid[k - 1]) << r.materials[k];
  // the first material is the bottom layer at the wall
  EXPECT_GT(top(0, n - 1), 0.5 * (top(1, n - 1) - top(0, n - 1)));
}

/// The final deposit of a result (materials.hpp Isochrons): depth of the deep, subcritical cells
/// (u^2 < beta h) of the last snapshot.
Eigen::ArrayXd final_deposit(const chute::Scenario& s, const chute::Result& r) {
  const chute::SavageHutter p = chute::physics_of(s);
  const Eigen::Index last = r.h.rows() - 1;
  const Eigen::ArrayXd h = r.h.row(last).transpose(), u = r.u.row(last).transpose();
  return (h > s.output.front_ratio * chute::depth_scale(s) && u * u < p.k_passive * p.g_normal * h).select(h, 0.0);
}

TEST(Materials, TheIsochronsLayTheReleasesOneUponAnother) {
  const chute::Scenario s = chute::parse_scenario(five_colours, "fig8.toml");
  const chute::Result r = chute::simulate(s);
  ASSERT_TRUE(r.complete) << r.message;
  const Eigen::Index layers = 5, n = r.x.size();
  ASSERT_EQ(r.isochrons.rows(), layers);
  ASSERT_EQ(r.isochrons.cols(), n);
  ASSERT_EQ(r.isochron_time.size(), std::size_t(layers));
  const Eigen::ArrayXd deposit = final_deposit(s, r);
  const double dx = s.channel.length / n, per_material = 3e-3 / s.channel.width;  // m^2 per unit width
  // nested, non-negative, taken in order, the last the final deposit
  Eigen::ArrayXXd thickness(layers, n);
  for (Eigen::Index k = 0; k < layers; ++k) {
    thickness.row(k) = r.isochrons.row(k);
    if (k > 0) thickness.row(k) -= r.isochrons.row(k - 1);
    EXPECT_GE(thickness.row(k).minCoeff(), 0.0) << r.materials[k];
    if (k > 0) {
      EXPECT_GE(r.isochron_time[k], r.isochron_time[k - 1]) << r.materials[k];
    }
  }
  EXPECT_EQ(r.isochron_time.back(), s.output.t_end);
  EXPECT_TRUE((r.isochrons.row(layers - 1).transpose() == deposit).all());
  EXPECT_LT((thickness.colwise().sum().transpose() - deposit).abs().maxCoeff(), 1e-15);
  // every release came to rest before the end: each isochron earlier than t_end but the last
  for (Eigen::Index k = 0; k + 1 < layers; ++k) EXPECT_LT(r.isochron_time[k], s.output.t_end) << r.materials[k];
  // each layer holds its release's volume to 8% (measured on 400 cells with the state gate: -5.1% for
  // the first, -0.4 to 0% for the middle three, +5.6% for the last; the heap's fill follows the release
  // order only approximately: the stream's share at each isochron, the toe, the final settling)
  for (Eigen::Index k = 0; k < layers; ++k) {
    const double volume = thickness.row(k).sum() * dx;
    std::printf("layer %s: %.4g l (release 3 l), isochron at %.3f s\n", r.materials[k].c_str(),
                volume * s.channel.width * 1e3, r.isochron_time[k]);
    EXPECT_NEAR(volume, per_material, 0.08 * per_material) << r.materials[k];
  }
  // strata from the bed to the top: at the wall every release, the first on the bed; each layer a
  // segment from the wall, reaching further upslope than the one before (the heap grows upslope),
  // and overlaid by the next wherever it lies; the last covers the deposit's whole surface
  const Eigen::Array<bool, Eigen::Dynamic, 1> in_deposit = deposit > 1e-3;
  Eigen::Index toe = n;  // upslope end of the layer before
  for (Eigen::Index k = 0; k < layers; ++k) {
    EXPECT_GT(thickness(k, n - 1), 0.0) << r.materials[k] << " at the wall";
    const Eigen::Array<bool, Eigen::Dynamic, 1> here = in_deposit && thickness.row(k).transpose() > 0.0;
    Eigen::Index first = n;
    for (Eigen::Index j = 0; j < n; ++j)
      if (here[j]) first = std::min(first, j);
    const double overlaid =
        k + 1 < layers ? double((here && thickness.row(k + 1).transpose() > 0.0).count()) / double(here.count())
                       : double(here.count()) / double(in_deposit.count());
    std::printf("layer %s: cells %ld..%ld, %s over %.3f\n", r.materials[k].c_str(), long(first), long(n),
                k + 1 < layers ? "overlaid by the next" : "the deposit's surface", overlaid);
    EXPECT_EQ(here.count(), n - first) << r.materials[k] << " is one segment from the wall";
    EXPECT_LT(first, toe) << r.materials[k] << " reaches further upslope than the layer before";
    EXPECT_GT(overlaid, 0.95) << r.materials[k];
    toe = first;
  }
}

TEST(Materials, AReleaseThatNeverRestsHasTheFinalStateAsItsIsochron) {
  // stopped at 2 s, before the releases after the first have come to rest
  const chute::Scenario s =
      chute::parse_scenario(five_colours, "fig8.toml", {"output.t_end=2.0", "output.times=[2.0]"});
  const chute::Result r = chute::simulate(s);
  ASSERT_TRUE(r.complete) << r.message;
  const Eigen::ArrayXd deposit = final_deposit(s, r);
  EXPECT_EQ(r.isochron_time.back(), 2.0);
  EXPECT_EQ(r.isochron_time[3], 2.0);  // the fourth release is still in the silo at 2 s
  for (Eigen::Index k = 0; k < 5; ++k) {
    EXPECT_TRUE((r.isochrons.row(k).transpose() <= deposit).all());
    if (r.isochron_time[k] == 2.0) {
      EXPECT_TRUE((r.isochrons.row(k).transpose() == deposit).all());
    }
  }
}

TEST(Materials, StrataRoundTripThroughHdf5) {
  const chute::Scenario s =
      chute::parse_scenario(five_colours, "fig8.toml", {"output.t_end=3.0", "output.times=[1.0, 3.0]"});
  chute::Result r = chute::simulate(s);
  r.scenario_toml = chute::to_toml(s);
  const std::string path = ::testing::TempDir() + "strata.h5";
  chute::write_result(path, r);
  const chute::Result back = chute::read_result(path);
  EXPECT_EQ(back.materials, r.materials);
  EXPECT_TRUE((back.strata == r.strata).all());
  ASSERT_EQ(back.isochrons.rows(), 5);
  EXPECT_TRUE((back.isochrons == r.isochrons).all());
  EXPECT_EQ(back.isochron_time, r.isochron_time);
}

}  // namespace
