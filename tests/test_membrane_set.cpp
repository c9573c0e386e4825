// The named membrane parameter sets (shapegen/membrane_set.hpp, MODEL.md section 6): which keys
// a set resolves, that a given key overrides it, and the stress-free reference of a shape.
#include <gtest/gtest.h>

#include <cmath>

#include "membrane_set.hpp"
#include "rbc/units.hpp"
#include "schema.hpp"
#include "test_support.hpp"

using namespace rbc;

TEST(MembraneSet, SeedLeavesTheSchemaDefaults) {
  auto cfg = config::Config::load(shapegen::schema(), "", {});
  const std::string before = cfg.to_toml();
  shapegen::apply_membrane_set(cfg);
  EXPECT_EQ(cfg.to_toml(), before);
  const MembraneModuli m = shapegen::moduli_from_config(cfg);
  EXPECT_EQ(m.stretching, StretchingForm::harmonic);
  EXPECT_DOUBLE_EQ(m.K_B, 1e-10 * units::N);  // kappa = 0: K_B as given
}

TEST(MembraneSet, PhysiologicalResolvesItsKeysAndAGivenKeyOverrides) {
  auto cfg = config::Config::load(shapegen::schema(), "", {"membrane.model=physiological", "membrane.K_a=0.05",
                                                           "membrane.K_A=0.45"});
  const auto said = shapegen::apply_membrane_set(cfg);
  // the given key that departs from the set is said; one given at the set's value is not
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0], "membrane.K_a = 0.05, given, instead of the physiological set's 0.03");
  EXPECT_EQ(cfg.string("membrane.stretching"), "wlc-pow");
  EXPECT_DOUBLE_EQ(cfg.real("membrane.mu0"), 6.3e-6);
  EXPECT_DOUBLE_EQ(cfg.real("membrane.kappa"), 2.4e-19);
  EXPECT_DOUBLE_EQ(cfg.real("membrane.K_A"), 0.45);
  EXPECT_DOUBLE_EQ(cfg.real("membrane.K_V"), 1e4);
  EXPECT_DOUBLE_EQ(cfg.real("membrane.K_a"), 0.05);  // given: not the set's 0.03
  // the resolved config says what ran (a rerun from the echo gives the same moduli)
  EXPECT_NE(cfg.to_toml().find("stretching = \"wlc-pow\""), std::string::npos);
  const MembraneModuli m = shapegen::moduli_from_config(cfg);
  EXPECT_EQ(m.stretching, StretchingForm::wlc_pow);
  EXPECT_NEAR(m.kappa() / units::J, 2.4e-19, 1e-30);
  EXPECT_NEAR(m.shear_modulus() / units::N_per_m, 6.3e-6, 1e-18);
  // kappa with the published form is refused (that form takes K_B)
  auto bad = config::Config::load(shapegen::schema(), "", {"membrane.model=physiological", "membrane.bending=published"});
  shapegen::apply_membrane_set(bad);
  EXPECT_THROW(shapegen::moduli_from_config(bad), config::ConfigError);
}

TEST(MembraneSet, StressFreeReferenceMakesEveryInPlaneAndBulkTermZeroOnTheShape) {
  const SurfaceMesh s = test::sphere(162);
  auto topo = std::make_shared<const Topology>(s.topo);
  // a deformed shape: the sphere squashed and sheared
  Points x = s.x;
  for (Eigen::Index i = 0; i < x.cols(); ++i) x.col(i) = Eigen::Vector3d(1.2 * x(0, i) + 0.3 * x(2, i), x(1, i), 0.6 * x(2, i));
  const MembraneReference ref = shapegen::stress_free_reference(*topo, x);
  EXPECT_NEAR(ref.V0, enclosed_volume(*topo, x), 1e-12);
  auto cfg = config::Config::load(shapegen::schema(), "", {"membrane.model=physiological"});
  shapegen::apply_membrane_set(cfg);
  const Membrane m(topo, ref, shapegen::moduli_from_config(cfg));
  const EnergyBreakdown e = m.energies(x);
  for (size_t k = 0; k < e.names.size(); ++k)
    if (e.names[k] != "bending") EXPECT_NEAR(e.values[k], 0.0, 1e-12) << e.names[k];
}
