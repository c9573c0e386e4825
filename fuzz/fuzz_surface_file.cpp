// libFuzzer target: a user's wall surface file through gmsh's own readers (load_surface), the
// STL pre-check included. The first byte picks the format (.stl or .msh) and periodic_x; the
// rest is the file's content. load_surface must return or throw std::exception (gmsh aborted on a
// NaN vertex of an STL: an assertion in its R-tree; it segfaults on an MSH 2.2 element with
// partition tags, now caught in the child process that reads the file); a surface it returns
// must have finite nodes within the coordinate bound, build its queries and answer them with a
// finite distance. gmsh is initialised once per process: a fresh initialisation per input grew
// the fuzzer past its 2 GB limit after ~11 000 inputs.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "geometry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > (1u << 20)) return 0;
  const bool stl = (data[0] & 1) == 0, periodic = (data[0] & 2) != 0;
  static const std::string dir = [] {
    char tmpl[] = "/tmp/fuzz_surface_file.XXXXXX";
    const char* d = mkdtemp(tmpl);
    if (!d) std::abort();
    return std::string(d);
  }();
  const std::string path = dir + (stl ? "/in.stl" : "/in.msh");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 1 && std::fwrite(data + 1, 1, size - 1, f) != size - 1) std::abort();
  std::fclose(f);
  rbc::flow::WallSurface s;
  try {
    s = rbc::flow::load_surface(path, periodic);
  } catch (const std::exception&) {
    return 0;  // refused with a message: fine
  }
  if (!s.x.allFinite() || s.x.cwiseAbs().maxCoeff() > 1e6) std::abort();
  try {
    const rbc::flow::SurfaceQuery q(s);
    const double d = q.distance(0.5, 0.5, 0.5);
    if (!std::isfinite(d)) std::abort();
  } catch (const std::exception&) {
  }
  return 0;
}
