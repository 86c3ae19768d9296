// Successive release of materials and the strata of the deposit (paper sec. IV E, Fig. 8).
#include <gtest/gtest.h>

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
  EXPECT_THROW(chute::parse_scenario("[inflow]\nmaterials = [{name = \"a\", volume = 1.0}, {name = \"a\", volume = 2.0}]"),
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
    const Eigen::ArrayXd layer = k == 0 ? Eigen::ArrayXd(top.row(0).transpose())
                                        : Eigen::ArrayXd((top.row(k) - top.row(k - 1)).transpose());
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

TEST(Materials, StrataRoundTripThroughHdf5) {
  const chute::Result r = chute::simulate(chute::parse_scenario(five_colours, "fig8.toml", {"output.t_end=3.0", "output.times=[1.0, 3.0]"}));
  const std::string path = ::testing::TempDir() + "strata.h5";
  chute::write_result(path, r);
  const chute::Result back = chute::read_result(path);
  EXPECT_EQ(back.materials, r.materials);
  EXPECT_TRUE((back.strata == r.strata).all());
}

}  // namespace
