// gmsh is used only here: the capillary as a revolved profile, and users' STL / .msh files.
#include <gmsh.h>
#include <omp.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <numbers>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "geometry.hpp"
#include "isolated_call.hpp"
#include "rbc/membrane_terms.hpp"

namespace rbc::flow {
namespace {

// One gmsh use at a time, on a cleared model. gmsh is initialised once per process: every
// initialize/finalize pair leaves memory behind inside gmsh 4.8 (reachable, so no leak report),
// growing faster than linearly with the number of pairs (2 000 pairs: +28 MB; under ASan the
// surface fuzzer reached its 2 GB limit after ~11 000). A cleared model (gmsh::clear deletes every
// model with its OpenCASCADE data) gives the same mesh as a fresh initialisation: the flow tests
// build the capillary twice in one process and compare. Each session sets every option it
// depends on. gmsh::initialize() sets OpenMP to one thread and leaves it so: restore it on exit.
class GmshSession {
 public:
  GmshSession() : lock_(mutex()), threads_(omp_get_max_threads()) {
    static const bool initialised = [] {
      gmsh::initialize(0, nullptr, false);
      return true;
    }();
    (void)initialised;
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::clear();
    gmsh::option::setNumber("General.NumThreads", 1);  // meshing with threads is not reproducible
    gmsh::option::setNumber("Mesh.MaxNumThreads2D", 1);
  }
  ~GmshSession() {
    try {
      gmsh::clear();
    } catch (...) {  // a destructor must not throw; the next session clears again
    }
    omp_set_num_threads(threads_);
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;  // gmsh's state is global and not thread-safe
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  int threads_;
};

// All triangles of the current gmsh model, with node tags mapped to indices.
void extract_triangles(Points& x, std::vector<Triangle>& tris) {
  std::vector<std::size_t> tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false);
  std::unordered_map<std::size_t, int> index;
  x.resize(3, static_cast<long>(tags.size()));
  for (size_t i = 0; i < tags.size(); ++i) {
    index[tags[i]] = static_cast<int>(i);
    for (int c = 0; c < 3; ++c) x(c, static_cast<long>(i)) = coord[3 * i + c];
  }
  std::vector<std::size_t> etags, enodes;
  gmsh::model::mesh::getElementsByType(2, etags, enodes);  // 3-node triangles
  tris.clear();
  for (size_t e = 0; e + 2 < enodes.size(); e += 3)
    tris.push_back({index.at(enodes[e]), index.at(enodes[e + 1]), index.at(enodes[e + 2])});
  if (tris.empty()) throw std::runtime_error("gmsh produced no triangles");
}

void mark_caps(WallSurface& s, double x_lo, double x_hi, double tol) {
  s.cap.assign(s.triangles.size(), 0);
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    bool lo = true, hi = true;
    for (int v : s.triangles[t]) {
      lo = lo && std::abs(s.x(0, v) - x_lo) < tol;
      hi = hi && std::abs(s.x(0, v) - x_hi) < tol;
    }
    s.cap[t] = lo || hi;
  }
}

}  // namespace

WallSurface orient_closed_surface(Points x, std::vector<Triangle> tris, double merge_tol) {
  // every value is checked before use: a file's coordinates may be NaN or inf, and its
  // triangles may name nodes that do not exist
  for (long i = 0; i < x.cols(); ++i)
    if (!x.col(i).allFinite())
      throw std::invalid_argument("node " + std::to_string(i) + " has a non-finite coordinate");
  for (size_t t = 0; t < tris.size(); ++t)
    for (int v : tris[t])
      if (v < 0 || v >= x.cols())
        throw std::invalid_argument("triangle " + std::to_string(t) + " names node " + std::to_string(v) + " of " +
                                    std::to_string(x.cols()));
  if (!(merge_tol > 0) || !std::isfinite(merge_tol))
    throw std::invalid_argument("degenerate surface: its extent is zero or not finite");
  // grid keys must fit a long long: |x| / merge_tol below 2^62
  if (x.size() > 0 && x.cwiseAbs().maxCoeff() / merge_tol > 4e18)
    throw std::invalid_argument("the surface's coordinates span too many orders of magnitude for the node merge");
  // merge coincident nodes (STL stores each triangle's corners separately)
  std::map<std::array<long long, 3>, int> grid;
  std::vector<int> remap(x.cols());
  Points y(3, x.cols());
  int n = 0;
  for (long i = 0; i < x.cols(); ++i) {
    const std::array<long long, 3> key = {std::llround(x(0, i) / merge_tol), std::llround(x(1, i) / merge_tol),
                                          std::llround(x(2, i) / merge_tol)};
    auto [it, fresh] = grid.emplace(key, n);
    if (fresh) y.col(n++) = x.col(i);
    remap[i] = it->second;
  }
  y.conservativeResize(3, n);
  std::vector<Triangle> t2;
  for (auto t : tris) {
    for (int& v : t) v = remap[v];
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) t2.push_back(t);
  }
  if (t2.empty())  // (fuzz_surface: an empty surface went on into enclosed_volume's x.col(0))
    throw std::invalid_argument("no triangle is left once coincident nodes (within " + std::to_string(merge_tol) +
                                ") are merged: every triangle is degenerate");
  // drop nodes that belong to no triangle (gmsh's geometry points, arc centres)
  {
    std::vector<int> used(n, -1);
    int m = 0;
    for (const auto& t : t2)
      for (int v : t)
        if (used[v] < 0) used[v] = m++;
    Points z(3, m);
    for (int i = 0; i < n; ++i)
      if (used[i] >= 0) z.col(used[i]) = y.col(i);
    for (auto& t : t2)
      for (int& v : t) v = used[v];
    y = z;
    n = m;
  }
  // propagate a consistent orientation across shared edges (breadth first)
  std::map<std::pair<int, int>, std::vector<int>> edge_tris;
  for (size_t f = 0; f < t2.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = t2[f][c], b = t2[f][(c + 1) % 3];
      edge_tris[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(f));
    }
  auto has_directed = [&](const Triangle& t, int a, int b) {
    for (int c = 0; c < 3; ++c)
      if (t[c] == a && t[(c + 1) % 3] == b) return true;
    return false;
  };
  std::vector<char> seen(t2.size(), 0);
  for (size_t seed = 0; seed < t2.size(); ++seed) {
    if (seen[seed]) continue;
    seen[seed] = 1;
    std::queue<int> q;
    q.push(static_cast<int>(seed));
    while (!q.empty()) {
      const int f = q.front();
      q.pop();
      for (int c = 0; c < 3; ++c) {
        const int a = t2[f][c], b = t2[f][(c + 1) % 3];
        for (int g : edge_tris[{std::min(a, b), std::max(a, b)}]) {
          if (g == f || seen[g]) continue;
          if (has_directed(t2[g], a, b)) std::swap(t2[g][1], t2[g][2]);  // must hold b->a
          seen[g] = 1;
          q.push(g);
        }
      }
    }
  }
  Topology topo = Topology::from_triangles(n, t2);  // throws if not closed / manifold
  if (enclosed_volume(topo, y) < 0)
    for (auto& t : t2) std::swap(t[1], t[2]);
  return WallSurface{y, t2, std::vector<std::uint8_t>(t2.size(), 0)};
}

WallSurface build_capillary_surface(const CapillaryProfile& prof, double mesh_size) {
  GmshSession session;
  gmsh::model::add("capillary");
  namespace occ = gmsh::model::occ;
  const auto segs = prof.segments();
  const double L = prof.params().length;
  // profile in the (x, y) plane, y = radius; closed by the axis segments at both ends (caps)
  std::vector<std::pair<int, int>> curves;
  int first = occ::addPoint(0, 0, 0);
  int prev = occ::addPoint(0, segs.front().r0, 0);
  curves.push_back({1, occ::addLine(first, prev)});
  for (const auto& s : segs) {
    const int end = occ::addPoint(s.x1, s.r1, 0);
    if (s.arc) {
      const int c = occ::addPoint(s.cx, s.cr, 0);
      curves.push_back({1, occ::addCircleArc(prev, c, end)});
    } else {
      curves.push_back({1, occ::addLine(prev, end)});
    }
    prev = end;
  }
  const int last = occ::addPoint(L, 0, 0);
  curves.push_back({1, occ::addLine(prev, last)});
  gmsh::vectorpair out;
  occ::revolve(curves, 0, 0, 0, 1, 0, 0, 2 * std::numbers::pi, out);
  occ::removeAllDuplicates();
  occ::synchronize();
  gmsh::option::setNumber("Mesh.MeshSizeMax", mesh_size);
  gmsh::option::setNumber("Mesh.MeshSizeMin", 0.25 * mesh_size);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 12);
  gmsh::model::mesh::generate(2);
  gmsh::model::mesh::removeDuplicateNodes();
  Points x;
  std::vector<Triangle> tris;
  extract_triangles(x, tris);
  WallSurface s = orient_closed_surface(std::move(x), std::move(tris), 1e-6 * L);
  mark_caps(s, 0.0, L, 1e-6 * L);
  return s;
}

namespace {
constexpr double kMaxCoordinate = 1e6;  // um: 1 m; beyond it the wall's geometry is not resolved in double

// The file's extension, lower case ("" if it has none of 3 letters).
std::string extension(const std::string& path) {
  if (path.size() < 4 || path[path.size() - 4] != '.') return "";
  std::string ext = path.substr(path.size() - 4);
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

bool ends_with_stl(const std::string& path) { return extension(path) == ".stl"; }

void check_coordinate(const std::string& path, double v, const std::string& where) {
  if (!std::isfinite(v) || std::abs(v) > kMaxCoordinate)
    throw std::runtime_error(path + ": " + where + ": coordinate " + std::to_string(v) +
                             ": expected a finite number within +-1e6 um");
}
}  // namespace

namespace {
// fgets(buf, 256, fp) over a byte string: at most 255 bytes, through a newline; false at the end
// with nothing read. The line as C code sees it (up to its first NUL byte).
bool next_line(const std::string& bytes, size_t& pos, std::string& line) {
  if (pos >= bytes.size()) return false;
  size_t n = 0;
  while (n < 255 && pos + n < bytes.size()) {
    if (bytes[pos + n++] == '\n') break;
  }
  line.assign(bytes, pos, n);
  pos += n;
  if (const size_t z = line.find('\0'); z != std::string::npos) line.resize(z);
  return true;
}

bool starts_with(const std::string& s, const char* a, const char* b) {
  return s.compare(0, std::strlen(a), a) == 0 || s.compare(0, std::strlen(b), b) == 0;
}
}  // namespace

// Reads the file as gmsh's STL reader does (GModel::readSTL: the first line "solid" or "SOLID"
// makes it ASCII, read by position: a facet line, "outer loop", three lines of a word and three
// numbers, "endloop", "endfacet"; no point read, or another first line, makes it binary: blocks
// of an 80-byte header, a triangle count (byte-swapped when above 1e8) and 50 bytes a triangle),
// so that every point gmsh would take is checked, and every block's triangles must fit in the
// file (gmsh allocates what the count asks for before it reads).
void check_stl_coordinates(const std::string& path) {
  if (!ends_with_stl(path)) return;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the surface file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t pos = 0, points = 0;
  std::string line;
  if (!next_line(bytes, pos, line)) return;  // empty: gmsh reads nothing (and says so)
  if (starts_with(line, "solid", "SOLID")) {
    long lineno = 1;
    auto get = [&] { return next_line(bytes, pos, line) ? (++lineno, true) : false; };
    while (pos < bytes.size()) {
      if (!get()) break;  // facet normal, or endsolid
      if (starts_with(line, "endsolid", "ENDSOLID")) {
        if (!get()) break;
        if (starts_with(line, "solid", "SOLID") && !get()) break;
      }
      if (!get()) break;  // outer loop
      bool short_facet = false;
      for (int i = 0; i < 3; ++i) {
        if (!get()) { short_facet = true; break; }
        char word[256];
        double x = 0, y = 0, z = 0;
        if (std::sscanf(line.c_str(), "%255s %lf %lf %lf", word, &x, &y, &z) != 4) break;
        for (const double v : {x, y, z}) check_coordinate(path + ":" + std::to_string(lineno), v, "vertex");
        ++points;
      }
      if (short_facet || !get() || !get()) break;  // endloop, endfacet
    }
    if (points > 0) return;
  }
  // binary (or an ASCII header with no point gmsh could read: gmsh then reads it as binary)
  pos = 0;
  std::uint64_t triangle = 0;
  while (pos < bytes.size()) {
    const size_t header = std::min<size_t>(80, bytes.size() - pos);
    pos += header;
    if (bytes.size() - pos < 4) break;  // no count: gmsh stops
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + pos, 4);
    pos += 4;
    const bool swap = n > 100000000u;  // gmsh takes such a count for the other byte order
    if (swap) n = __builtin_bswap32(n);
    if (n == 0) continue;
    const std::uint64_t need = 50 * static_cast<std::uint64_t>(n);
    if (need > bytes.size() - pos)
      throw std::runtime_error(path + ": binary STL: the header at offset " + std::to_string(pos - 84) + " gives " +
                               std::to_string(n) + " triangles (" + std::to_string(need) + " bytes), the file holds " +
                               std::to_string(bytes.size() - pos) + " after it");
    for (std::uint32_t t = 0; t < n; ++t, ++triangle)
      for (int k = 3; k < 12; ++k) {  // the vertices (the normal is not used)
        std::uint32_t w = 0;
        std::memcpy(&w, bytes.data() + pos + 50 * static_cast<size_t>(t) + 4 * static_cast<size_t>(k), 4);
        if (swap) w = __builtin_bswap32(w);
        float v = 0;
        std::memcpy(&v, &w, 4);
        check_coordinate(path, v, "binary STL, triangle " + std::to_string(triangle + 1));
      }
    pos += need;
  }
}

namespace {
static_assert(sizeof(Triangle) == 12, "triangles travel from the reading process as 3 ints");

// gmsh reads the file in a child process (call_isolated): its readers crash on some malformed
// files (a segfault in MSH 2.2's partition conversion, found by fuzz_surface_file), and a crash
// must become an error naming the file. The nodes and triangles come back as bytes.
void read_surface_isolated(const std::string& path, Points& x, std::vector<Triangle>& tris) {
  const std::string bytes = call_isolated(path + ": gmsh's reader", [&path] {
    GmshSession session;
    // gmsh's API reports errors by throwing std::string (4.8) as well as std::exception.
    // merge (into the cleared model), not open: gmsh 4.8's open leaves its "busy" lock set when
    // a reader throws, and every later open in the process then reads nothing.
    try {
      gmsh::merge(path);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": gmsh cannot read it: " + e.what());
    } catch (const std::string& e) {
      throw std::runtime_error(path + ": gmsh cannot read it: " + e);
    }
    Points xs;
    std::vector<Triangle> ts;
    try {
      extract_triangles(xs, ts);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": " + e.what());
    } catch (const std::string& e) {
      throw std::runtime_error(path + ": gmsh: " + e);
    }
    const std::uint64_t n = static_cast<std::uint64_t>(xs.cols()), m = ts.size();
    std::string out(16 + 24 * n + 12 * m, '\0');
    std::memcpy(out.data(), &n, 8);
    std::memcpy(out.data() + 8, &m, 8);
    if (n > 0) std::memcpy(out.data() + 16, xs.data(), 24 * n);
    if (m > 0) std::memcpy(out.data() + 16 + 24 * n, ts.data(), 12 * m);
    return out;
  });
  std::uint64_t n = 0, m = 0;
  if (bytes.size() >= 16) {
    std::memcpy(&n, bytes.data(), 8);
    std::memcpy(&m, bytes.data() + 8, 8);
  }
  if (bytes.size() < 16 || n > bytes.size() / 24 || m > bytes.size() / 12 || bytes.size() != 16 + 24 * n + 12 * m)
    throw std::runtime_error(path + ": gmsh's reading process answered " + std::to_string(bytes.size()) +
                             " bytes, not a surface");
  x.resize(3, static_cast<Eigen::Index>(n));
  tris.resize(m);
  if (n > 0) std::memcpy(x.data(), bytes.data() + 16, 24 * n);
  if (m > 0) std::memcpy(tris.data(), bytes.data() + 16 + 24 * n, 12 * m);
  for (const auto& t : tris)
    for (int v : t)
      if (v < 0 || static_cast<std::uint64_t>(v) >= n)
        throw std::runtime_error(path + ": a triangle names node " + std::to_string(v) + " of " + std::to_string(n));
}
}  // namespace

WallSurface load_surface(const std::string& path, bool periodic_x) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": surface file not found");
  // gmsh picks its reader by extension and reads any other file as a .geo script, which can run
  // shell commands (SystemCall): only the two mesh formats are opened.
  if (const std::string ext = extension(path); ext != ".stl" && ext != ".msh")
    throw std::runtime_error(path + ": a surface file must be an STL (.stl) or a gmsh mesh (.msh); got " +
                             (ext.empty() ? std::string("no such extension") : "'" + ext + "'"));
  check_stl_coordinates(path);  // gmsh aborts (an assertion in its R-tree) on a non-finite one
  Points x;
  std::vector<Triangle> tris;
  read_surface_isolated(path, x, tris);
  if (tris.empty()) throw std::runtime_error(path + ": holds no triangles (a closed triangulated surface is expected)");
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    if (!x.col(i).allFinite() || x.col(i).cwiseAbs().maxCoeff() > kMaxCoordinate)
      throw std::runtime_error(path + ": node " + std::to_string(i + 1) + " at (" + std::to_string(x(0, i)) + ", " +
                               std::to_string(x(1, i)) + ", " + std::to_string(x(2, i)) +
                               ") um: expected finite coordinates within +-1e6 um");
  const double scale = (x.rowwise().maxCoeff() - x.rowwise().minCoeff()).norm();
  WallSurface s;
  try {
    s = orient_closed_surface(std::move(x), std::move(tris), 1e-7 * scale);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not a valid closed surface: " + e.what());
  }
  s.cap.assign(s.triangles.size(), 0);
  if (periodic_x) mark_caps(s, s.x.row(0).minCoeff(), s.x.row(0).maxCoeff(), 1e-6 * scale);
  return s;
}

}  // namespace rbc::flow
