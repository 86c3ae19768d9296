// TVD slope limiters: Sweby's region, symmetries, known values, their ordering, the name lookup.
#include "chute/limiters.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "support.hpp"

using namespace chute;

namespace {

template <class L>
class Limiter : public ::testing::Test {};
TYPED_TEST_SUITE(Limiter, chute_test::AsTestingTypesT<all_limiters>, chute_test::LimiterName);

// r from -3 to 5 in steps of 1/64 (exact in binary, hits 0, 1/2, 1 and 2 exactly), plus odd values.
std::vector<double> ratios() {
  std::vector<double> r;
  for (int k = -3 * 64; k <= 5 * 64; ++k) r.push_back(k / 64.0);
  for (double v : {1e-12, 1e-3, 0.3333, 0.999999, 1.000001, 1.9999, 2.0001, 1e3, 1e12}) r.push_back(v);
  return r;
}

// (a, b) pairs of both signs and many magnitudes.
std::vector<std::pair<double, double>> pairs() {
  std::vector<std::pair<double, double>> p;
  const std::vector<double> v = {-7.5, -2.0, -1.0, -0.3, -1e-9, 0.0, 1e-9, 0.25, 1.0, 1.5, 3.0, 1e6};
  for (double a : v)
    for (double b : v) p.emplace_back(a, b);
  return p;
}

}  // namespace

TYPED_TEST(Limiter, PsiLiesInTheSecondOrderTvdRegion) {
  for (double r : ratios()) {
    const double psi = TypeParam::slope(1.0, r);
    const double upper = std::max(0.0, std::min(2.0 * r, 2.0));
    EXPECT_GE(psi, 0.0) << "r = " << r;
    EXPECT_LE(psi, upper) << "r = " << r;
    // Sweby's second-order part: at least minmod's min(r, 1) for r > 0.
    if (r > 0.0) {
      EXPECT_GE(psi, std::min(r, 1.0)) << "r = " << r;
    }
  }
  EXPECT_EQ(TypeParam::slope(1.0, 1.0), 1.0);  // psi(1) = 1: exact on linear data
  EXPECT_EQ(TypeParam::slope(0.125, 0.125), 0.125);
  EXPECT_EQ(TypeParam::slope(-3.0, -3.0), -3.0);
}

TYPED_TEST(Limiter, IsSymmetricAndOdd) {
  for (auto [a, b] : pairs()) {
    EXPECT_EQ(TypeParam::slope(a, b), TypeParam::slope(b, a)) << a << ", " << b;
    EXPECT_EQ(TypeParam::slope(-a, -b), -TypeParam::slope(a, b)) << a << ", " << b;
  }
}

TYPED_TEST(Limiter, VanishesAtExtrema) {
  for (auto [a, b] : pairs())
    if (a * b <= 0.0) {
      EXPECT_EQ(TypeParam::slope(a, b), 0.0) << a << ", " << b;
    }
  EXPECT_EQ(TypeParam::slope(0.0, 0.0), 0.0);
  EXPECT_EQ(TypeParam::slope(-0.0, 2.0), 0.0);
  EXPECT_EQ(TypeParam::slope(2.0, -0.0), 0.0);
}

TYPED_TEST(Limiter, LookupByNameCallsWithThisType) {
  const std::string_view name = TypeParam::name;
  EXPECT_TRUE(with_limiter(name, [](auto l) { return std::is_same_v<decltype(l), TypeParam>; }));
  int calls = 0;
  bool right_type = false;
  with_limiter(name, [&](auto l) {  // void-returning callable: the other branch of with_limiter
    ++calls;
    right_type = std::is_same_v<decltype(l), TypeParam>;
  });
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(right_type);
}

TEST(Limiters, KnownValues) {
  EXPECT_EQ(Minmod::slope(1.0, 2.0), 1.0);
  EXPECT_EQ(Woodward::slope(1.0, 2.0), 1.5);
  EXPECT_EQ(Superbee::slope(1.0, 2.0), 2.0);
  EXPECT_DOUBLE_EQ(VanLeer::slope(1.0, 2.0), 4.0 / 3.0);

  EXPECT_EQ(Minmod::slope(1.0, 3.0), 1.0);
  EXPECT_EQ(Woodward::slope(1.0, 3.0), 2.0);
  EXPECT_EQ(Superbee::slope(1.0, 3.0), 2.0);
  EXPECT_EQ(VanLeer::slope(1.0, 3.0), 1.5);

  // r = 1/2 distinguishes superbee's other branch min(2p, q); r = 10 the saturation at 2.
  EXPECT_EQ(Minmod::slope(1.0, 0.5), 0.5);
  EXPECT_EQ(Woodward::slope(1.0, 0.5), 0.75);
  EXPECT_EQ(Superbee::slope(1.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(VanLeer::slope(1.0, 0.5), 2.0 / 3.0);
  EXPECT_EQ(Woodward::slope(1.0, 10.0), 2.0);
  EXPECT_EQ(Superbee::slope(1.0, 10.0), 2.0);
  EXPECT_DOUBLE_EQ(VanLeer::slope(1.0, 10.0), 20.0 / 11.0);
}

TEST(Limiters, OrderedFromDiffusiveToCompressive) {
  // minmod <= van Leer <= Woodward <= superbee for same-sign differences
  // (2r/(1+r) <= (1+r)/2 because (1-r)^2 >= 0).
  for (double a : {0.01, 0.3, 1.0, 2.0, 7.0})
    for (double b : {0.01, 0.2, 0.5, 1.0, 1.7, 3.0, 50.0}) {
      const double mm = Minmod::slope(a, b), vl = VanLeer::slope(a, b), wd = Woodward::slope(a, b),
                   sb = Superbee::slope(a, b);
      EXPECT_LE(mm, wd) << a << ", " << b;
      EXPECT_LE(wd, sb) << a << ", " << b;
      EXPECT_LE(mm, vl) << a << ", " << b;
      EXPECT_LE(vl, wd) << a << ", " << b;
    }
}

TEST(Limiters, NamesAndLookup) {
  const std::vector<std::string_view> expected = {"minmod", "woodward", "superbee", "vanleer"};
  EXPECT_EQ(limiter_names(), expected);
  for (std::string_view n : limiter_names())
    EXPECT_EQ(with_limiter(n, [](auto l) { return std::string(decltype(l)::name); }), std::string(n));
  EXPECT_EQ(with_limiter("superbee", [](auto l) { return decltype(l)::slope(1.0, 2.0); }), 2.0);
}

TEST(Limiters, UnknownNameThrows) {
  EXPECT_THROW(with_limiter("MinMod", [](auto) { return 1; }), std::invalid_argument);
  EXPECT_THROW(with_limiter("", [](auto) { return 1; }), std::invalid_argument);
  bool called = false;
  EXPECT_THROW(with_limiter("van_leer", [&](auto) { called = true; }), std::invalid_argument);
  EXPECT_FALSE(called);
}
