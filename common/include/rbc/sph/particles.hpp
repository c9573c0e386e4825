#pragma once
// Particle data as structure of arrays, owned by the solver and passed by reference. Every
// per-particle array is listed once in for_each_field(), which drives permutation (sorting
// by cell), checkpoints and output: a new field is added in one place.
#include <cstdint>
#include <string>
#include <vector>

#include "rbc/sph/neighbours.hpp"

namespace rbc::sph {

enum class Species : std::uint8_t { plasma = 0, cytoplasm = 1, membrane = 2, wall = 3 };
inline constexpr int kNumSpecies = 4;
inline const char* species_name(Species s) {
  switch (s) {
    case Species::plasma: return "plasma";
    case Species::cytoplasm: return "cytoplasm";
    case Species::membrane: return "membrane";
    case Species::wall: return "wall";
  }
  return "?";
}

// A particle's share of its cell's content volume (m / rho of it counts towards the cell): the
// cytoplasm whole, a membrane particle half (its shell straddles the surface), else nothing.
// Cells::content_volumes and SphSolver::cell_volume_rates both use it.
inline double content_share(Species s) {
  return s == Species::cytoplasm ? 1.0 : s == Species::membrane ? 0.5 : 0.0;
}

struct ParticleSet {
  std::vector<double> x, y, z;     // position (um)
  std::vector<double> vx, vy, vz;  // velocity (um/us = m/s); walls: extrapolated (Adami)
  std::vector<double> ax, ay, az;  // acceleration at the current state (um/us^2)
  std::vector<double> rho, drho;   // density (pg/um^3) and its rate
  std::vector<double> p;           // pressure (kPa)
  std::vector<double> m;           // mass (pg)
  std::vector<double> fx, fy, fz;  // external force (nN): membrane forces on membrane nodes
  std::vector<double> wvx, wvy, wvz;  // walls: prescribed velocity
  std::vector<double> x0, y0, z0;     // positions at the last neighbour-list build
  std::vector<std::uint8_t> species;
  std::vector<std::int64_t> id;    // stable id: unchanged by sorting
  std::vector<std::int32_t> cell;  // RBC index of membrane / cytoplasm particles, else -1

  size_t size() const { return x.size(); }

  template <class F>
  void for_each_field(F&& f) {
    f("x", x); f("y", y); f("z", z);
    f("vx", vx); f("vy", vy); f("vz", vz);
    f("ax", ax); f("ay", ay); f("az", az);
    f("rho", rho); f("drho", drho); f("p", p); f("m", m);
    f("fx", fx); f("fy", fy); f("fz", fz);
    f("wvx", wvx); f("wvy", wvy); f("wvz", wvz);
    f("x0", x0); f("y0", y0); f("z0", z0);
    f("species", species); f("id", id); f("cell", cell);
  }

  void resize(size_t n) {
    for_each_field([n](const char*, auto& v) { v.resize(n); });
  }

  // Appends one particle at rest with the given species, mass and density.
  void add(double px, double py, double pz, Species s, double mass, double density) {
    const size_t i = size();
    resize(i + 1);
    x[i] = x0[i] = px;
    y[i] = y0[i] = py;
    z[i] = z0[i] = pz;
    species[i] = static_cast<std::uint8_t>(s);
    m[i] = mass;
    rho[i] = density;
    id[i] = static_cast<std::int64_t>(i);
    cell[i] = -1;
  }

  // new[k] = old[order[k]] for every field.
  void permute(const std::vector<std::uint32_t>& order) {
    for_each_field([&](const char*, auto& v) {
      auto old = v;
      for (size_t k = 0; k < order.size(); ++k) v[k] = old[order[k]];
    });
  }

  // Keeps the particles with keep[i] != 0, in order.
  void compact(const std::vector<char>& keep) {
    for_each_field([&](const char*, auto& v) {
      size_t k = 0;
      for (size_t i = 0; i < v.size(); ++i)
        if (keep[i]) v[k++] = v[i];
      v.resize(k);
    });
  }

  Positions positions() const { return {x, y, z}; }
  Positions reference_positions() const { return {x0, y0, z0}; }
  bool is_wall(size_t i) const { return species[i] == static_cast<std::uint8_t>(Species::wall); }
  // 1 for wall particles, 0 otherwise (for neighbour lists that skip wall-wall pairs).
  std::vector<std::uint8_t> species_is_wall() const {
    std::vector<std::uint8_t> w(size());
    for (size_t i = 0; i < size(); ++i) w[i] = is_wall(i);
    return w;
  }
};

}  // namespace rbc::sph
