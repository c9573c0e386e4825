// Checkpoints of a run: what Runner writes (every particle field, the time-series so far, the
// cells' diagnostics, the seeded spacing and the cells' membrane digest) and how a run is
// rebuilt from one. Every value read is checked before use: a checkpoint is a file, and a
// file is untrusted (issue #13).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <unordered_map>

#include "rbc/h5.hpp"
#include "rbc/io.hpp"
#include "rbc/membrane_file.hpp"
#include "rbc/units.hpp"
#include "rbc/version.hpp"
#include "runner.hpp"

namespace rbc::flow {
using namespace units;

namespace {

constexpr const char* kCheckpointSchema = "rbc-flow-checkpoint";
// 2: cell tracks with front and reference; 3: dp_um (the seeded spacing), membrane_file_digest;
// 4: series/viscous_bound; 5: series/wall_crossed, series/wall_depth. Within 5, membrane_digest
// (of the cells, membrane_digest()) replaced membrane_file_digest (of the file's bytes, which
// changed with every rerun of shapegen, its version and time); both are read.
constexpr std::int64_t kCheckpointVersion = 5;

template <class T>
std::vector<std::int64_t> to_i64(const std::vector<T>& v) {
  return std::vector<std::int64_t>(v.begin(), v.end());
}

std::string g9(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Why the cells of the membrane file `mf` are not those the checkpoint `f` was made with (""
// when they are, or when the checkpoint has no cells); `cells_digest` gives membrane_digest()
// of mf's cells, asked only when needed (a resume has it from its scene, --continue reads mf).
// Checkpoints before membrane_digest hold the digest of the file's bytes.
std::string membrane_mismatch(const h5::File& f, const std::string& path, const std::string& mf,
                              const std::function<std::string()>& cells_digest) {
  if (f.has_attr("membrane_digest")) {
    if (f.attr_string("membrane_digest") != cells_digest())
      return "the membrane file " + mf + " holds other cells (topology, rest shape, reference or moduli) than the one " +
             path + " was made with";
  } else if (f.has_attr("membrane_file_digest")) {
    if (f.attr_string("membrane_file_digest") != io::file_digest(mf))
      return "the membrane file " + mf + " differs in its bytes from the one " + path +
             " was made with (a checkpoint of an earlier version, which compared the file's bytes)";
  }
  return "";
}

}  // namespace

void Runner::write_checkpoint(const std::string& path) {
  io::AtomicFile af(path);
  {
    auto f = h5::File::create(af.tmp_path());
    f.attr("schema", std::string(kCheckpointSchema));
    f.attr("schema_version", kCheckpointVersion);
    f.attr("version", version_string());
    f.attr("scene", scene_.cfg.to_toml());
    f.attr("dp_um", solver_->params().dp);  // as seeded (adjusted to the periodic length)
    if (scene_.cells) f.attr("membrane_digest", membrane_digest_);  // the cells the run began with
    f.attr("time_us", solver_->time);
    f.attr("steps", static_cast<std::int64_t>(solver_->steps));
    f.attr("rebuilds", static_cast<std::int64_t>(solver_->rebuilds));
    f.attr("output_index", static_cast<std::int64_t>(output_index_));
    f.attr("next_output_us", next_output_);
    f.attr("next_sample_us", next_sample_);
    f.attr("next_checkpoint_us", next_checkpoint_);
    f.attr("pvd", vtk::pvd_to_string(pvd_));
    auto b = f.create_group("box");
    b.write("lo", std::vector<double>(scene_.box.lo.begin(), scene_.box.lo.end()), 0, "um");
    b.write("hi", std::vector<double>(scene_.box.hi.begin(), scene_.box.hi.end()), 0, "um");
    b.write("periodic", std::vector<std::int64_t>(scene_.box.periodic.begin(), scene_.box.periodic.end()), 0, "1");
    auto g = f.create_group("particles");
    particles_.for_each_field([&](const char* name, auto& v) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      if constexpr (std::is_same_v<T, double>) g.write(name, v, 0, "internal (um, us, pg)");
      else g.write(name, to_i64(v), 0, "1");
    });
    if (monitor_) monitor_->save(f.create_group("cells"));
    auto s = f.create_group("series");
    series_.for_each_column([&](const char* name, const std::vector<double>& v, const char* unit) { s.write(name, v, 0, unit); });
    f.close();  // checked: a full disk fails here, before the commit
  }
  af.commit();
}

std::string Runner::continue_mismatch(const std::string& path, const config::Config& fresh) {
  auto f = h5::File::open_read(path);
  if (!f.has_attr("schema") || f.attr_string("schema") != kCheckpointSchema)
    throw io::IoError(path + ": not a flowsolver checkpoint");
  if (f.attr_int("schema_version") != kCheckpointVersion)
    return path + " has checkpoint schema version " + std::to_string(f.attr_int("schema_version")) +
           ", this program reads " + std::to_string(kCheckpointVersion);
  const auto made = config::Config::from_string(schema(), f.attr_string("scene"), path + " (scene)");
  // the files by what they hold, not by how their paths are spelled (./m.h5 and m.h5, or a
  // relative path of a checkpoint made elsewhere): the membrane file by the cells' digest below,
  // the surface file by its bytes
  std::vector<std::string> diff;
  for (const auto& d : fresh.differences(made, "run."))
    if (d.rfind("cells.membrane_file ", 0) != 0 && d.rfind("surface.file ", 0) != 0) diff.push_back(d);
  const std::string sf = fresh.string("surface.file"), sf_made = made.string("surface.file");
  if (sf != sf_made) {
    std::error_code e1, e2;
    const bool same = !sf.empty() && !sf_made.empty() &&
                      (std::filesystem::equivalent(sf, sf_made, e1) ||
                       (std::filesystem::exists(sf, e1) && std::filesystem::exists(sf_made, e2) &&
                        io::file_digest(sf) == io::file_digest(sf_made)));
    if (!same) diff.push_back("surface.file = \"" + sf + "\" (other: \"" + sf_made + "\", not the same file)");
  }
  if (fresh.string("cells.membrane_file").empty() != made.string("cells.membrane_file").empty())
    diff.push_back("cells.membrane_file = \"" + fresh.string("cells.membrane_file") + "\" (other: \"" +
                   made.string("cells.membrane_file") + "\")");
  if (!diff.empty()) {
    std::string why = "the scene differs from the one " + path + " was made with:";
    for (const auto& d : diff) why += " " + d + ";";
    why.pop_back();
    return why;
  }
  const std::string mf = fresh.string("cells.membrane_file");
  return membrane_mismatch(f, path, mf, [&mf] { return membrane_digest(read_membrane_file(mf)); });
}

std::unique_ptr<Runner> Runner::resume(const std::string& path, const std::vector<std::string>& overrides,
                                       std::ostream& log) {
  auto f = h5::File::open_read(path);
  if (!f.has_attr("schema") || f.attr_string("schema") != kCheckpointSchema)
    throw io::IoError(path + ": not a flowsolver checkpoint");
  if (f.attr_int("schema_version") != kCheckpointVersion)
    throw io::IoError(path + ": checkpoint schema version " + std::to_string(f.attr_int("schema_version")) +
                      ", this program reads " + std::to_string(kCheckpointVersion));
  for (const auto& o : overrides)
    if (o.rfind("run.", 0) != 0)
      throw config::ConfigError("command line override '" + o + "': only run.* keys may change on --resume");
  auto cfg = config::Config::from_string(schema(), f.attr_string("scene"), path + " (scene)");
  const std::string first_dir = cfg.string("run.output_dir");  // where the run wrote so far
  cfg.apply_overrides(overrides);
  resolve_paths(cfg);
  check_threads(cfg);
  if (f.has_attr("version") && f.attr_string("version") != version_string())
    log << "continuing a checkpoint written by " << f.attr_string("version") << " with " << version_string()
        << " (the outputs will name the latter; this line records the former)\n";
  std::unique_ptr<Runner> rp(new Runner(log));
  Runner& r = *rp;
  r.dir_ = cfg.string("run.output_dir");
  r.out_dir_ = std::make_unique<io::OutputDir>(r.dir_);
  r.lock_ = std::make_unique<io::DirLock>(r.dir_);
  if (const int n = io::remove_stale_temporaries(r.dir_)) log << "removed " << n << " temporaries left by a killed run in " << r.dir_ << "\n";
  const double dp = f.attr_double("dp_um");
  if (!(dp > 0) || !std::isfinite(dp) || std::abs(dp - cfg.real("sph.dp")) > 0.05 * cfg.real("sph.dp"))
    throw io::IoError(path + ": attribute dp_um = " + std::to_string(dp) + " is not within 5 % of the scene's sph.dp " +
                      std::to_string(cfg.real("sph.dp")));
  r.scene_ = build_scene(cfg, false, r.particles_, log, dp);
  if (r.scene_.cells) {
    // the cells' reference state comes from the membrane file: it must be the one the run began with
    if (!f.has_attr("membrane_digest") && !f.has_attr("membrane_file_digest"))
      throw io::IoError(path + ": a run with cells, but no membrane_digest attribute");
    const std::string why = membrane_mismatch(f, path, cfg.string("cells.membrane_file"),
                                              [&r] { return r.scene_.membrane_digest; });
    if (!why.empty())
      throw io::IoError(why + "; resume with the original membrane file, or start afresh");
    r.membrane_digest_ = r.scene_.membrane_digest;
  }
  auto b = f.group("box");
  const auto lo = b.read_double("lo"), hi = b.read_double("hi");
  const auto per = b.read_int("periodic");
  if (lo.size() != 3 || hi.size() != 3 || per.size() != 3) b.fail("lo, hi and periodic must hold 3 values");
  // the scene just rebuilt from the checkpoint's own scene text has the run's box: the stored
  // one must be it (fuzz_checkpoint: a periodic length of 1e259 um went on into the cell grid)
  for (int a = 0; a < 3; ++a) {
    const auto& B = r.scene_.box;
    const double tol = 1e-9 * std::max(1.0, B.hi[a] - B.lo[a]);
    if (!(std::abs(lo[a] - B.lo[a]) <= tol && std::abs(hi[a] - B.hi[a]) <= tol) || (per[a] != 0) != B.periodic[a])
      b.fail("axis " + std::to_string(a) + ": lo " + g9(lo[a]) + ", hi " + g9(hi[a]) + ", periodic " +
             std::to_string(per[a]) + " differ from the scene's box [" + g9(B.lo[a]) + ", " + g9(B.hi[a]) +
             "], periodic " + std::to_string(int(B.periodic[a])));
  }
  auto g = f.group("particles");
  const std::int64_t ncells = r.scene_.cells ? static_cast<std::int64_t>(r.scene_.cells->count()) : 0;
  size_t n = 0;
  r.particles_.for_each_field([&](const char* name, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    const std::string field(name);
    if constexpr (std::is_same_v<T, double>) {
      v = g.read_double(name);
      for (size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i])) g.fail("field " + field + ": particle " + std::to_string(i) + " holds a non-finite value");
    } else {
      const auto w = g.read_int(name);
      // the integer fields' ranges, checked before they are narrowed and used as indices
      const std::int64_t lo_ok = field == "cell" ? -1 : 0;
      const std::int64_t hi_ok = field == "species" ? sph::kNumSpecies - 1
                                 : field == "cell"  ? ncells - 1
                                                    : std::numeric_limits<std::int32_t>::max();
      for (size_t i = 0; i < w.size(); ++i)
        if (w[i] < lo_ok || w[i] > hi_ok)
          g.fail("field " + field + ": particle " + std::to_string(i) + " holds " + std::to_string(w[i]) +
                 ", expected " + std::to_string(lo_ok) + " .. " + std::to_string(hi_ok));
      v.assign(w.begin(), w.end());
    }
    if (n == 0) n = v.size();
    if (v.size() != n) g.fail(std::string("field ") + name + " has the wrong length");
  });
  if (n == 0) g.fail("no particles");
  std::unordered_map<std::int64_t, size_t> index;  // particle id -> index (ids unique)
  {
    const auto& P = r.particles_;
    for (size_t i = 0; i < n; ++i) {
      if (!index.emplace(P.id[i], i).second) g.fail("field id: " + std::to_string(P.id[i]) + " appears twice");
      const auto sp = static_cast<sph::Species>(P.species[i]);
      const bool in_cell = sp == sph::Species::membrane || sp == sph::Species::cytoplasm;
      if (in_cell != (P.cell[i] >= 0))
        g.fail("particle " + std::to_string(i) + ": species " + sph::species_name(sp) + " with cell " +
               std::to_string(P.cell[i]));
      if (!(P.m[i] > 0) || !(P.rho[i] > 0)) g.fail("particle " + std::to_string(i) + ": mass and density must be positive");
      // inside the box, within one box length of it along an axis with walls (fuzz_checkpoint:
      // a position of 3e145 um went on into the cell grid)
      const double pos[3] = {P.x[i], P.y[i], P.z[i]};
      for (int a = 0; a < 3; ++a) {
        const auto& B = r.scene_.box;
        const double L = B.hi[a] - B.lo[a], margin = B.periodic[a] ? 1e-9 * L : L;
        if (!(pos[a] >= B.lo[a] - margin && pos[a] <= B.hi[a] + margin))
          g.fail("particle " + std::to_string(i) + ": position " + std::to_string(pos[a]) + " um along axis " +
                 std::to_string(a) + " lies outside the box [" + std::to_string(B.lo[a]) + ", " +
                 std::to_string(B.hi[a]) + "]");
      }
    }
  }
  const double time = f.attr_double("time_us");
  const auto steps = f.attr_int("steps"), rebuilds = f.attr_int("rebuilds");
  r.output_index_ = f.attr_int("output_index");
  r.next_output_ = f.attr_double("next_output_us");
  r.next_sample_ = f.attr_double("next_sample_us");
  r.next_checkpoint_ = f.attr_double("next_checkpoint_us");
  if (!(time >= 0) || !std::isfinite(time) || steps < 0 || rebuilds < 0 || r.output_index_ < 0 ||
      r.output_index_ > 100000000 || !std::isfinite(r.next_output_) || !std::isfinite(r.next_sample_) ||
      !std::isfinite(r.next_checkpoint_))
    throw io::IoError(path + ": time_us, steps, rebuilds, output_index or next_*_us out of range (time " +
                      std::to_string(time) + " us, step " + std::to_string(steps) + ")");
  r.pvd_ = vtk::rebased(vtk::pvd_from_string(f.attr_string("pvd")), first_dir, r.dir_);
  auto s = f.group("series");
  size_t rows = 0;
  bool first_column = true;
  r.series_.for_each_column([&](const char* name, std::vector<double>& v, const char*) {
    v = s.read_double(name);
    if (first_column) rows = v.size(), first_column = false;
    if (v.size() != rows)
      s.fail(std::string("column ") + name + " holds " + std::to_string(v.size()) + " rows, the column time " +
             std::to_string(rows));
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i])) s.fail(std::string("column ") + name + ": row " + std::to_string(i) + " is not finite");
  });
  for (size_t i = 1; i < rows; ++i)
    if (!(r.series_.time[i] > r.series_.time[i - 1]))
      s.fail("column time: row " + std::to_string(i) + " (" + g9(r.series_.time[i]) + " ms) does not follow row " +
             std::to_string(i - 1) + " (" + g9(r.series_.time[i - 1]) + " ms)");
  if (rows > 0 && !(r.series_.time.back() <= time / ms * (1 + 1e-12) + 1e-15))
    s.fail("column time: the last row (" + g9(r.series_.time.back()) + " ms) lies after the checkpoint's time " +
           g9(time / ms) + " ms");
  if (r.scene_.cells) {
    r.monitor_ = std::make_unique<CellMonitor>(r.scene_);
    r.monitor_->load(f.group("cells"), path);
    r.monitor_->rebase_outputs(first_dir, r.dir_);
    // one row per cell at every sample of the series, at the series' times (a table cut short,
    // or rows of another run, would go on as if whole)
    const auto& cr = r.monitor_->rows();
    const size_t nc = r.scene_.cells->count();
    if (cr.size() != rows * nc)
      throw io::IoError(path + ": /cells/rows holds " + std::to_string(cr.size()) + " rows, expected " +
                        std::to_string(rows * nc) + " (" + std::to_string(nc) + " cells at each of the " +
                        std::to_string(rows) + " samples of /series)");
    for (size_t k = 0; k < cr.size(); ++k)
      if (cr[k].time != r.series_.time[k / nc] || cr[k].cell != static_cast<int>(k % nc) + 1)
        throw io::IoError(path + ": /cells/rows: row " + std::to_string(k) + " (cell " + std::to_string(cr[k].cell) +
                          ", t = " + g9(cr[k].time) + " ms) is not cell " + std::to_string(k % nc + 1) + " at the " +
                          "sample t = " + g9(r.series_.time[k / nc]) + " ms of /series");
    // every node id of every cell names a membrane particle of that cell
    for (size_t c = 0; c < r.scene_.cells->count(); ++c)
      for (auto id : r.scene_.cells->node_ids(c)) {
        const auto it = index.find(id);
        if (it == index.end() || static_cast<sph::Species>(r.particles_.species[it->second]) != sph::Species::membrane ||
            r.particles_.cell[it->second] != static_cast<std::int32_t>(c))
          throw io::IoError(path + ": /cells/node_ids: node id " + std::to_string(id) + " of cell " +
                            std::to_string(c + 1) + " is not a membrane particle of that cell");
      }
  }
  r.remove_frames_after_checkpoint();
  r.setup_solver(true);
  r.solver_->time = time;
  r.solver_->steps = steps;
  r.solver_->rebuilds = rebuilds;
  log << "resumed " << path << " at step " << r.solver_->steps << ", t = " << r.solver_->time / ms << " ms\n";
  return rp;
}

}  // namespace rbc::flow
