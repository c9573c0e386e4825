#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "rbc/config.hpp"
#include "rbc/h5.hpp"
#include "rbc/membrane_file.hpp"
#include "schema.hpp"
#include "test_support.hpp"

using namespace rbc;
namespace fs = std::filesystem;

namespace {
fs::path tmpdir() {
  auto d = fs::temp_directory_path() / ("rbc_test_io_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

MembraneFileData sample() {
  const auto s = test::sphere(200);
  MembraneFileData d;
  d.topo = s.topo;
  d.sphere = s.x;
  d.rest = test::perturbed(s.x, 0.1, 3u);
  d.ref = MembraneReference::from_sphere(s.topo, s.x, 0.6);
  d.ref.rest_angle = hinge_angles(s.topo, d.rest);
  d.moduli = MembraneModuli::defaults();
  d.moduli.bending = BendingForm::published;
  d.radius = 3.1;
  d.reduced_volume = 0.6;
  auto topo = std::make_shared<const Topology>(s.topo);
  d.energies = Membrane(topo, d.ref, d.moduli).energies(d.rest);
  d.program = "test";
  d.version = "v-test";
  d.config_toml = "[mesh]\nnodes = 200\n";
  return d;
}
}  // namespace

TEST(MembraneFile, WriteReadRoundTripIsIdentical) {
  const auto path = (tmpdir() / "m.h5").string();
  const auto d = sample();
  write_membrane_file(path, d);
  const auto r = read_membrane_file(path);
  EXPECT_TRUE((r.rest.array() == d.rest.array()).all());
  EXPECT_TRUE((r.sphere.array() == d.sphere.array()).all());
  EXPECT_EQ(r.topo.triangles, d.topo.triangles);
  EXPECT_EQ(r.topo.edges, d.topo.edges);
  EXPECT_EQ(r.ref.spring_length, d.ref.spring_length);
  EXPECT_EQ(r.ref.triangle_area, d.ref.triangle_area);
  EXPECT_EQ(r.ref.rest_angle, d.ref.rest_angle);
  EXPECT_EQ(r.ref.A0, d.ref.A0);
  EXPECT_EQ(r.ref.V0, d.ref.V0);
  EXPECT_EQ(r.moduli.bending, BendingForm::published);
  EXPECT_DOUBLE_EQ(r.moduli.K_S, d.moduli.K_S);
  EXPECT_DOUBLE_EQ(r.moduli.K_B, d.moduli.K_B);
  EXPECT_DOUBLE_EQ(r.moduli.K_a, d.moduli.K_a);
  EXPECT_DOUBLE_EQ(r.moduli.K_A, d.moduli.K_A);
  EXPECT_DOUBLE_EQ(r.moduli.K_V, d.moduli.K_V);
  EXPECT_EQ(r.moduli.kappa_per_KB, d.moduli.kappa_per_KB);
  EXPECT_EQ(r.config_toml, d.config_toml);
  EXPECT_EQ(r.version, d.version);
  for (size_t i = 0; i < d.energies.values.size(); ++i)
    EXPECT_DOUBLE_EQ(r.energies.values[i], d.energies.values[i]);
  // no temporary file left behind
  for (const auto& e : fs::directory_iterator(fs::path(path).parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(MembraneFile, RejectsWrongOrDamagedFiles) {
  const auto dir = tmpdir();
  const auto txt = (dir / "not.h5").string();
  std::ofstream(txt) << "hello";
  EXPECT_THROW(read_membrane_file(txt), io::IoError);
  EXPECT_THROW(read_membrane_file((dir / "missing.h5").string()), io::IoError);
  // wrong schema version
  const auto p = (dir / "v.h5").string();
  write_membrane_file(p, sample());
  {
    hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    h5::Location(f, p, "/").attr("schema_version", std::int64_t{99});
    H5Fclose(f);
  }
  try {
    read_membrane_file(p);
    FAIL() << "expected an error";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("schema version 99"), std::string::npos) << e.what();
  }
}

// Issue #13, item 3: every value of a membrane file is checked (a NaN node position crashed
// analyse_disc; a negative K_S or a zero rest length was accepted).
TEST(MembraneFile, RejectsOutOfRangeValues) {
  const auto dir = tmpdir();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::string, std::function<void(MembraneFileData&)>>> cases = {
      {"positions: value nan at node 7", [&](MembraneFileData& d) { d.rest(1, 7) = nan; }},
      {"positions: value inf at node 0", [&](MembraneFileData& d) { d.rest(0, 0) = inf; }},
      {"sphere_positions", [&](MembraneFileData& d) { d.sphere(2, 3) = nan; }},
      {"spring_length[4] = 0", [&](MembraneFileData& d) { d.ref.spring_length[4] = 0.0; }},
      {"triangle_area[2] = -1", [&](MembraneFileData& d) { d.ref.triangle_area[2] = -1.0; }},
      {"rest_angle[0] = 7", [&](MembraneFileData& d) { d.ref.rest_angle[0] = 7.0; }},
      {"A0 and V0 must be positive", [&](MembraneFileData& d) { d.ref.V0 = nan; }},
      {"K_S_N_per_m = -", [&](MembraneFileData& d) { d.moduli.K_S = -d.moduli.K_S; }},
      {"K_S_N_per_m must be positive", [&](MembraneFileData& d) { d.moduli.K_S = 0; }},
      {"K_V_N_per_m2 = inf", [&](MembraneFileData& d) { d.moduli.K_V = inf; }},
      {"reduced_volume", [&](MembraneFileData& d) { d.reduced_volume = 2.0; }},
  };
  int k = 0;
  for (const auto& [want, edit] : cases) {
    auto d = sample();
    edit(d);
    const auto p = (dir / ("bad" + std::to_string(k++) + ".h5")).string();
    write_membrane_file(p, d);
    try {
      read_membrane_file(p);
      ADD_FAILURE() << "accepted: " << want;
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
}

TEST(Config, DefaultsAndOverrides) {
  const auto c = config::Config::load(shapegen::schema(), "", {"membrane.K_S=2e-6", "membrane.bending=published", "mesh.nodes=600"});
  EXPECT_DOUBLE_EQ(c.real("membrane.K_S"), 2e-6);
  EXPECT_EQ(c.string("membrane.bending"), "published");
  EXPECT_EQ(c.integer("mesh.nodes"), 600);
  EXPECT_DOUBLE_EQ(c.real("membrane.K_B"), 1e-10);
  // resolved config round-trips through its TOML echo
  const auto back = config::Config::from_string(shapegen::schema(), c.to_toml(), "echo");
  EXPECT_EQ(back.to_toml(), c.to_toml());
  // strings with quotes, backslashes and control characters too (fuzz_config found a value of
  // five backslashes that the echo wrote unescaped, so that it read back as another value)
  const std::string odd = "a\\\\\\\\\\nb \"q\" \t\x01 end";
  const auto d = config::Config::from_string(shapegen::schema(),
                                             "[output]\ndir = \"a\\\\\\\\\\\\\\\\\\\\nb \\\"q\\\" \\t\\u0001 end\"\n", "odd");
  EXPECT_EQ(d.string("output.dir"), odd);
  const auto d2 = config::Config::from_string(shapegen::schema(), d.to_toml(), "echo");
  EXPECT_EQ(d2.string("output.dir"), odd);
  EXPECT_EQ(d2.to_toml(), d.to_toml());
}

// What --continue compares and re-applies: the differing keys outside a prefix, each named with
// both values, and a prefix's keys as exact overrides (a real that is not a short decimal and a
// string with quotes survive the round trip).
TEST(Config, DifferencesAndOverridesFor) {
  const auto& sc = shapegen::schema();
  const auto a = config::Config::load(sc, "", {"membrane.K_S=2e-6", "output.dir=\"x \\\"y\\\"\"", "minimizer.ftol_rel=0.1"});
  const auto b = config::Config::load(sc, "", {"membrane.K_S=3e-6", "output.dir=other", "minimizer.ftol_rel=0.1"});
  EXPECT_TRUE(a.differences(a, "").empty());
  const auto d = a.differences(b, "output.");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "membrane.K_S = 1.9999999999999999e-06 (other: 3.0000000000000001e-06)");
  EXPECT_EQ(a.differences(b, "").size(), 2u);
  auto c = b;
  c.apply_overrides(a.overrides_for("output."));
  c.apply_overrides(a.overrides_for("minimizer."));
  EXPECT_EQ(c.string("output.dir"), "x \"y\"");
  const auto left = c.differences(a, "");
  ASSERT_EQ(left.size(), 1u);  // only K_S was not carried over
  EXPECT_EQ(left[0].rfind("membrane.K_S", 0), 0u);
  c.apply_overrides(a.overrides_for("membrane.K_S"));
  EXPECT_TRUE(c.differences(a, "").empty());
  EXPECT_EQ(c.to_toml(), a.to_toml());
}

namespace {
std::string error_of(const std::string& toml, std::vector<std::string> over = {}) {
  const auto p = (tmpdir() / "c.toml").string();
  std::ofstream(p) << toml;
  try {
    config::Config::load(shapegen::schema(), p, over);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, ErrorsNameFileKeyAndExpectation) {
  auto e = error_of("[membrane]\nK_Q = 1\n");
  EXPECT_NE(e.find("unknown key 'membrane.K_Q'"), std::string::npos) << e;
  EXPECT_NE(e.find("membrane.K_S"), std::string::npos) << "must list the valid keys: " << e;
  EXPECT_NE(e.find("c.toml"), std::string::npos) << e;
  e = error_of("[membrane]\nK_S = -1e-6\n");
  EXPECT_NE(e.find("'membrane.K_S': expected a positive number (N/m)"), std::string::npos) << e;
  e = error_of("[mesh]\nradius = 0\n");
  EXPECT_NE(e.find("'mesh.radius'"), std::string::npos) << e;
  e = error_of("[membrane]\nreduced_volume = 1.2\n");
  EXPECT_NE(e.find("(0, 1]"), std::string::npos) << e;
  e = error_of("[mesh]\nnodes = 11\n");
  EXPECT_NE(e.find("expected a number in [12, 200000], got 11"), std::string::npos) << e;
  e = error_of("[mesh]\nnodes = 6.5\n");
  EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;
  e = error_of("[membrane]\nbending = \"kantor\"\n");
  EXPECT_NE(e.find("one of: helfrich, published"), std::string::npos) << e;
  e = error_of("[membrane\nK_S = 1\n");
  EXPECT_NE(e.find("does not parse"), std::string::npos) << e;
  e = error_of("", {"membrane.K_V=-3"});
  EXPECT_NE(e.find("command line override"), std::string::npos) << e;
}
