// Red blood cells in flowsolver: placement, seeding, membrane forces from the same energy
// shapegen minimised, and the rest state.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "rbc/h5.hpp"
#include "rbc/io.hpp"
#include "rbc/measures.hpp"
#include "rbc/membrane_file.hpp"
#include "rest_shape.hpp"
#include "cells_support.hpp"
#include "runner.hpp"

using namespace rbc;
namespace fs = std::filesystem;

namespace {

std::string tmpdir(const std::string& name) { return test::fresh_dir("rbc_cells_", name); }
const std::string& membrane_file() { return test::quick_membrane_file(); }

config::Config scene(std::vector<std::string> over) { return config::Config::load(flow::schema(), "", over); }

std::vector<std::string> tube(const std::string& dir) {
  return {"capillary.length=16", "capillary.constriction_diameter=10", "capillary.constriction_x=8", "sph.dp=0.5",
          "cells.layout=single", "cells.membrane_file=" + membrane_file(), "run.vtk=false",
          "run.checkpoint_interval=0", "run.output_dir=" + dir};
}

}  // namespace

TEST(Cells, MembraneEnergyEqualsShapegenAndForcesBalance) {
  auto file = read_membrane_file(membrane_file());
  const double E_file = file.energies.total;
  flow::Cells cells(file, {{{8, 0, 0}, {1, 0, 0}, 1.0}});
  const auto x = cells.placed_shapes().front();
  const auto e = cells.membrane().energies(x);
  EXPECT_NEAR(e.total, E_file, 1e-9 * E_file);  // rotated and moved: equal to rounding
  for (size_t k = 0; k < e.values.size(); ++k)
    EXPECT_NEAR(e.values[k], file.energies.values[k], 1e-9 * E_file) << e.names[k];
  Points f(3, x.cols());
  cells.membrane().forces(x, f);
  const double fmax = f.colwise().norm().maxCoeff();
  Eigen::Vector3d F = f.rowwise().sum(), T = Eigen::Vector3d::Zero();
  for (long i = 0; i < x.cols(); ++i) T += Eigen::Vector3d(x.col(i)).cross(Eigen::Vector3d(f.col(i)));
  EXPECT_LT(F.norm(), 1e-10 * fmax * x.cols());
  EXPECT_LT(T.norm(), 1e-9 * fmax * x.cols());
  // the symmetry axis is turned to x: the cell is thin along x
  EXPECT_LT(extent(x, Eigen::Vector3d::UnitX()), 2.5);
  EXPECT_GT(extent(x, Eigen::Vector3d::UnitY()), 7.0);
}

TEST(Cells, CytoplasmFillsTheRestVolumeAndPlasmaIsCleared) {
  std::ostringstream log;
  flow::Runner r(scene(tube(tmpdir("fill"))), log);
  const auto& p = r.particles();
  const auto& cells = *r.scene().cells;
  double Vcyt = 0, Vmem = 0;
  size_t nm = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.species[i] == static_cast<std::uint8_t>(sph::Species::cytoplasm)) Vcyt += p.m[i] / p.rho[i];
    if (p.species[i] == static_cast<std::uint8_t>(sph::Species::membrane)) {
      Vmem += p.m[i] / p.rho[i];
      ++nm;
    }
  }
  EXPECT_EQ(nm, 600u);
  const double Vrest = enclosed_volume(cells.file().topo, cells.file().rest);
  EXPECT_NEAR((Vcyt + 0.5 * Vmem) / Vrest, 1.0, 0.01);  // MODEL.md: within 1 %
  ASSERT_FALSE(r.cell_rows().empty());
  EXPECT_EQ(r.cell_rows().back().wrong_side, 0);
}

// MODEL.md / issue: an RBC at rest in quiescent plasma keeps its rest shape over 0.05 ms.
TEST(Cells, RestingCellKeepsItsShape) {
  std::ostringstream log;
  auto v = tube(tmpdir("rest"));
  v.push_back("drive.inlet_pressure=0");
  v.push_back("run.end_time=0.05");
  v.push_back("run.output_interval=0.01");
  flow::Runner r(scene(v), log);
  ASSERT_EQ(r.run(), flow::RunStatus::finished) << r.message();
  const auto& rows = r.cell_rows();
  const auto& first = rows.front();
  double worst_DI = 0, worst_V = 0, worst_A = 0;
  long wrong = 0;
  for (const auto& row : rows) {
    worst_DI = std::max(worst_DI, std::abs(row.DI / first.DI - 1));
    worst_V = std::max(worst_V, std::abs(row.volume_rest_ratio - 1));
    worst_A = std::max(worst_A, std::abs(row.area_ratio / first.area_ratio - 1));
    wrong = std::max(wrong, row.wrong_side);
  }
  std::printf("resting cell over %.3f ms: max |DI/DI0 - 1| %.2e, |V/V0 - 1| %.2e, |A/A0 drift| %.2e, wrong side %ld\n",
              rows.back().time, worst_DI, worst_V, worst_A, wrong);
  EXPECT_LE(worst_DI, 0.01);
  EXPECT_LE(worst_V, 0.01);
  EXPECT_LE(worst_A, 0.01);
  EXPECT_EQ(wrong, 0);
}

TEST(Cells, BadPlacementAndInputsAreRefused) {
  std::ostringstream log;
  auto expect_msg = [&](std::vector<std::string> v, const std::string& want) {
    try {
      flow::Runner r(scene(v), log);
      ADD_FAILURE() << "expected an error containing: " << want;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  auto v = tube(tmpdir("bad1"));
  v.push_back("capillary.inlet_diameter=8.4");
  v.push_back("capillary.outlet_diameter=8.4");
  v.push_back("capillary.constriction_diameter=8.4");
  expect_msg(v, "of the wall; at least dp = 0.5");
  v = tube(tmpdir("bad2"));
  v.push_back("cells.layout=train");
  v.push_back("cells.count=2");
  v.push_back("cells.spacing=1.5");
  expect_msg(v, "cells 1 and 2 come within");
  v = tube(tmpdir("bad3"));
  v.push_back("cells.kb_scale=0");
  expect_msg(v, "cells.kb_scale");
  v = tube(tmpdir("bad3a"));
  v.push_back("cells.area_scale=-1");
  expect_msg(v, "cell 1: area scale (cells.area_scale) must be a positive factor");
  v = tube(tmpdir("bad3b"));
  v.push_back("cells.layout=list");
  v.push_back("cells.centers=4 0 0; 12 0 0");
  v.push_back("cells.kb_scales=1 -10");
  expect_msg(v, "cell 2: bending scale");
  v = tube(tmpdir("bad3c"));
  v.push_back("cells.layout=list");
  v.push_back("cells.centers=4 0; 12 0 0");
  expect_msg(v, "key 'cells.centers': expected");
  v = tube(tmpdir("bad3d"));
  v.push_back("cells.kb_scales=1 2");
  expect_msg(v, "key 'cells.kb_scales': 2 factors for 1 cells");
  v = tube(tmpdir("bad4"));
  const std::string junk = tmpdir("junk") + "/junk.h5";
  std::ofstream(junk) << "junk";
  v.push_back("cells.membrane_file=" + junk);
  expect_msg(v, "not an HDF5 file");
}

// An RBC in a straight periodic tube (d = 10 um) driven at the S2 pressure gradient moves
// downstream, deforms (DI +10 % or more), stays off the wall and keeps its contents.
TEST(Cells, DrivenCellMovesAndDeforms) {
  std::ostringstream log;
  auto v = tube(tmpdir("driven"));
  v.push_back("drive.inlet_pressure=" + std::to_string(1000.0 * 16.0 / 57.2));
  v.push_back("run.end_time=0.03");
  v.push_back("run.output_interval=0.01");
  flow::Runner r(scene(v), log);
  ASSERT_EQ(r.run(), flow::RunStatus::finished) << r.message();
  const auto& rows = r.cell_rows();
  const auto& a = rows.front();
  const auto& b = rows.back();
  const Points x = r.scene().cells->positions(r.particles(), r.scene().box, 0);
  double rmax = 0;
  for (long n = 0; n < x.cols(); ++n) rmax = std::max(rmax, std::hypot(x(1, n), x(2, n)));
  long wrong = 0;
  for (const auto& row : rows) wrong = std::max(wrong, row.wrong_side);
  std::printf("driven cell: x %.3f -> %.3f um, u %.4f m/s, DI %.4f -> %.4f (+%.1f%%), max radius %.3f um, wrong side %ld\n",
              a.centroid(0), b.centroid(0), b.velocity(0), a.DI, b.DI, 100 * (b.DI / a.DI - 1), rmax, wrong);
  EXPECT_GT(b.centroid(0) - a.centroid(0), 1.0);
  EXPECT_GT(b.velocity(0), 0.0);
  EXPECT_GE(b.DI / a.DI, 1.10);
  EXPECT_LT(rmax, 5.0 - 0.5 * 0.5);  // off the wall: at least dp/2 from the surface
  EXPECT_EQ(wrong, 0);
}

// A cell stretched beyond half the period (a tongue in a long narrow section: the 15 um cell of
// README, Cells, in a 30 um capillary) and straddling the periodic boundary stays whole: each
// node is unwrapped next to its mesh neighbour, not next to node 0 (which moved the far end by
// one period and blew up the membrane forces).
TEST(Cells, PositionsStayWholeBeyondHalfThePeriod) {
  std::ostringstream log;
  flow::Runner r(scene(tube(tmpdir("unwrap"))), log);  // periodic along x, L = 16 um
  const auto& cells = *r.scene().cells;
  const auto& box = r.scene().box;
  ASSERT_TRUE(box.periodic[0]);
  const double L = box.length(0);
  sph::ParticleSet p = r.particles();
  const Points rest = cells.positions(p, box, 0);
  // each node moved to x = 10 um + 3 x its distance from node 0 (edges at most 3x longer):
  // the far side 12 um from node 0, more than L / 2, and across the boundary at 16
  Points truth = rest;
  for (long n = 0; n < rest.cols(); ++n) {
    truth(0, n) = 10.0 + 3.0 * (rest.col(n) - rest.col(0)).norm();
    const size_t i = cells.index_of(0, static_cast<int>(n));
    p.x[i] = box.wrap_position(0, truth(0, n));
  }
  ASSERT_GT(truth.row(0).maxCoeff() - truth.row(0).minCoeff(), 0.5 * L + 3);
  const Points x = cells.positions(p, box, 0);
  const double shift = x(0, 0) - truth(0, 0);
  EXPECT_NEAR(std::remainder(shift, L), 0.0, 1e-9);  // one whole number of periods for every node
  double worst = 0;
  for (long n = 0; n < x.cols(); ++n)
    worst = std::max({worst, std::abs(x(0, n) - truth(0, n) - shift), std::abs(x(1, n) - truth(1, n)),
                      std::abs(x(2, n) - truth(2, n))});
  EXPECT_LT(worst, 1e-9);
  // the membrane sees the stretched shape: its area 1.5x along one direction, not 30 um triangles
  const double a = cells.membrane(0).energies(x).get("stretching");
  EXPECT_TRUE(std::isfinite(a));
  Points t = truth;
  EXPECT_NEAR(a, cells.membrane(0).energies(t).get("stretching"), 1e-9 * std::abs(a));
}

// Checkpoints carry the cells: N steps + resume + N steps == 2N steps, bit for bit, one thread.
// Cells placed by a list of centres and axes, each with its own bending scale (S4).
TEST(Cells, ListPlacementWithPerCellBendingScale) {
  std::ostringstream log;
  auto v = tube(tmpdir("list"));
  v.push_back("cells.layout=list");
  v.push_back("cells.centers=4 0 0; 12 0 0");
  v.push_back("cells.axes=1 0 0; 0.9 0.1 0");
  v.push_back("cells.kb_scales=1 10");
  flow::Runner r(scene(v), log);
  const auto& cells = *r.scene().cells;
  ASSERT_EQ(cells.count(), 2u);
  const auto x0 = cells.positions(r.particles(), r.scene().box, 0);
  const auto x1 = cells.positions(r.particles(), r.scene().box, 1);
  EXPECT_NEAR(centroid(x0)(0), 4.0, 0.05);
  EXPECT_NEAR(centroid(x1)(0), 12.0, 0.05);
  // the second cell's bending constant is ten times the first's: same shape, 10x bending energy
  const auto e0 = cells.membrane(0).energies(x0), e1 = cells.membrane(1).energies(x1);
  EXPECT_NEAR(e1.get("bending") / e0.get("bending"), 10.0, 1e-6);
  // and on a deformed shape (stretched 20 % along x and rippled: x += 0.3 um sin(2 y / um)):
  // bending energy ten times the first cell's, every other term the same
  Points d = x0;
  const Eigen::Vector3d c0 = centroid(x0);
  for (long i = 0; i < d.cols(); ++i) d(0, i) = c0(0) + 1.2 * (d(0, i) - c0(0)) + 0.3 * std::sin(2 * (d(1, i) - c0(1)));
  const auto d0 = cells.membrane(0).energies(d), d1 = cells.membrane(1).energies(d);
  EXPECT_GT(std::abs(d0.get("bending") - e0.get("bending")), 0.2 * e0.get("bending"));  // another shape
  EXPECT_NEAR(d1.get("bending") / d0.get("bending"), 10.0, 1e-9);
  for (const auto& n : d0.names) {
    if (n == "bending") continue;
    EXPECT_DOUBLE_EQ(d1.get(n), d0.get(n)) << n;
  }
  EXPECT_NEAR(d1.total - d0.total, 9 * d0.get("bending"), 1e-9 * d1.total);
}

// cells.area_scale multiplies both area moduli (K_a, K_A) of every cell and nothing else: on a
// deformed shape (stretched 20 % along x: area about 9 % above A0) the local and global area
// energies are the factor times the unscaled cell's, every other term the same.
TEST(Cells, AreaScaleMultipliesBothAreaModuli) {
  std::ostringstream log;
  auto v = tube(tmpdir("area1"));
  flow::Runner r1(scene(v), log);
  v = tube(tmpdir("area10"));
  v.push_back("cells.area_scale=10");
  flow::Runner r10(scene(v), log);
  const auto x = r1.scene().cells->positions(r1.particles(), r1.scene().box, 0);
  Points d = x;
  const Eigen::Vector3d c = centroid(x);
  for (long i = 0; i < d.cols(); ++i) d(0, i) = c(0) + 1.2 * (d(0, i) - c(0));
  const auto e1 = r1.scene().cells->membrane(0).energies(d), e10 = r10.scene().cells->membrane(0).energies(d);
  ASSERT_GT(e1.get("global_area"), 0.0);
  ASSERT_GT(e1.get("local_area"), 0.0);
  for (const auto& n : e1.names) {
    if (n == "global_area" || n == "local_area")
      EXPECT_NEAR(e10.get(n) / e1.get(n), 10.0, 1e-9) << n;
    else
      EXPECT_DOUBLE_EQ(e10.get(n), e1.get(n)) << n;
  }
}

// Issue #13, item 2: also where the seeding adjusts dp to the periodic length (16.1 um: dp 0.5
// -> 0.503125), which the resumed run used to recompute from the unadjusted dp (h and dt
// differed: positions off by 1.8e-4 um after 120 steps). Item 7: a resume whose membrane file
// changed since the run began is refused. Also with the cytoplasm's viscosity in sub-steps
// (sph.viscosity_substeps; their accelerations are in the checkpoint).
TEST(Cells, CheckpointRoundTripWithCells) {
  omp_set_num_threads(1);
  std::ostringstream log;
  for (const auto& [length, substeps] : {std::pair{"16", false}, std::pair{"16.1", false}, std::pair{"16", true}}) {
    SCOPED_TRACE(std::string("capillary.length = ") + length + (substeps ? ", viscosity sub-steps" : ""));
    auto base = tube("");
    base.pop_back();
    base.push_back("drive.inlet_pressure=100");
    base.push_back("run.end_time=1");
    base.push_back(std::string("capillary.length=") + length);
    base.push_back(std::string("sph.viscosity_substeps=") + (substeps ? "true" : "false"));
    const int N = 40;
    auto with = [&](std::string dir, int steps) {
      auto v = base;
      v.push_back("run.output_dir=" + dir);
      v.push_back("run.max_steps=" + std::to_string(steps));
      return v;
    };
    const std::string tag = std::string(length) + (substeps ? "s" : "");
    const std::string da = tmpdir("cka" + tag), db = tmpdir("ckb" + tag);
    flow::Runner a(scene(with(da, 2 * N)), log);
    ASSERT_EQ(a.run(), flow::RunStatus::finished);
    flow::Runner b(scene(with(db, N)), log);
    ASSERT_EQ(b.run(), flow::RunStatus::finished);
    auto c = flow::Runner::resume(db + "/checkpoint.h5", {}, log);
    EXPECT_EQ(c->scene().sph.dp, a.scene().sph.dp);
    EXPECT_EQ(c->scene().sph.h, a.scene().sph.h);
    ASSERT_EQ(c->run(), flow::RunStatus::finished);
    if (substeps) {
      EXPECT_EQ(a.solver().substep_steps, 2 * N + 1);  // every step, and the start's accelerations
      EXPECT_EQ(c->solver().substep_steps, N);          // a resume keeps the stored ones
    }
    const auto xa = a.scene().cells->positions(a.particles(), a.scene().box, 0);
    const auto xc = c->scene().cells->positions(c->particles(), c->scene().box, 0);
    EXPECT_TRUE((xa.array() == xc.array()).all()) << "largest difference " << (xa - xc).cwiseAbs().maxCoeff();
    EXPECT_EQ(a.particles().vx, c->particles().vx);
    EXPECT_EQ(a.particles().rho, c->particles().rho);
    // the resumed run continues the diagnostics of the first part: its checkpoint holds them up
    // to the last sample on the grid (the stop's own off-grid sample, b's last row per cell, is
    // not in it: the resumed run leaves the rows of a run never stopped)
    ASSERT_GT(c->cell_rows().size(), b.cell_rows().size());
    const size_t on_grid = b.cell_rows().size() - b.scene().cells->count();
    for (size_t k = 0; k < on_grid; ++k) EXPECT_EQ(c->cell_rows()[k].DI, b.cell_rows()[k].DI);
    for (size_t k = 0; k < on_grid; ++k) EXPECT_EQ(c->cell_rows()[k].time, b.cell_rows()[k].time);
  }
  // a run on a copy of the membrane file, the copy then rewritten (below)
  const std::string dm = tmpdir("ckm"), copy = dm + "/rbc.h5";
  fs::copy_file(membrane_file(), copy);
  auto v = tube(dm);
  v.push_back("cells.membrane_file=" + copy);
  v.push_back("run.max_steps=5");
  flow::Runner m(scene(v), log);
  ASSERT_EQ(m.run(), flow::RunStatus::finished);
  // a copy of the checkpoint with its /cells group changed by `edit` (the group open read-write)
  const auto edited = [&](const std::string& name, const std::function<void(hid_t, const h5::Location&)>& edit) {
    const std::string path = dm + "/" + name;
    fs::copy_file(dm + "/checkpoint.h5", path);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(f, 0);
    const hid_t g = H5Gopen2(f, "cells", H5P_DEFAULT);
    EXPECT_GE(g, 0);
    edit(g, h5::Location(g, path, "/cells"));
    H5Gclose(g);
    H5Fclose(f);
    return path;
  };
  // a checkpoint whose diagnostic columns include one this version does not know: refused,
  // naming both lists and the column
  {
    const std::string other = edited("other_columns.h5", [](hid_t g, const h5::Location& loc) {
      ASSERT_GE(H5Adelete(g, "columns"), 0);
      loc.attr("columns", std::string("time,cell,bogus"));
    });
    try {
      flow::Runner::resume(other, {}, log);
      ADD_FAILURE() << "a checkpoint with other columns was accepted";
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find("holds the columns \"time,cell,bogus\""), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("does not know \"bogus\""), std::string::npos) << e.what();
    }
  }
  // a checkpoint of the version before the wall_gap column (its rows one value narrower, the
  // columns attribute without it): continued; the earlier rows have no wall gap (NaN), the new
  // ones have it (the disc's rim, its largest distance from the axis, to the tube's wall)
  {
    std::vector<size_t> dims;
    const std::string older = edited("older_columns.h5", [&](hid_t g, const h5::Location& loc) {
      std::string cols = loc.attr_string("columns");
      const std::string gap = ",wall_gap";
      ASSERT_NE(cols.find(gap), std::string::npos);
      const auto at =
          static_cast<size_t>(std::count(cols.begin(), cols.begin() + static_cast<long>(cols.find(gap)), ',')) + 1;
      cols.erase(cols.find(gap), gap.size());
      const auto rows = loc.read_double("rows", &dims);
      ASSERT_EQ(dims.size(), 2u);
      std::vector<double> narrow;
      for (size_t k = 0; k < dims[0]; ++k)
        for (size_t i = 0; i < dims[1]; ++i)
          if (i != at) narrow.push_back(rows[k * dims[1] + i]);
      ASSERT_GE(H5Adelete(g, "columns"), 0);
      ASSERT_GE(H5Ldelete(g, "rows", H5P_DEFAULT), 0);
      loc.attr("columns", cols);
      loc.write("rows", narrow, dims[1] - 1, "cells.h5 units");
    });
    ASSERT_EQ(dims.size(), 2u);
    auto c = flow::Runner::resume(older, {"run.max_steps=10", "run.output_dir=" + tmpdir("ckold")}, log);
    ASSERT_EQ(c->run(), flow::RunStatus::finished);
    const auto& rs = c->cell_rows();
    ASSERT_GT(rs.size(), dims[0]);
    for (size_t k = 0; k < dims[0]; ++k) EXPECT_TRUE(std::isnan(rs[k].wall_gap)) << k;
    // the disc's rim (about 3.9 um from the axis) to the wall of the 5 um tube: 5 - max r
    const auto x = c->scene().cells->positions(c->particles(), c->scene().box, 0);
    const double r_max = (x.row(1).array().square() + x.row(2).array().square()).sqrt().maxCoeff();
    EXPECT_GT(r_max, 3.5);
    EXPECT_NEAR(rs.back().wall_gap, 5.0 - r_max, 1e-9);
  }
  // the membrane rewritten with the same cells but other provenance (a rerun shapegen of
  // another commit: its version and time): its bytes differ, the run continues
  const std::string bytes_before = io::file_digest(copy);
  MembraneFileData same = read_membrane_file(copy);
  same.version = "rbcflow 9.9.9 (git another)";
  write_membrane_file(copy, same);
  ASSERT_NE(io::file_digest(copy), bytes_before);
  EXPECT_EQ(flow::Runner::resume(dm + "/checkpoint.h5", {"run.output_dir=" + tmpdir("ckm2")}, log)->run(),
            flow::RunStatus::finished);
  // a checkpoint of an earlier version holds the digest of the file's bytes: it continues with
  // those bytes and is refused with others
  const auto with_file_digest = [&](const std::string& digest) {
    const std::string path = dm + "/bytes_digest.h5";
    fs::remove(path);
    fs::copy_file(dm + "/checkpoint.h5", path);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(f, 0);
    EXPECT_GE(H5Adelete(f, "membrane_digest"), 0);
    h5::Location(f, path, "/").attr("membrane_file_digest", digest);
    H5Fclose(f);
    return path;
  };
  EXPECT_EQ(flow::Runner::resume(with_file_digest(io::file_digest(copy)), {"run.output_dir=" + tmpdir("ckm3")}, log)->run(),
            flow::RunStatus::finished);
  try {
    flow::Runner::resume(with_file_digest(bytes_before), {"run.output_dir=" + tmpdir("ckm4")}, log);
    ADD_FAILURE() << "an earlier checkpoint's membrane of other bytes was accepted";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("differs in its bytes"), std::string::npos) << e.what();
  }
  // other cells (one modulus changed) under the same name: refused, naming the file
  MembraneFileData other = same;
  other.moduli.K_S *= 1.001;
  write_membrane_file(copy, other);
  try {
    flow::Runner::resume(dm + "/checkpoint.h5", {"run.output_dir=" + tmpdir("ckm5")}, log);
    ADD_FAILURE() << "a membrane file of other cells was accepted";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("holds other cells"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(copy), std::string::npos) << e.what();
  }
  omp_set_num_threads(omp_get_num_procs());
}
