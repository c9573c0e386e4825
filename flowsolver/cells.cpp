#include "cells.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "rbc/measures.hpp"

namespace rbc::flow {

using sph::Species;

Cells::Cells(MembraneFileData file, std::vector<CellPlacement> placements)
    : file_(std::move(file)), place_(std::move(placements)) {
  auto topo = std::make_shared<const Topology>(file_.topo);
  for (size_t c = 0; c < place_.size(); ++c) {
    const double k = place_[c].kb_scale;
    if (!(k > 0) || !std::isfinite(k)) {
      std::ostringstream s;
      s << "cell " << c + 1 << ": bending scale (cells.kb_scale / cells.kb_scales) must be a positive factor on "
        << "the membrane file's K_B, got " << k;
      throw std::invalid_argument(s.str());
    }
    if (!(place_[c].axis.norm() > 0)) throw std::invalid_argument("cell " + std::to_string(c + 1) + ": axis must not be zero");
    MembraneModuli m = file_.moduli;
    m.K_B *= k;  // kappa = c K_B scales alike
    membranes_.push_back(std::make_unique<Membrane>(topo, file_.ref, m));
  }
  nodes_.resize(place_.size());
  rest_volume_ = enclosed_volume(file_.topo, file_.rest);
}

std::vector<Points> Cells::placed_shapes() const {
  const DiscShape d = analyse_disc(file_.topo, file_.rest);
  std::vector<Points> out;
  for (const auto& pl : place_) {
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(d.axis, pl.axis.normalized());
    Points x = (q.toRotationMatrix() * (file_.rest.colwise() - d.center)).colwise() + pl.center;
    out.push_back(std::move(x));
  }
  return out;
}

void Cells::seed(sph::ParticleSet& p, const SurfaceQuery* wall, double channel_half, const CellSeedParams& sp) {
  const auto shapes = placed_shapes();
  const size_t nc = shapes.size();
  // placement checks: 1 dp from the wall and from every other cell
  for (size_t c = 0; c < nc; ++c) {
    double dmin = 1e300;
    for (long n = 0; n < shapes[c].cols(); ++n) {
      const auto x = shapes[c].col(n);
      double d;
      if (wall) d = wall->inside(x(0), x(1), x(2)) ? wall->distance(x(0), x(1), x(2)) : -wall->distance(x(0), x(1), x(2));
      else d = channel_half - std::abs(x(1));
      dmin = std::min(dmin, d);
    }
    if (dmin < sp.dp) {
      std::ostringstream s;
      s << "cell " << c + 1 << " at (" << place_[c].center.transpose() << ") um comes within " << dmin
        << " um of the wall; at least dp = " << sp.dp << " um is required";
      throw std::invalid_argument(s.str());
    }
  }
  std::vector<WallSurface> surfaces;
  std::vector<std::unique_ptr<SurfaceQuery>> q;
  for (size_t c = 0; c < nc; ++c) {
    surfaces.push_back({shapes[c], file_.topo.triangles, std::vector<std::uint8_t>(file_.topo.triangles.size(), 0)});
    q.push_back(std::make_unique<SurfaceQuery>(surfaces.back()));
  }
  for (size_t c = 0; c < nc; ++c)
    for (size_t e = c + 1; e < nc; ++e) {
      double dmin = 1e300;
      for (long n = 0; n < shapes[e].cols(); ++n) {
        const auto x = shapes[e].col(n);
        const double d = q[c]->distance(x(0), x(1), x(2));
        dmin = q[c]->inside(x(0), x(1), x(2)) ? std::min(dmin, -d) : std::min(dmin, d);
      }
      if (dmin < sp.dp) {
        std::ostringstream s;
        s << "cells " << c + 1 << " and " << e + 1 << " come within " << dmin << " um of each other; at least dp = "
          << sp.dp << " um is required";
        throw std::invalid_argument(s.str());
      }
    }
  // Remove plasma inside or within the clearance of a membrane; count the lattice points that
  // become cytoplasm (inside, beyond the clearance).
  std::vector<char> keep(p.size(), 1);
  std::vector<std::vector<Eigen::Vector3d>> cyt(nc);
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.is_wall(i)) continue;
    for (size_t c = 0; c < nc && keep[i]; ++c) {
      const double d = q[c]->distance(p.x[i], p.y[i], p.z[i]);
      const bool in = q[c]->inside(p.x[i], p.y[i], p.z[i]);
      if (in && d >= sp.clearance) cyt[c].emplace_back(p.x[i], p.y[i], p.z[i]);
      if (in || d < sp.clearance) keep[i] = 0;
    }
  }
  p.compact(keep);
  std::int64_t next_id = 0;
  for (auto id : p.id) next_id = std::max(next_id, id + 1);
  const int N = file_.topo.num_nodes;
  // A membrane particle stands for a shell of thickness dp: volume A0 dp / N, half inside.
  const double Vm = file_.ref.A0 * sp.dp / N;
  for (size_t c = 0; c < nc; ++c) {
    nodes_[c].clear();
    for (int n = 0; n < N; ++n) {
      const size_t k = p.size();
      p.add(shapes[c](0, n), shapes[c](1, n), shapes[c](2, n), Species::membrane, sp.rho_membrane * Vm, sp.rho_membrane);
      p.id[k] = next_id++;
      p.cell[k] = static_cast<std::int32_t>(c);
      nodes_[c].push_back(p.id[k]);
    }
    const double Vrest = rest_volume_;  // rotation and translation keep it
    const double Vcyt = Vrest - 0.5 * N * Vm;
    if (cyt[c].empty() || Vcyt <= 0)
      throw std::invalid_argument("cell " + std::to_string(c + 1) + ": no cytoplasm fits inside at dp = " + std::to_string(sp.dp) + " um");
    // masses chosen so that the cytoplasm at rest density fills the rest volume exactly
    const double mc = sp.rho_cytoplasm * Vcyt / static_cast<double>(cyt[c].size());
    for (const auto& x : cyt[c]) {
      const size_t k = p.size();
      p.add(x(0), x(1), x(2), Species::cytoplasm, mc, sp.rho_cytoplasm);
      p.id[k] = next_id++;
      p.cell[k] = static_cast<std::int32_t>(c);
    }
  }
  reindex(p);
}

void Cells::reindex(const sph::ParticleSet& p) {
  std::int64_t mx = 0;
  for (auto id : p.id) mx = std::max(mx, id);
  index_of_id_.assign(static_cast<size_t>(mx + 1), -1);
  for (size_t i = 0; i < p.size(); ++i) index_of_id_[static_cast<size_t>(p.id[i])] = static_cast<std::int64_t>(i);
}

Points Cells::positions(const sph::ParticleSet& p, const sph::Box& box, size_t c) const {
  const auto& ids = nodes_[c];
  Points x(3, static_cast<long>(ids.size()));
  const auto i0 = static_cast<size_t>(index_of_id_[static_cast<size_t>(ids[0])]);
  for (size_t n = 0; n < ids.size(); ++n) {
    const auto i = static_cast<size_t>(index_of_id_[static_cast<size_t>(ids[n])]);
    // unwrapped relative to the first node, so a cell straddling x = 0 / L stays whole
    x(0, static_cast<long>(n)) = p.x[i0] + box.wrap_delta(0, p.x[i] - p.x[i0]);
    x(1, static_cast<long>(n)) = p.y[i0] + box.wrap_delta(1, p.y[i] - p.y[i0]);
    x(2, static_cast<long>(n)) = p.z[i0] + box.wrap_delta(2, p.z[i] - p.z[i0]);
  }
  return x;
}

void Cells::velocities(const sph::ParticleSet& p, size_t c, Points& v) const {
  const auto& ids = nodes_[c];
  v.resize(3, static_cast<long>(ids.size()));
  for (size_t n = 0; n < ids.size(); ++n) {
    const auto i = static_cast<size_t>(index_of_id_[static_cast<size_t>(ids[n])]);
    v.col(static_cast<long>(n)) << p.vx[i], p.vy[i], p.vz[i];
  }
}

// Cells in parallel (each writes only its own nodes' forces; Membrane::forces is const).
void Cells::apply_forces(sph::ParticleSet& p, const sph::Box& box) {
  const size_t nc = nodes_.size();
  work_x_.resize(nc);
  work_f_.resize(nc);
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t c = 0; c < nc; ++c) {
    Points& x = work_x_[c];
    Points& f = work_f_[c];
    x = positions(p, box, c);
    f.resize(3, x.cols());
    membranes_[c]->forces(x, f);
    const auto& ids = nodes_[c];
    for (size_t n = 0; n < ids.size(); ++n) {
      const auto i = static_cast<size_t>(index_of_id_[static_cast<size_t>(ids[n])]);
      p.fx[i] = f(0, static_cast<long>(n));
      p.fy[i] = f(1, static_cast<long>(n));
      p.fz[i] = f(2, static_cast<long>(n));
    }
  }
}

}  // namespace rbc::flow
