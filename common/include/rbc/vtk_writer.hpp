#pragma once
// ParaView output: binary (appended, zlib) .vtp surfaces and .vtu point clouds from one list
// of named fields, plus .pvd time indexes. Written atomically.
#include <string>
#include <vector>

#include "rbc/mesh.hpp"

namespace rbc::vtk {

struct Field {
  std::string name;
  int components;             // 1 or 3
  std::vector<double> data;   // size = components * count
};

struct Metadata {  // stored as VTK field data: traceability
  std::string version, config_toml;
  double time = 0;  // simulated time (us), 0 for static outputs
};

void write_surface(const std::string& path, const Topology& topo, ConstPointsRef x,
                   const std::vector<Field>& point_fields, const std::vector<Field>& cell_fields,
                   const Metadata& meta);

void write_points(const std::string& path, ConstPointsRef x, const std::vector<Field>& point_fields,
                  const Metadata& meta);

struct PvdEntry {
  double time;
  std::string file;  // relative to the .pvd
};
void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries);
// A .pvd index as text ("time file" per line, time to 17 digits) and back, for checkpoints.
std::string pvd_to_string(const std::vector<PvdEntry>& entries);
std::vector<PvdEntry> pvd_from_string(const std::string& text);

// The entries of a .pvd in directory `from`, made relative to directory `to` (a run resumed
// into a new output directory lists the files it wrote before in the old one).
std::vector<PvdEntry> rebased(std::vector<PvdEntry> entries, const std::string& from, const std::string& to);

}  // namespace rbc::vtk
