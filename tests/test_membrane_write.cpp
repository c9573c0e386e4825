// write_membrane_file_if_changed (issue #34, item 4): a membrane file is replaced only when its
// cells change; the file kept keeps its bytes, time stamp and the provenance inside it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "rbc/membrane.hpp"
#include "rbc/membrane_file.hpp"

using namespace rbc;
namespace fs = std::filesystem;

namespace {

MembraneFileData small_file(const std::string& version, const std::string& config) {
  const SurfaceMesh s = make_sphere_mesh(42, 3.1);
  MembraneFileData d;
  d.topo = s.topo;
  d.sphere = s.x;
  d.rest = s.x;
  d.ref = MembraneReference::from_sphere(s.topo, s.x, 0.6);
  d.moduli = MembraneModuli::defaults();
  d.radius = 3.1;
  d.reduced_volume = 0.6;
  d.energies = Membrane(std::make_shared<const Topology>(s.topo), d.ref, d.moduli).energies(d.rest);
  d.program = "test";
  d.version = version;
  d.config_toml = config;
  return d;
}

std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool temporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(MembraneWrite, KeptWhenTheCellsAreTheSame) {
  const fs::path dir = fs::temp_directory_path() / ("rbc_membrane_write_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "rbc.h5").string();

  const auto a = write_membrane_file_if_changed(path, small_file("version A", "config A"));
  EXPECT_EQ(a.action, MembraneWriteResult::Action::created);
  EXPECT_EQ(a.version, "version A");
  const auto mtime = fs::last_write_time(path);
  const std::string before = bytes(path);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // "created" (whole seconds) would differ

  // another version and config making the same cells: kept, the first provenance inside
  const auto b = write_membrane_file_if_changed(path, small_file("version B", "config B"));
  EXPECT_EQ(b.action, MembraneWriteResult::Action::kept);
  EXPECT_EQ(b.digest, a.digest);
  EXPECT_EQ(b.version, "version A");
  EXPECT_EQ(b.config_toml, "config A");
  EXPECT_EQ(fs::last_write_time(path), mtime);
  EXPECT_EQ(bytes(path), before);
  EXPECT_EQ(read_membrane_file(path).version, "version A");
  EXPECT_FALSE(temporaries(dir));

  // the energies at the rest shape are derived, no part of the cells: kept too
  auto e = small_file("version C", "");
  e.energies.total *= 2;
  EXPECT_EQ(write_membrane_file_if_changed(path, e).action, MembraneWriteResult::Action::kept);

  // a modulus changed: replaced, the new provenance inside
  auto c = small_file("version C", "config C");
  c.moduli.K_V *= 1.01;
  const auto r = write_membrane_file_if_changed(path, c);
  EXPECT_EQ(r.action, MembraneWriteResult::Action::replaced);
  EXPECT_NE(r.digest, a.digest);
  EXPECT_NE(r.reason.find("its cells differ"), std::string::npos) << r.reason;
  EXPECT_EQ(read_membrane_file(path).version, "version C");
  EXPECT_EQ(membrane_digest(read_membrane_file(path)), r.digest);
  EXPECT_FALSE(temporaries(dir));

  // one node of the rest shape moved by one ulp: other cells
  auto d = small_file("version D", "");
  d.moduli.K_V = c.moduli.K_V;
  d.rest(0, 0) = std::nextafter(d.rest(0, 0), 1e9);
  EXPECT_EQ(write_membrane_file_if_changed(path, d).action, MembraneWriteResult::Action::replaced);

  // an existing file that is no membrane file: replaced, saying why
  { std::ofstream(path) << "not hdf5\n"; }
  const auto z = write_membrane_file_if_changed(path, small_file("version E", ""));
  EXPECT_EQ(z.action, MembraneWriteResult::Action::replaced);
  EXPECT_NE(z.reason.find("not a readable membrane file"), std::string::npos) << z.reason;
  EXPECT_EQ(read_membrane_file(path).version, "version E");
  EXPECT_FALSE(temporaries(dir));
  fs::remove_all(dir);
}
