#pragma once
// The size of a run, estimated from the scene before any heavy work (meshing, seeding), so
// that a scene too large for the machine is refused with a clear message instead of sitting
// in the mesher for minutes or running out of memory (issue #13, item 4).
#include <string>

namespace rbc::flow {

struct RunSize {
  double particles = 0;      // fluid + wall particles (upper bound: the bounding box, filled)
  double neighbours = 0;     // partners per particle within the support plus the list skin
  double bytes = 0;          // estimated peak memory
  double mesh_triangles = 0; // of the wall surface gmsh is asked to generate (0: none)
  double cells = 0, cell_nodes = 0;  // membranes and their nodes in all (add_cells)
  double samples = 0;        // time-series rows (add_samples)
};

// The estimate for a bounding box lx x ly x lz (um) seeded at spacing dp with h = h_factor dp
// and the list skin (sph.skin, x h); mesh_area / mesh_size: the wall surface gmsh meshes (0:
// none). Per particle: 600 bytes of fields and packed records and 20 bytes per neighbour within
// 2h + skin (list entries, padding, per-thread reactions): 2.4 kB at h = 1.3 dp, the figure
// bench_flow measures at dp 0.4.
RunSize estimate_run_size(double lx, double ly, double lz, double dp, double h_factor, double skin,
                          double mesh_area, double mesh_size);

// Adds `cells` membranes of `nodes` nodes each: every node is a particle (2.4 kB, as above) and
// holds ~300 bytes of membrane state (positions, forces, reference, topology).
void add_cells(RunSize& s, double cells, int nodes);
// Adds `samples` time-series rows (~100 bytes, and ~400 bytes per cell for the cells' rows).
void add_samples(RunSize& s, double samples, double cells);

// The memory a run may use: run.max_memory (GB) when > 0, else 80 % of the machine's physical
// memory.
double memory_limit_bytes(double max_memory_gb);

// Throws config::ConfigError when the estimate exceeds the limit or gmsh would be asked for more
// than 20 million triangles; `what` names the scene's keys that set the size.
// `remedy` (default: a coarser dp, a smaller geometry or h) is what the message suggests.
void check_run_size(const RunSize& s, double limit_bytes, const std::string& what, const std::string& remedy = "");

// One line for the log: particles, neighbours, memory.
std::string describe(const RunSize& s, double limit_bytes);

}  // namespace rbc::flow
