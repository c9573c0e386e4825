// Validation: the default rest shape is the biconcave discocyte (issue criteria); the
// published bending form's result is reported as what it is.
#include <gtest/gtest.h>

#include "rbc/measures.hpp"
#include "rbc/membrane.hpp"
#include "rest_shape.hpp"
#include "test_support.hpp"

using namespace rbc;

namespace {
struct Result {
  DiscShape shape;
  double V_ratio, A_ratio;
  Points x;
};

Result run(BendingForm form, int nodes = 954, const std::string& start = "oblate") {
  const auto s = test::sphere(nodes);
  auto topo = std::make_shared<const Topology>(s.topo);
  auto mod = MembraneModuli::defaults();
  mod.bending = form;
  const auto ref = MembraneReference::from_sphere(*topo, s.x, 0.6);
  const Membrane m(topo, ref, mod);
  shapegen::MinimizerOptions opt;
  opt.start = start;
  opt.progress_every = 0;
  auto r = shapegen::minimize_rest_shape(m, shapegen::initial_shape(s.x, opt.start, 0.6), opt, nullptr);
  const auto& last = r.history.back();
  return {analyse_disc(*topo, r.x), last.volume_ratio, last.area_ratio, r.x};
}

void print(const char* what, const Result& r) {
  const auto& d = r.shape;
  std::printf("%s: diameter %.3f, max thickness %.3f, centre %.3f (ratio %.3f), dimples %.3f/%.3f, "
              "mirror %.3f, outer-radius variation %.2f%%, V/V0 %.4f, A/A0 %.5f\n",
              what, d.diameter, d.max_thickness, d.center_thickness, d.center_thickness / d.max_thickness,
              d.dimple_top, d.dimple_bottom, d.mirror_mismatch, 100 * d.outer_radius_variation, r.V_ratio,
              r.A_ratio);
}
}  // namespace

TEST(RestShape, DefaultHelfrichIsBiconcaveDiscocyte) {
  const auto r = run(BendingForm::helfrich);
  print("helfrich 954", r);
  const auto& d = r.shape;
  EXPECT_LT(d.outer_radius_variation, 0.03);
  EXPECT_LT(d.center_thickness, 0.6 * d.max_thickness);
  EXPECT_GE(d.dimple_top, 0.2);
  EXPECT_GE(d.dimple_bottom, 0.2);
  EXPECT_LE(d.mirror_mismatch, 0.1);
  EXPECT_LE(std::abs(r.A_ratio - 1), 0.01);
  EXPECT_LE(std::abs(r.V_ratio - 1), 0.05);
  EXPECT_GT(d.diameter, 7.0);
  EXPECT_LT(d.diameter, 8.0);
  EXPECT_GT(d.max_thickness, 2.0);
  EXPECT_LT(d.max_thickness, 2.5);
  EXPECT_TRUE(d.is_biconcave());
}

TEST(RestShape, SphereStartReachesTheSameDiscocyte) {
  const auto r = run(BendingForm::helfrich, 954, "sphere");
  print("helfrich 954 sphere start", r);
  EXPECT_TRUE(r.shape.is_biconcave());
}

TEST(RestShape, QuickPresetNodeCountIsBiconcave) {
  const auto r = run(BendingForm::helfrich, 600);
  print("helfrich 600", r);
  EXPECT_TRUE(r.shape.is_biconcave());
}

// Finding (MODEL.md section 1): the published bending form with the table's moduli gives a
// flattened elliptical disc with a shallow dimple, not the biconcave discocyte.
TEST(RestShape, PublishedFormIsNotBiconcave) {
  const auto r = run(BendingForm::published);
  print("published 954", r);
  EXPECT_FALSE(r.shape.is_biconcave());
  EXPECT_GT(r.shape.center_thickness / r.shape.max_thickness, 0.6);
}

TEST(RestShape, SameInputSameOutput) {
  const auto a = run(BendingForm::helfrich, 300), b = run(BendingForm::helfrich, 300);
  EXPECT_TRUE((a.x.array() == b.x.array()).all());
}
