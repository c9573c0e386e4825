#pragma once
// The one contract between shapegen and flowsolver: a versioned HDF5 membrane file.
// Schema (version 1) is documented in README.md ("Membrane file").
#include <string>

#include "rbc/membrane.hpp"

namespace rbc {

inline constexpr const char* kMembraneSchema = "rbc-membrane";
inline constexpr std::int64_t kMembraneSchemaVersion = 1;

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
// Validates schema name, version, shapes and topology; throws io::IoError naming the file.
MembraneFileData read_membrane_file(const std::string& path);

}  // namespace rbc
