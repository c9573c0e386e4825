// flowsolver's scene (flowsolver/scene.cpp, build_scene and its one function per section of
// the scene file): a few scenes built and stepped once, their digests compared with the ones
// the code gave before build_scene was split into those functions (issue #34, item 5: same
// scenes, bit for bit).
//
// What each digest covers:
//   log       build_scene's log text (the run-size lines, the geometry, the sound speed, cells)
//   config    the resolved scene (Scene::cfg as TOML, what scene.toml holds)
//   scene     the Scene's numbers: the SPH parameters (every field, the species), the box, the
//             flow length, the section, the stop limits, the wall penalty, the shear rate, the
//             cells (placed shapes, each cell's moduli, the volume coupling, the seed counts)
//   built     every particle field after the seeding
//   resume    the scene numbers of the same scene built for a resume (no seeding, seeded_dp)
//   step      every particle field after the first step of a Runner (run.max_steps = 1)
// The temporary paths (they hold the process id) are replaced by "<tmp>" before hashing.
// The step's digest depends on the compiler and its flags (floating point): the values below
// are this repository's build (GCC, build type of the CMake cache); regenerate them (the test
// prints them) only for a deliberate change of the numbers, never to hide a refactoring's.
#include <gtest/gtest.h>

#include <omp.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cells_support.hpp"
#include "rbc/io.hpp"
#include "runner.hpp"

using namespace rbc;
namespace fs = std::filesystem;

namespace {

std::string tmpdir(const std::string& name) { return test::fresh_dir("rbc_scene_", name); }

// `text` with every occurrence of `what` replaced by "<tmp>".
std::string anonymise(std::string text, const std::string& what) {
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at))
    text.replace(at, what.size(), "<tmp>");
  return text;
}

std::string text_digest(const std::string& s) {
  io::Digest h;
  h.bytes(s.data(), s.size());
  return h.hex();
}

std::string particles_digest(sph::ParticleSet& p) {
  io::Digest h;
  p.for_each_field([&h](const char* name, auto& v) {
    h.bytes(name, std::strlen(name));
    h.value(static_cast<std::uint64_t>(v.size()));
    h.bytes(v.data(), sizeof(v[0]) * v.size());
  });
  return h.hex();
}

std::string scene_digest(const flow::Scene& sc) {
  io::Digest h;
  const auto& p = sc.sph;
  for (double v : {p.dp, p.h, p.c, p.p_background, p.delta, p.cfl, p.visc, p.force, p.skin, p.contact,
                   p.contact_range, p.contact_range_wall, p.mu_explicit})
    h.value(v);
  h.value(static_cast<int>(p.kernel));
  for (bool b : {p.diffusion_across, p.contact_surface, p.mixed_precision}) h.value(b);
  for (const auto& s : p.species) {
    h.value(s.rho0);
    h.value(s.mu);
    for (int k = 0; k < 3; ++k) h.value(s.g[k]);
  }
  for (int a = 0; a < 3; ++a) {
    h.value(sc.box.lo[a]);
    h.value(sc.box.hi[a]);
    h.value(sc.box.periodic[a]);
  }
  for (double v : {sc.flow_length, sc.section_x, sc.max_density_error, sc.end_time, sc.wall_penalty,
                   sc.wall_penalty_depth, sc.shear_rate()})
    h.value(v);
  h.bytes(sc.type.data(), sc.type.size());
  h.value(sc.profile.has_value());
  h.value(sc.channel.has_value());
  if (sc.channel)
    for (double v : {sc.channel->length, sc.channel->height, sc.channel->width, sc.channel->plate_velocity}) h.value(v);
  h.value(static_cast<std::uint64_t>(sc.surface.x.cols()));
  h.bytes(sc.surface.x.data(), sizeof(double) * static_cast<size_t>(sc.surface.x.size()));
  for (const auto& t : sc.surface.triangles) h.value(t);
  h.bytes(sc.membrane_digest.data(), sc.membrane_digest.size());
  h.value(sc.cells != nullptr);
  if (sc.cells) {
    const auto& c = *sc.cells;
    h.value(static_cast<std::uint64_t>(c.count()));
    h.value(c.volume_coupling());
    for (const auto& x : c.placed_shapes()) h.bytes(x.data(), sizeof(double) * static_cast<size_t>(x.size()));
    for (size_t k = 0; k < c.count(); ++k) {
      const auto& m = c.membrane(k).moduli();
      for (double v : {m.K_S, m.K_B, m.K_a, m.K_A, m.K_V, m.kappa_per_KB}) h.value(v);
    }
    for (const auto& s : c.seed_stats()) {
      h.value(static_cast<std::uint64_t>(s.cytoplasm));
      h.value(s.fill_volume);
      h.value(s.mass_ratio);
      h.value(s.clearance);
    }
  }
  return h.hex();
}

struct Digests {
  std::string log, config, scene, built, resume, step;
};

// `over` with the run's output directory appended; `tmp` the paths to anonymise.
Digests digests(std::vector<std::string> over, const std::vector<std::string>& tmp, const std::string& name) {
  omp_set_num_threads(1);
  const std::string out = tmpdir(name);
  over.push_back("run.output_dir=" + out);
  over.push_back("run.threads=1");
  over.push_back("run.vtk=false");
  over.push_back("run.checkpoint_interval=0");
  over.push_back("run.max_steps=1");
  over.push_back("run.max_memory=8");  // the log names the limit: not the machine's memory
  auto cfg = config::Config::load(flow::schema(), "", over);
  flow::resolve_paths(cfg);
  auto clean = [&](std::string s) {
    s = anonymise(s, fs::canonical(out).string());
    for (const auto& t : tmp) s = anonymise(s, t);
    return s;
  };
  Digests d;
  {
    sph::ParticleSet p;
    std::ostringstream log;
    const auto sc = flow::build_scene(cfg, true, p, log);
    d.log = text_digest(clean(log.str()));
    d.config = text_digest(clean(sc.cfg.to_toml()));
    d.scene = scene_digest(sc);
    d.built = particles_digest(p);
    sph::ParticleSet none;
    std::ostringstream log2;
    const auto rs = flow::build_scene(cfg, false, none, log2, sc.sph.dp);
    EXPECT_EQ(none.size(), 0u);
    d.resume = scene_digest(rs) + " " + text_digest(clean(log2.str()));
  }
  std::ostringstream log;
  flow::Runner r(cfg, log);
  EXPECT_EQ(r.run(), flow::RunStatus::finished) << r.message();
  EXPECT_EQ(r.solver().steps, 1);
  d.step = particles_digest(r.particles());
  std::printf("    {\"%s\", \"%s\", \"%s\", \"%s\", \"%s\", \"%s\"},  // %s\n", d.log.c_str(), d.config.c_str(),
              d.scene.c_str(), d.built.c_str(), d.resume.c_str(), d.step.c_str(), name.c_str());
  return d;
}

void expect(const Digests& got, const Digests& want) {
  EXPECT_EQ(got.log, want.log) << "build_scene's log";
  EXPECT_EQ(got.config, want.config) << "the resolved scene";
  EXPECT_EQ(got.scene, want.scene) << "the scene's numbers";
  EXPECT_EQ(got.built, want.built) << "the seeded particles";
  EXPECT_EQ(got.resume, want.resume) << "the scene built for a resume";
  EXPECT_EQ(got.step, want.step) << "the particles after the first step";
}

const std::string& membrane() { return test::quick_membrane_file(); }

}  // namespace

TEST(SceneSections, CapillaryPlasma) {
  expect(digests({"capillary.length=12", "capillary.inlet_diameter=8", "capillary.outlet_diameter=7",
                  "capillary.constriction_diameter=5", "capillary.corner_radius=2", "capillary.constriction_x=6",
                  "sph.dp=0.5", "drive.inlet_pressure=2000", "drive.outlet_pressure=500"},
                 {}, "capillary"),
         {"d268805708d111ac", "9695f98732b26851", "9bfdb88fb13883a8", "3109c2d87e65d01a", "9bfdb88fb13883a8 02fa66b57ead9a32", "be727b9eabd6b972"});
}

TEST(SceneSections, CapillaryTrainOfCellsWithSubsteps) {
  expect(digests({"capillary.length=24", "capillary.constriction_diameter=8", "capillary.constriction_x=12",
                  "sph.dp=0.5", "cells.layout=train", "cells.count=2", "cells.l1=5", "cells.spacing=10",
                  "cells.kb_scales=1 2", "cells.area_scale=1.5", "sph.viscosity_substeps=true",
                  "cells.membrane_file=" + membrane(), "run.stop_when=first_cell_at_narrowest"},
                 {fs::path(membrane()).parent_path().string()}, "train"),
         {"827497aca712746e", "53852897186b2c85", "b1350583436c20f0", "00ae12d659bc4941", "c60d402fc88c11a0 16548118076ec055", "d8e05a56a03f68ec"});
}

TEST(SceneSections, ChannelShearWithCell) {
  expect(digests({"geometry.type=channel", "channel.length=12", "channel.height=9", "channel.width=10",
                  "channel.shear_stress=2", "run.end_strain=0.5", "sph.dp=0.5", "cells.layout=single",
                  "cells.axis=z", "cells.kb_scale=3", "cells.membrane_file=" + membrane()},
                 {fs::path(membrane()).parent_path().string()}, "channel_cell"),
         {"bc04392a483660ff", "90547d6591f88cc6", "6e6048724967e27b", "5856792db6304944", "f61eb5d2c1a9c46e feacee4e77851f27", "b926edbd88393aac"});
}

TEST(SceneSections, ChannelPlatesNoCells) {
  expect(digests({"geometry.type=channel", "channel.length=8", "channel.height=6", "channel.width=5",
                  "channel.plate_velocity=0.01", "channel.initial_shear=false", "sph.dp=0.5",
                  "sph.sound_speed=3", "sph.precision=double", "drive.inlet_pressure=0"},
                 {}, "channel"),
         {"b7408a542060df53", "44c37cb7e2b37683", "38cab1e72a381626", "ac322ef5ad9646fe", "38cab1e72a381626 339995a050574128", "81b762e090386ba0"});
}

TEST(SceneSections, SurfaceFileWithListOfCells) {
  // the wall of a straight tube, as a user's STL file (full precision)
  const std::string dir = tmpdir("stl");
  const flow::CapillaryProfile prof(flow::CapillaryParams{20, 10, 10, 10, 3.2, 0, 10});
  const auto surf = flow::build_capillary_surface(prof, 0.5);
  const std::string stl = dir + "/surface.stl";
  {
    std::ofstream f(stl);
    f.precision(17);
    f << "solid surface\n";
    for (const auto& t : surf.triangles) {
      f << "facet normal 0 0 0\nouter loop\n";
      for (int v : t) f << "vertex " << surf.x(0, v) << ' ' << surf.x(1, v) << ' ' << surf.x(2, v) << '\n';
      f << "endloop\nendfacet\n";
    }
    f << "endsolid surface\n";
  }
  expect(digests({"geometry.type=surface", "surface.file=" + stl, "surface.periodic_x=true", "sph.dp=0.5",
                  "cells.layout=list", "cells.centers=6 0 0; 14 0.3 0", "cells.axes=1 0 0; 1 0.2 0",
                  "cells.membrane_file=" + membrane(), "cells.contact_model=nodes"},
                 {fs::canonical(dir).string(), fs::path(membrane()).parent_path().string()}, "surface"),
         {"3e8c081d5bc6067b", "0785338627c9d7d7", "30de4e6a9da0264e", "fad634660eacd8a7", "a0bdf09c9223736c f235a2fc49726621", "1476dbcb1efa80a2"});
}
