#pragma once
// A flowsolver scene: the config schema, and the simulation it builds (geometry, particles,
// SPH parameters, diagnostics planes).
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "cells.hpp"
#include "geometry.hpp"
#include "rbc/config.hpp"
#include "seeding.hpp"
#include "sph_solver.hpp"

namespace rbc::flow {

const config::Schema& schema();

struct Scene {
  config::Config cfg;
  std::string type;  // capillary | channel | surface
  std::optional<CapillaryProfile> profile;
  std::optional<ChannelParams> channel;
  WallSurface surface;                  // capillary / surface: the wall (written for ParaView)
  std::unique_ptr<SurfaceQuery> query;  // capillary / surface
  SphParams sph;
  sph::Box box;
  double flow_length = 0;  // length the pressure drop acts over (periodic length)
  double section_x = 0;    // plane of the flow-rate diagnostic (narrowest section)
  double max_density_error = 0.05;
  double end_time = 0;  // internal time units: run.end_time, or run.end_strain / shear rate
  std::unique_ptr<Cells> cells;  // red blood cells, if any
  std::string membrane_digest;   // membrane_digest() of the cells' membrane file (cells only)
  // wall penalty (wall_penalty.hpp): acceleration at the depth (um/us^2, 0: off) and the depth (um)
  double wall_penalty = 0, wall_penalty_depth = 0;
  // Sheared channel: 2 v / H (1/us, internal); 0 otherwise.
  double shear_rate() const;
  // True where a non-wall particle at (x, y, z) has left the fluid region.
  bool escaped(double x, double y, double z) const;
};

// Builds the geometry and the SPH parameters; seeds particles unless `seed` is false (resume).
// One function per section of the scene file (scene.cpp), called in this order: the cells'
// membrane file (for the run's size), the geometry (capillary / channel / surface, with the
// seeding), sph, fluid, drive, the sound speed (and the wall penalty, which scales with c^2),
// run (the end time and the outputs' counts), cells (placements, contact, volume coupling,
// their particles), the channel's initial shear.
// `seeded_dp` (resume): the spacing the seeding used, which may differ from sph.dp where it was
// adjusted to fit a periodic length; h and everything derived from dp follow it, so that a
// resumed run continues bit for bit. Throws config::ConfigError / std::invalid_argument with
// the reason for bad input.
// Bounds on values that reach libraries or sizes (issue: a hostile user's inputs): OpenMP
// threads, any length (a key in um), time-series rows and VTK frames of a run.
inline constexpr int kMaxThreads = 1024;
inline constexpr double kMaxLength = 1e6;      // um
inline constexpr double kMaxSamples = 1e7;     // rows of flow.h5 (and of cells.h5 per cell)
inline constexpr double kMaxFrames = 1e6;      // particles_NNNNNN.vtu
// Every length key (unit um) within +-kMaxLength: throws config::ConfigError naming the key.
void check_lengths(const config::Config& cfg);
// The scene's file and directory keys made absolute and canonical (cells.membrane_file,
// surface.file when the file exists; run.output_dir), so that a checkpoint names the same
// files from any working directory. Called on a fresh scene and after --resume's overrides.
void resolve_paths(config::Config& cfg);
// run.series_interval, or a tenth of run.output_interval (us).
double sample_interval(const config::Config& cfg);

Scene build_scene(const config::Config& cfg, bool seed, sph::ParticleSet& particles, std::ostream& log,
                  double seeded_dp = 0.0);

}  // namespace rbc::flow
