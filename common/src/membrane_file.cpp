#include "rbc/membrane_file.hpp"

#include <cmath>
#include <ctime>
#include <filesystem>
#include <utility>

#include "rbc/h5.hpp"
#include "rbc/io.hpp"
#include "rbc/units.hpp"

namespace rbc {
namespace {

std::vector<double> flatten(const Points& x) {
  std::vector<double> v(x.size());
  for (int i = 0; i < x.cols(); ++i)
    for (int c = 0; c < 3; ++c) v[3 * i + c] = x(c, i);
  return v;
}

Points unflatten(const std::vector<double>& v) {
  Points x(3, v.size() / 3);
  for (int i = 0; i < x.cols(); ++i)
    for (int c = 0; c < 3; ++c) x(c, i) = v[3 * i + c];
  return x;
}

std::string now_iso() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// The file's content written to `file` (a temporary: the callers rename it into place).
void write_membrane_h5(const std::string& file, const MembraneFileData& d) {
  using namespace units;
  {
    auto f = h5::File::create(file);
    f.attr("schema", std::string(kMembraneSchema));
    f.attr("schema_version", d.moduli.stretching == StretchingForm::harmonic ? std::int64_t{1} : kMembraneSchemaVersion);
    f.attr("program", d.program);
    f.attr("version", d.version);
    f.attr("config", d.config_toml);
    f.attr("created", now_iso());

    auto mesh = f.create_group("mesh");
    mesh.write("positions", flatten(d.rest), 3, "um");
    mesh.write("sphere_positions", flatten(d.sphere), 3, "um");
    std::vector<std::int64_t> tri, spr, hin;
    for (const auto& t : d.topo.triangles) tri.insert(tri.end(), t.begin(), t.end());
    for (const auto& e : d.topo.edges) spr.insert(spr.end(), e.begin(), e.end());
    for (const auto& h : d.topo.hinges) hin.insert(hin.end(), {h.i, h.j, h.k, h.l});
    mesh.write("triangles", tri, 3, "1");
    mesh.write("springs", spr, 2, "1");
    mesh.write("hinges", hin, 4, "1");

    auto ref = f.create_group("reference");
    ref.write("spring_length", d.ref.spring_length, 0, "um");
    ref.write("triangle_area", d.ref.triangle_area, 0, "um^2");
    ref.write("rest_angle", d.ref.rest_angle, 0, "rad");
    ref.attr("A0_um2", d.ref.A0);
    ref.attr("V0_um3", d.ref.V0);
    ref.attr("radius_um", d.radius);
    ref.attr("reduced_volume", d.reduced_volume);

    auto mod = f.create_group("moduli");
    mod.attr("bending", to_string(d.moduli.bending));
    mod.attr("K_S_N_per_m", d.moduli.K_S / N_per_m);
    mod.attr("K_B_N", d.moduli.K_B / N);
    mod.attr("K_a_N_per_m", d.moduli.K_a / N_per_m);
    mod.attr("K_A_N_per_m", d.moduli.K_A / N_per_m);
    mod.attr("K_V_N_per_m2", d.moduli.K_V / Pa);
    mod.attr("kappa_per_KB_um", d.moduli.kappa_per_KB);
    mod.attr("kappa_J", d.moduli.kappa() / J);
    // the in-plane springs (absent in files written before WLC-POW: harmonic)
    mod.attr("stretching", to_string(d.moduli.stretching));
    if (d.moduli.stretching == StretchingForm::wlc_pow) {
      mod.attr("mu0_N_per_m", d.moduli.mu0 / N_per_m);
      mod.attr("temperature_K", d.moduli.temperature);
      // derived (for the reader's information; recomputed from the above when read)
      mod.attr("persistence_length_um",
               wlc_pow_persistence_length(d.moduli.mu0, thermal_energy(d.moduli.temperature),
                                          mean_spring_length(d.ref.spring_length)));
    }

    auto en = f.create_group("energies");
    for (size_t i = 0; i < d.energies.names.size(); ++i)
      en.attr(d.energies.names[i] + "_J", d.energies.values[i] / J);
    en.attr("total_J", d.energies.total / J);
    f.close();  // checked: a full disk fails here, before the commit
  }
}

}  // namespace

void write_membrane_file(const std::string& path, const MembraneFileData& d) {
  io::AtomicFile af(path);
  write_membrane_h5(af.tmp_path(), d);
  af.commit();
}

MembraneWriteResult write_membrane_file_if_changed(const std::string& path, const MembraneFileData& d) {
  namespace fs = std::filesystem;
  io::AtomicFile af(path);
  write_membrane_h5(af.tmp_path(), d);
  // the cells as a reader gets them from the temporary (what flowsolver would read)
  const MembraneFileData written = read_membrane_file(af.tmp_path());
  MembraneWriteResult r;
  r.digest = membrane_digest(written);
  r.version = written.version;
  r.config_toml = written.config_toml;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    r.action = MembraneWriteResult::Action::created;
    af.commit();
    return r;
  }
  r.action = MembraneWriteResult::Action::replaced;
  try {
    const MembraneFileData old = read_membrane_file(path);
    const std::string old_digest = membrane_digest(old);
    if (old_digest == r.digest) {
      r.action = MembraneWriteResult::Action::kept;  // the temporary goes with af
      r.version = old.version;
      r.config_toml = old.config_toml;
      return r;
    }
    r.reason = "its cells differ (membrane digest " + old_digest + ", now " + r.digest + ")";
  } catch (const std::exception& e) {
    r.reason = std::string("it is not a readable membrane file: ") + e.what();
  }
  af.commit();
  return r;
}

MembraneFileData read_membrane_file(const std::string& path) {
  using namespace units;
  auto f = h5::File::open_read(path);
  if (!f.has_attr("schema") || f.attr_string("schema") != kMembraneSchema)
    throw io::IoError(path + ": not a membrane file (attribute 'schema' is not '" +
                      std::string(kMembraneSchema) + "')");
  const auto ver = f.attr_int("schema_version");
  if (ver < 1 || ver > kMembraneSchemaVersion)
    throw io::IoError(path + ": membrane file schema version " + std::to_string(ver) +
                      ", this program reads versions 1 to " + std::to_string(kMembraneSchemaVersion));
  MembraneFileData d;
  d.program = f.attr_string("program");
  d.version = f.attr_string("version");
  d.config_toml = f.attr_string("config");

  auto mesh = f.group("mesh");
  std::vector<size_t> dims;
  const auto pos = mesh.read_double("positions", &dims);
  if (dims.size() != 2 || dims[1] != 3) mesh.fail("positions must be N x 3");
  const size_t n = dims[0];
  if (n < 4) mesh.fail("positions: " + std::to_string(n) + " nodes, a closed surface needs at least 4");
  auto finite_all = [&](const std::vector<double>& v, const char* what) {
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || std::abs(v[i]) > 1e6)
        mesh.fail(std::string(what) + ": value " + std::to_string(v[i]) + " at node " + std::to_string(i / 3) +
                  " is not a finite coordinate (|x| <= 1e6 um)");
  };
  finite_all(pos, "positions");
  d.rest = unflatten(pos);
  const auto sph = mesh.read_double("sphere_positions", &dims);
  if (dims.size() != 2 || dims[0] != n || dims[1] != 3) mesh.fail("sphere_positions must be N x 3");
  finite_all(sph, "sphere_positions");
  d.sphere = unflatten(sph);
  const auto tri = mesh.read_int("triangles", &dims);
  if (dims.size() != 2 || dims[1] != 3) mesh.fail("triangles must be F x 3");
  std::vector<Triangle> tris(dims[0]);
  for (size_t t = 0; t < tris.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      const auto v = tri[3 * t + c];
      if (v < 0 || v >= static_cast<std::int64_t>(n)) mesh.fail("triangle " + std::to_string(t) + " has a node index out of range");
      tris[t][c] = static_cast<int>(v);
    }
  }
  try {
    d.topo = Topology::from_triangles(static_cast<int>(n), std::move(tris));
  } catch (const std::exception& e) {
    mesh.fail(std::string("triangles do not form a closed oriented surface: ") + e.what());
  }
  const auto spr = mesh.read_int("springs", &dims);
  if (dims.size() != 2 || dims[0] != d.topo.edges.size()) mesh.fail("springs do not match the triangles");
  for (size_t e = 0; e < d.topo.edges.size(); ++e)
    if (spr[2 * e] != d.topo.edges[e][0] || spr[2 * e + 1] != d.topo.edges[e][1])
      mesh.fail("springs do not match the triangles");

  auto ref = f.group("reference");
  d.ref.spring_length = ref.read_double("spring_length");
  d.ref.triangle_area = ref.read_double("triangle_area");
  d.ref.rest_angle = ref.read_double("rest_angle");
  if (d.ref.spring_length.size() != d.topo.edges.size() || d.ref.rest_angle.size() != d.topo.edges.size())
    ref.fail("spring_length / rest_angle must have one value per spring");
  if (d.ref.triangle_area.size() != d.topo.triangles.size())
    ref.fail("triangle_area must have one value per triangle");
  d.ref.A0 = ref.attr_double("A0_um2");
  d.ref.V0 = ref.attr_double("V0_um3");
  d.radius = ref.attr_double("radius_um");
  d.reduced_volume = ref.attr_double("reduced_volume");
  auto positive_all = [&](const std::vector<double>& v, const char* what) {
    for (size_t i = 0; i < v.size(); ++i)
      if (!(v[i] > 0) || !std::isfinite(v[i]))
        ref.fail(std::string(what) + "[" + std::to_string(i) + "] = " + std::to_string(v[i]) + ": must be positive and finite");
  };
  positive_all(d.ref.spring_length, "spring_length");
  positive_all(d.ref.triangle_area, "triangle_area");
  for (size_t i = 0; i < d.ref.rest_angle.size(); ++i)
    if (!(std::abs(d.ref.rest_angle[i]) <= M_PI))
      ref.fail("rest_angle[" + std::to_string(i) + "] = " + std::to_string(d.ref.rest_angle[i]) +
               ": must be an angle in [-pi, pi]");
  if (!(d.ref.A0 > 0) || !(d.ref.V0 > 0) || !std::isfinite(d.ref.A0) || !std::isfinite(d.ref.V0))
    ref.fail("A0 and V0 must be positive and finite");
  if (!(d.radius > 0) || !std::isfinite(d.radius)) ref.fail("radius_um must be positive and finite");
  if (!(d.reduced_volume > 0 && d.reduced_volume <= 1)) ref.fail("reduced_volume must be in (0, 1]");

  auto mod = f.group("moduli");
  try {
    d.moduli.bending = parse_bending_form(mod.attr_string("bending"));
  } catch (const std::invalid_argument& e) {
    mod.fail(e.what());
  }
  if (ver >= 2 && !mod.has_attr("stretching")) mod.fail("attribute 'stretching' is missing (schema version 2)");
  if (mod.has_attr("stretching")) {
    try {
      d.moduli.stretching = parse_stretching_form(mod.attr_string("stretching"));
    } catch (const std::invalid_argument& e) {
      mod.fail(e.what());
    }
  } else {
    d.moduli.stretching = StretchingForm::harmonic;  // a file from before the attribute
  }
  if (ver < 2 && d.moduli.stretching != StretchingForm::harmonic)
    mod.fail("stretching '" + to_string(d.moduli.stretching) + "' in a schema version " + std::to_string(ver) +
             " file: version 2 is required");
  if (d.moduli.stretching == StretchingForm::wlc_pow) {
    d.moduli.mu0 = mod.attr_double("mu0_N_per_m") * N_per_m;
    d.moduli.temperature = mod.attr_double("temperature_K");
    if (!(d.moduli.mu0 > 0) || !std::isfinite(d.moduli.mu0))
      mod.fail("mu0_N_per_m = " + std::to_string(d.moduli.mu0 / N_per_m) + ": must be positive and finite (wlc-pow)");
    if (!(d.moduli.temperature > 0) || !std::isfinite(d.moduli.temperature) || d.moduli.temperature > 1e4)
      mod.fail("temperature_K = " + std::to_string(d.moduli.temperature) + ": must be in (0, 1e4] K (wlc-pow)");
  }
  d.moduli.K_S = mod.attr_double("K_S_N_per_m") * N_per_m;
  d.moduli.K_B = mod.attr_double("K_B_N") * N;
  d.moduli.K_a = mod.attr_double("K_a_N_per_m") * N_per_m;
  d.moduli.K_A = mod.attr_double("K_A_N_per_m") * N_per_m;
  d.moduli.K_V = mod.attr_double("K_V_N_per_m2") * Pa;
  d.moduli.kappa_per_KB = mod.attr_double("kappa_per_KB_um");
  const std::pair<const char*, double> moduli[] = {{"K_S_N_per_m", d.moduli.K_S}, {"K_B_N", d.moduli.K_B},
                                                   {"K_a_N_per_m", d.moduli.K_a}, {"K_A_N_per_m", d.moduli.K_A},
                                                   {"K_V_N_per_m2", d.moduli.K_V},
                                                   {"kappa_per_KB_um", d.moduli.kappa_per_KB}};
  for (const auto& [name, v] : moduli)
    if (!(v >= 0) || !std::isfinite(v)) mod.fail(std::string(name) + " = " + std::to_string(v) + ": must be finite and not negative");
  if (d.moduli.stretching == StretchingForm::harmonic && !(d.moduli.K_S > 0))
    mod.fail("K_S_N_per_m must be positive (the network holds the shape)");

  auto en = f.group("energies");
  for (const char* name : {"stretching", "bending", "local_area", "global_area", "volume"}) {
    d.energies.names.emplace_back(name);
    d.energies.values.push_back(en.attr_double(std::string(name) + "_J") * J);
  }
  d.energies.total = en.attr_double("total_J") * J;
  return d;
}

std::string membrane_digest(const MembraneFileData& d) {
  io::Digest h;
  const auto seq = [&h](const auto& v) {  // length first: no two sequences run into each other
    h.value(static_cast<std::uint64_t>(v.size()));
    for (const auto& e : v) h.value(e);
  };
  h.value(d.topo.num_nodes);
  seq(d.topo.triangles);
  seq(d.topo.edges);
  seq(d.topo.hinges);
  for (const Points* p : {&d.rest, &d.sphere}) {
    h.value(static_cast<std::uint64_t>(p->cols()));
    h.bytes(p->data(), sizeof(double) * static_cast<size_t>(p->size()));
  }
  seq(d.ref.spring_length);
  seq(d.ref.triangle_area);
  seq(d.ref.rest_angle);
  h.value(d.ref.A0);
  h.value(d.ref.V0);
  const auto& m = d.moduli;
  for (double v : {m.K_S, m.K_B, m.K_a, m.K_A, m.K_V, m.kappa_per_KB}) h.value(v);
  h.value(static_cast<int>(m.bending));
  if (m.stretching != StretchingForm::harmonic) {  // harmonic: the digest of before the attribute
    h.value(static_cast<int>(m.stretching));
    h.value(m.mu0);
    h.value(m.temperature);
  }
  h.value(d.radius);
  h.value(d.reduced_volume);
  return h.hex();
}

}  // namespace rbc
