#include "run_size.hpp"

#include <unistd.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "rbc/config.hpp"

namespace rbc::flow {

RunSize estimate_run_size(double lx, double ly, double lz, double dp, double h_factor, double skin,
                          double mesh_area, double mesh_size) {
  RunSize s;
  s.particles = (lx / dp) * (ly / dp) * (lz / dp);
  const double reach = h_factor * (2.0 + skin);  // support 2h plus the skin (skin x h), in dp
  s.neighbours = 4.0 / 3.0 * std::numbers::pi * reach * reach * reach;
  s.bytes = s.particles * (600.0 + 20.0 * s.neighbours);
  // gmsh: an equilateral triangle of side mesh_size has area 0.433 mesh_size^2
  if (mesh_area > 0 && mesh_size > 0) s.mesh_triangles = mesh_area / (0.433 * mesh_size * mesh_size);
  return s;
}

void add_cells(RunSize& s, double cells, int nodes) {
  s.cells = cells;
  s.cell_nodes = cells * nodes;
  s.bytes += s.cell_nodes * (600.0 + 20.0 * s.neighbours + 300.0);
}

void add_samples(RunSize& s, double samples, double cells) {
  s.samples = samples;
  s.bytes += samples * (100.0 + 400.0 * cells);
}

double memory_limit_bytes(double max_memory_gb) {
  if (max_memory_gb > 0) return max_memory_gb * 1e9;
  const double pages = static_cast<double>(sysconf(_SC_PHYS_PAGES)), page = static_cast<double>(sysconf(_SC_PAGESIZE));
  return pages > 0 && page > 0 ? 0.8 * pages * page : 16e9;
}

std::string describe(const RunSize& s, double limit_bytes) {
  std::ostringstream o;
  o.precision(3);
  o << "size estimate: " << s.particles << " particles (bounding box), " << s.neighbours
    << " neighbours each, " << s.bytes / 1e9 << " GB (limit " << limit_bytes / 1e9 << " GB, run.max_memory)";
  if (s.mesh_triangles > 0) o << ", wall mesh " << s.mesh_triangles << " triangles";
  if (s.cells > 0) o << ", " << s.cells << " cells of " << s.cell_nodes / s.cells << " nodes";
  if (s.samples > 0) o << ", " << s.samples << " time-series samples";
  return o.str();
}

void check_run_size(const RunSize& s, double limit_bytes, const std::string& what, const std::string& remedy) {
  if (s.mesh_triangles > 2e7)
    throw config::ConfigError(describe(s, limit_bytes) + ": the wall mesh would need more than 2e7 triangles; " +
                              "raise the mesh size or shrink the geometry (" + what + ")");
  if (!(s.bytes <= limit_bytes))
    throw config::ConfigError(describe(s, limit_bytes) + ": more memory than the limit; " +
                              (remedy.empty() ? std::string("coarsen sph.dp, shrink the geometry or lower sph.h_factor")
                                              : remedy) +
                              " (" + what + "), or raise run.max_memory");
}

}  // namespace rbc::flow
