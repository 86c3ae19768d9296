// io/handoff.hpp: a Result and a ResumeState cross from the reading child to its parent bit for bit,
// and a report cut short is an error, never values made up.
#include "chute/io/handoff.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace chute;

namespace {

template <class A>
bool same_bits(const A& a, const A& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * std::size_t(a.size())) == 0;
}

Result full_result() {
  Result r;
  r.x = Eigen::ArrayXd::LinSpaced(4, 0.125, 0.875);
  r.time = {0.0, 0.5};
  r.h = Eigen::ArrayXXd::Random(2, 4).abs();
  r.u = Eigen::ArrayXXd::Random(2, 4);
  int k = 0;
  for (const SeriesQuantity& q : series_quantities) r.series.*q.column = {double(k++), -0.0, undefined};
  r.materials = {"grey", "wei\xc3\x9f"};
  r.strata = Eigen::ArrayXXd::Random(4, 4);
  r.isochrons = Eigen::ArrayXXd::Random(2, 4);
  r.isochron_time = {0.25, 0.5};
  r.events = {0.9, 4.46, undefined};
  r.steps = 1234, r.complete = true;
  r.scenario_toml = std::string("[channel]\nlength = 2.0\n\0tail", 28), r.message = "";
  r.provenance = {"1.2.3", "Release", "abc", "gcc", "host", "2026-12-15T09:00:00Z", "2026-12-15T09:00:02Z", 3};
  return r;
}

}  // namespace

TEST(Handoff, AResultCrossesBitForBit) {
  const Result r = full_result();
  handoff::Packer p;
  handoff::pack(p, r);
  handoff::Unpacker u(p.bytes);
  const Result back = handoff::unpack_result(u);
  EXPECT_TRUE(u.done());
  EXPECT_TRUE(same_bits(back.x, r.x) && same_bits(back.time, r.time) && same_bits(back.h, r.h) &&
              same_bits(back.u, r.u));
  EXPECT_EQ(back.h.rows(), 2);
  EXPECT_EQ(back.strata.rows(), 4);
  EXPECT_EQ(back.isochrons.rows(), 2);
  for (const SeriesQuantity& q : series_quantities)
    EXPECT_TRUE(same_bits(back.series.*q.column, r.series.*q.column)) << q.name;
  EXPECT_EQ(back.materials, r.materials);
  EXPECT_TRUE(same_bits(back.strata, r.strata) && same_bits(back.isochrons, r.isochrons));
  EXPECT_TRUE(same_bits(back.isochron_time, r.isochron_time));
  for (const EventQuantity& e : event_quantities)
    EXPECT_EQ(std::memcmp(&(back.events.*e.member), &(r.events.*e.member), sizeof(double)), 0) << e.name;
  EXPECT_EQ(back.steps, 1234);
  EXPECT_TRUE(back.complete);
  EXPECT_EQ(back.scenario_toml, r.scenario_toml);  // a NUL inside is kept
  for (const ProvenanceQuantity& q : provenance_quantities)
    EXPECT_EQ(back.provenance.*q.member, r.provenance.*q.member);
  EXPECT_EQ(back.provenance.restarts, 3);
}

TEST(Handoff, EmptyArraysKeepTheirShape) {  // an interrupted run before its first snapshot: h is 0 x cells
  Result r = full_result();
  r.time.clear(), r.h.resize(0, 4), r.u.resize(0, 4), r.strata.resize(0, 4);
  handoff::Packer p;
  handoff::pack(p, r);
  handoff::Unpacker u(p.bytes);
  const Result back = handoff::unpack_result(u);
  EXPECT_EQ(back.h.rows(), 0);
  EXPECT_EQ(back.h.cols(), 4);
  EXPECT_EQ(back.u.cols(), 4);
  EXPECT_EQ(back.strata.cols(), 4);
}

TEST(Handoff, AResumeStateCrossesBitForBit) {
  ResumeState s;
  s.time = 0.3, s.steps = 40, s.next_output = 1, s.next_sample = 0.35, s.speed = 2.5, s.released = 1e-3;
  s.outflow = -0.0, s.initial_volume = 0.0, s.events = {undefined, undefined, undefined};
  s.h = Eigen::ArrayXd::Random(8), s.m = Eigen::ArrayXd::Random(8), s.u = Eigen::ArrayXd::Random(8);
  s.tracers = Eigen::ArrayXXd::Random(2, 8), s.isochrons = Eigen::ArrayXXd::Zero(2, 8);
  s.isochron_time = Eigen::ArrayXd::Constant(2, undefined);
  handoff::Packer p;
  handoff::pack(p, s);
  handoff::Unpacker u(p.bytes);
  const ResumeState back = handoff::unpack_resume(u);
  EXPECT_TRUE(u.done());
  EXPECT_EQ(back.steps, 40);
  EXPECT_EQ(back.next_output, 1);
  EXPECT_EQ(std::memcmp(&back.outflow, &s.outflow, sizeof(double)), 0);  // -0 stays -0
  EXPECT_EQ(back.next_sample, 0.35);
  EXPECT_EQ(back.speed, 2.5);
  EXPECT_EQ(back.time, 0.3);
  EXPECT_TRUE(same_bits(back.h, s.h) && same_bits(back.m, s.m) && same_bits(back.u, s.u));
  EXPECT_TRUE(same_bits(back.tracers, s.tracers) && same_bits(back.isochrons, s.isochrons));
  EXPECT_TRUE(same_bits(back.isochron_time, s.isochron_time));
}

TEST(Handoff, AReportCutShortIsAnError) {
  handoff::Packer p;
  handoff::pack(p, full_result());
  for (const std::size_t keep : {std::size_t(0), std::size_t(7), std::size_t(100), p.bytes.size() - 1}) {
    const std::string cut = p.bytes.substr(0, keep);
    handoff::Unpacker u(cut);
    EXPECT_THROW(handoff::unpack_result(u), std::runtime_error) << keep;
  }
  handoff::Packer huge;  // a count that promises more than the rest holds is refused before allocating
  huge.count(std::numeric_limits<std::uint64_t>::max());
  handoff::Unpacker u(huge.bytes);
  EXPECT_THROW(u.reals(), std::runtime_error);
}
