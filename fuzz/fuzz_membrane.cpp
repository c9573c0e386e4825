// libFuzzer target (issue #13): the membrane-file reader's checks. The input's bytes overwrite
// values of a valid membrane file (positions, reference lengths / areas / angles, moduli,
// triangle indices), which is written and read back: read_membrane_file must return or throw
// io::IoError, never crash, and what it returns must be finite. (HDF5's own parser is not the
// target: the bytes go into values, not into the file format.)
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "rbc/io.hpp"
#include "rbc/membrane_file.hpp"
#include "rbc/measures.hpp"
#include "rest_shape.hpp"

namespace {

const rbc::MembraneFileData& base() {
  static const rbc::MembraneFileData d = rbc::shapegen::default_rest_shape(42);
  return d;
}

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool take(void* out, std::size_t k) {
    if (n < k) return false;
    std::memcpy(out, p, k);
    p += k;
    n -= k;
    return true;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rbc::MembraneFileData d = base();
  Reader r{data, size};
  // a stream of (selector, index, value) records, each editing one value
  std::uint8_t sel;
  std::uint16_t idx;
  double v;
  while (r.take(&sel, 1) && r.take(&idx, 2) && r.take(&v, 8)) {
    switch (sel % 9) {
      case 0: d.rest(idx % 3, idx % d.rest.cols()) = v; break;
      case 1: d.sphere(idx % 3, idx % d.sphere.cols()) = v; break;
      case 2: d.ref.spring_length[idx % d.ref.spring_length.size()] = v; break;
      case 3: d.ref.triangle_area[idx % d.ref.triangle_area.size()] = v; break;
      case 4: d.ref.rest_angle[idx % d.ref.rest_angle.size()] = v; break;
      case 5: d.moduli.K_S = v; break;
      case 6: d.ref.A0 = v; break;
      case 7: d.reduced_volume = v; break;
      case 8: {  // a node index: the value's low 32 bits
        std::int32_t k;
        std::memcpy(&k, &v, sizeof k);
        d.topo.triangles[idx % d.topo.triangles.size()][idx % 3] = k;
        break;
      }
    }
  }
  static const std::string path = "/tmp/fuzz_membrane_" + std::to_string(::getpid()) + ".h5";
  try {
    rbc::write_membrane_file(path, d);
  } catch (const std::exception&) {
    return 0;  // the writer may refuse a broken topology
  }
  try {
    const auto m = rbc::read_membrane_file(path);
    for (long i = 0; i < m.rest.size(); ++i)
      if (!std::isfinite(m.rest.data()[i])) __builtin_trap();  // accepted a non-finite node
    rbc::enclosed_volume(m.topo, m.rest);
  } catch (const rbc::io::IoError&) {
  }
  return 0;
}
