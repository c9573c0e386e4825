#include "cells.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "rbc/measures.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc::flow {

using sph::Species;

Cells::Cells(MembraneFileData file, std::vector<CellPlacement> placements)
    : file_(std::move(file)), place_(std::move(placements)) {
  topo_ = std::make_shared<const Topology>(file_.topo);
  for (size_t c = 0; c < place_.size(); ++c) {
    const auto factor = [c](double f, const char* what) {  // a scale on the file's moduli
      if (!(f > 0) || !std::isfinite(f)) {
        std::ostringstream s;
        s << "cell " << c + 1 << ": " << what << ", got " << f;
        throw std::invalid_argument(s.str());
      }
      return f;
    };
    const double k = factor(place_[c].kb_scale,
                            "bending scale (cells.kb_scale / cells.kb_scales) must be a positive factor on the "
                            "membrane file's K_B");
    const double a = factor(place_[c].area_scale,
                            "area scale (cells.area_scale) must be a positive factor on the membrane file's K_a and K_A");
    if (!(place_[c].axis.norm() > 0)) throw std::invalid_argument("cell " + std::to_string(c + 1) + ": axis must not be zero");
    MembraneModuli m = file_.moduli;
    m.K_B *= k;  // kappa = c K_B scales alike
    m.K_a *= a;
    m.K_A *= a;
    membranes_.push_back(std::make_unique<Membrane>(topo_, file_.ref, m));
  }
  nodes_.resize(place_.size());
  rest_volume_ = enclosed_volume(file_.topo, file_.rest);
  // the unwrap order of positions(): every node but 0, breadth first along the edges, with the
  // node it is reached from (the surface is closed and connected: Topology::from_triangles)
  std::vector<std::vector<int>> adj(static_cast<size_t>(file_.topo.num_nodes));
  for (const auto& e : file_.topo.edges) {
    adj[static_cast<size_t>(e[0])].push_back(e[1]);
    adj[static_cast<size_t>(e[1])].push_back(e[0]);
  }
  std::vector<char> seen(adj.size(), 0);
  std::vector<int> queue{0};
  seen[0] = 1;
  for (size_t q = 0; q < queue.size(); ++q)
    for (int m : adj[static_cast<size_t>(queue[q])])
      if (!seen[static_cast<size_t>(m)]) {
        seen[static_cast<size_t>(m)] = 1;
        queue.push_back(m);
        unwrap_.emplace_back(m, queue[q]);
      }
  if (unwrap_.size() + 1 != adj.size())
    throw std::invalid_argument("membrane mesh: " + std::to_string(adj.size() - 1 - unwrap_.size()) +
                                " nodes are not connected to node 0 by edges");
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
  // The clearance (README, Cells): where it is not given (sp.clearance = 0), each cell's is
  // chosen so that its cytoplasm particle count times dp^3 equals the volume the cytoplasm
  // stands for, V_rest minus the membrane's inner half-shell (A0 dp / 2): the k lattice points
  // inside deepest from the membrane become cytoplasm, k = that volume / dp^3, and the clearance
  // lies between the k-th and the next point's depth. Plasma is removed inside and within the
  // same clearance outside.
  const int N = file_.topo.num_nodes;
  const double Vm = file_.ref.A0 * sp.dp / N;  // a membrane particle: a shell of thickness dp, half inside
  const double Vfill = rest_volume_ - 0.5 * N * Vm;
  const double dp3 = sp.dp * sp.dp * sp.dp;
  std::vector<std::vector<std::pair<double, size_t>>> inside(nc);  // (depth, particle) of lattice points inside
  std::vector<std::vector<std::pair<double, size_t>>> near(nc);    // (distance, particle) outside, within `band`
  const double band = std::max(2 * sp.dp, sp.clearance + sp.dp);  // beyond any clearance used
  for (size_t c = 0; c < nc; ++c) {
    const Eigen::Vector3d lo = shapes[c].rowwise().minCoeff().transpose().array() - band;
    const Eigen::Vector3d hi = shapes[c].rowwise().maxCoeff().transpose().array() + band;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p.is_wall(i)) continue;
      if (p.x[i] < lo(0) || p.x[i] > hi(0) || p.y[i] < lo(1) || p.y[i] > hi(1) || p.z[i] < lo(2) || p.z[i] > hi(2)) continue;
      const double d = q[c]->distance(p.x[i], p.y[i], p.z[i]);
      if (q[c]->inside(p.x[i], p.y[i], p.z[i])) inside[c].emplace_back(d, i);
      else if (d < band) near[c].emplace_back(d, i);
    }
    std::sort(inside[c].begin(), inside[c].end(), std::greater<>());
  }
  std::vector<char> keep(p.size(), 1);
  std::vector<std::vector<Eigen::Vector3d>> cyt(nc);
  std::vector<double> clearance(nc, sp.clearance);
  for (size_t c = 0; c < nc; ++c) {
    const auto& in = inside[c];
    size_t k = 0;
    if (sp.clearance > 0) {
      while (k < in.size() && in[k].first >= sp.clearance) ++k;
    } else {
      k = std::min(in.size(), static_cast<size_t>(std::lround(Vfill / dp3)));
      clearance[c] = k == 0 ? 0.5 * sp.dp : k < in.size() ? 0.5 * (in[k - 1].first + in[k].first) : 0.5 * in[k - 1].first;
    }
    for (size_t m = 0; m < in.size(); ++m) {
      keep[in[m].second] = 0;
      if (m < k) cyt[c].emplace_back(p.x[in[m].second], p.y[in[m].second], p.z[in[m].second]);
    }
    for (const auto& [d, i] : near[c])
      if (d < clearance[c]) keep[i] = 0;
  }
  p.compact(keep);
  std::int64_t next_id = 0;
  for (auto id : p.id) next_id = std::max(next_id, id + 1);
  seed_stats_.clear();
  for (size_t c = 0; c < nc; ++c) {
    nodes_[c].clear();
    for (int n = 0; n < N; ++n) {
      const size_t k = p.size();
      p.add(shapes[c](0, n), shapes[c](1, n), shapes[c](2, n), Species::membrane, sp.rho_membrane * Vm, sp.rho_membrane);
      p.id[k] = next_id++;
      p.cell[k] = static_cast<std::int32_t>(c);
      nodes_[c].push_back(p.id[k]);
    }
    const double Vcyt = Vfill;  // rotation and translation keep the rest volume
    if (cyt[c].empty() || Vcyt <= 0)
      throw std::invalid_argument("cell " + std::to_string(c + 1) + ": no cytoplasm fits inside at dp = " + std::to_string(sp.dp) + " um");
    // masses chosen so that the cytoplasm at rest density fills the rest volume exactly
    const double mc = sp.rho_cytoplasm * Vcyt / static_cast<double>(cyt[c].size());
    seed_stats_.push_back({cyt[c].size(), Vcyt, mc / (sp.rho_cytoplasm * dp3), clearance[c]});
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
  Points x(3, static_cast<long>(nodes_[c].size()));
  // Unwrapped across periodic boundaries along the mesh's edges, each node next to the node it
  // was reached from (unwrap_, breadth first from node 0): exact while every edge is shorter than
  // half the period, whatever the cell's length. (Unwrapping each node next to node 0 broke a
  // cell stretched beyond half the period: its far end jumped by one period, and the membrane
  // forces of triangles 30 um across blew the run up; README, Cells.)
  // A node's position is its particle's plus a whole number of periods (none where the cell
  // does not straddle a boundary: the particles' own coordinates).
  const std::array<const std::vector<double>*, 3> px = {&p.x, &p.y, &p.z};
  const size_t i0 = index_of(c, 0);
  x.col(0) << p.x[i0], p.y[i0], p.z[i0];
  for (const auto& [n, from] : unwrap_) {
    const size_t i = index_of(c, n), j = index_of(c, from);
    const auto ln = static_cast<long>(n), lf = static_cast<long>(from);
    for (int a = 0; a < 3; ++a) {
      const double xi = (*px[static_cast<size_t>(a)])[i], xj = (*px[static_cast<size_t>(a)])[j];
      if (!box.periodic[static_cast<size_t>(a)]) {
        x(a, ln) = xi;
        continue;
      }
      const double L = box.length(a), u = x(a, lf) + box.wrap_delta(a, xi - xj);
      x(a, ln) = xi + L * std::round((u - xi) / L);
    }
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

std::vector<double> Cells::content_volumes(const sph::ParticleSet& p) const {
  std::vector<double> v(nodes_.size(), 0.0);
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.cell[i] < 0 || static_cast<size_t>(p.cell[i]) >= v.size()) continue;
    const auto s = static_cast<Species>(p.species[i]);
    const double w = sph::content_share(s);
    v[static_cast<size_t>(p.cell[i])] += w * p.m[i] / p.rho[i];
  }
  return v;
}

// Cells in parallel (each writes only its own nodes' forces; Membrane::forces is const).
void Cells::apply_forces(sph::ParticleSet& p, const sph::Box& box) {
  const size_t nc = nodes_.size();
  work_x_.resize(nc);
  work_f_.resize(nc);
  const std::vector<double> Vc = coupling_K_ > 0 ? content_volumes(p) : std::vector<double>(nc, 0.0);
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t c = 0; c < nc; ++c) {
    Points& x = work_x_[c];
    Points& f = work_f_[c];
    x = positions(p, box, c);
    f.resize(3, x.cols());
    membranes_[c]->forces(x, f);
    // the volume coupling has the volume term's form with K and the contents' volume as V0
    if (coupling_K_ > 0) make_volume(topo_, {coupling_K_, Vc[c]})->add_forces(x, f);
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
