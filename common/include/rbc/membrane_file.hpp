#pragma once
// The one contract between shapegen and flowsolver: a versioned HDF5 membrane file.
// Schema (version 1) is documented in README.md ("Membrane file").
#include <string>

#include "rbc/membrane.hpp"

namespace rbc {

inline constexpr const char* kMembraneSchema = "rbc-membrane";
// Version 2 added the in-plane spring form (moduli/stretching; wlc-pow: mu0_N_per_m,
// temperature_K). A harmonic membrane is still written as version 1 (what it was: programs
// from before read it as they did), a wlc-pow one as version 2, which those programs refuse
// instead of taking its springs for harmonic ones. Both versions are read; a version-1 file
// (no `stretching` attribute) is harmonic.
inline constexpr std::int64_t kMembraneSchemaVersion = 2;  // the newest written and read

struct MembraneFileData {
  Topology topo;
  Points rest;    // rest-shape node positions (um)
  Points sphere;  // the triangulated reference sphere (um)
  MembraneReference ref;
  MembraneModuli moduli;
  double radius = 0;          // sphere radius (um)
  double reduced_volume = 0;  // V0 / V_sphere-mesh
  EnergyBreakdown energies;   // at the rest shape (internal units)
  std::string program, version, config_toml;
};

// Writes atomically (temporary name, then rename).
void write_membrane_file(const std::string& path, const MembraneFileData& d);
// What write_membrane_file_if_changed did with the file at its path.
struct MembraneWriteResult {
  enum class Action { created, replaced, kept } action = Action::created;
  std::string digest;                // membrane_digest() of the cells now at the path
  std::string version, config_toml;  // the provenance of the file now at the path (the old one's when kept)
  std::string reason;                // replaced: why the existing file was not kept
};
// Writes the file to its temporary as write_membrane_file does, then compares the cells
// (membrane_digest: topology, rest shape, sphere, reference, moduli, radius, reduced volume) of
// the temporary with those of an existing file at `path`: when they are the same, the existing
// file is kept as it is, with its time stamp and the provenance recorded inside it (the program
// and version that made it, their config, its creation time), and the temporary removed;
// otherwise (other cells, or an existing file that is no readable membrane file) it is
// replaced. So rerunning a rebuilt shapegen that makes the same cells does not make the runs
// downstream of the file out of date (make compares time stamps). Throws as write_membrane_file.
MembraneWriteResult write_membrane_file_if_changed(const std::string& path, const MembraneFileData& d);
// Validates schema name, version, shapes and topology; throws io::IoError naming the file.
MembraneFileData read_membrane_file(const std::string& path);

// A digest of what a cell is made of: the topology, the rest shape, the sphere, the reference
// (lengths, areas, angles, A0, V0), the moduli, the radius and the reduced volume, not the
// provenance (program, version, creation time, the producer's config) nor the rest-shape
// energies derived from the rest. A checkpoint keeps it so that a run continues only with
// the same cells, and a rerun shapegen that writes the same membrane does not discard it.
std::string membrane_digest(const MembraneFileData& d);

}  // namespace rbc
