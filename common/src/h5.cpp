#include "rbc/h5.hpp"

#include <cerrno>
#include <cstring>

namespace rbc::h5 {

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = -1;
}

void quiet_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

namespace {
// the file a message names: the final name of an io::AtomicFile's temporary
std::string shown(const std::string& file) {
  std::string name = file;
  io::temporary_pid(file, &name);
  return name;
}
}  // namespace

void Location::fail(const std::string& what) const {
  throw io::IoError(file_ + ": " + path_ + ": " + what);
}

void Location::fail_write(const std::string& what) const {
  throw io::WriteError(shown(file_) + ": " + path_ + ": " + what + (errno ? std::string(": ") + std::strerror(errno) : ""));
}

namespace {

template <class T>
hid_t mem_type();
template <>
hid_t mem_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t mem_type<std::int64_t>() { return H5T_NATIVE_INT64; }

template <class T>
void write_dataset(const Location& loc, const std::string& name, const std::vector<T>& data,
                   size_t cols, const std::string& units) {
  hsize_t dims[2] = {cols ? data.size() / cols : data.size(), cols};
  if (cols && data.size() % cols) loc.fail(name + ": data size is not a multiple of " + std::to_string(cols));
  Handle space(H5Screate_simple(cols ? 2 : 1, dims, nullptr), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (dims[0] > 0 && data.size() >= 1024) {
    hsize_t chunk[2] = {std::min<hsize_t>(dims[0], 65536), cols ? cols : 1};
    H5Pset_chunk(dcpl.id(), cols ? 2 : 1, chunk);
    H5Pset_deflate(dcpl.id(), 4);
  }
  Handle ds(H5Dcreate2(loc.id(), name.c_str(), mem_type<T>(), space.id(), H5P_DEFAULT, dcpl.id(), H5P_DEFAULT),
            H5Dclose);
  if (ds.id() < 0) loc.fail_write("cannot create dataset " + name);
  if (!data.empty() && H5Dwrite(ds.id(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    loc.fail_write("cannot write dataset " + name);
  Location dsloc(ds.id(), loc.file(), loc.path() + name);
  dsloc.attr("units", units);
}

template <class T>
std::vector<T> read_dataset(const Location& loc, const std::string& name, std::vector<size_t>* out_dims) {
  if (!loc.has(name)) loc.fail("missing dataset '" + name + "'");
  Handle ds(H5Dopen2(loc.id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.id() < 0) loc.fail("cannot open dataset " + name);
  Handle space(H5Dget_space(ds.id()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 1 || rank > 2) loc.fail("dataset " + name + " has unexpected rank");
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space.id(), dims, nullptr);
  size_t n = dims[0] * (rank == 2 ? dims[1] : 1);
  std::vector<T> v(n);
  if (n && H5Dread(ds.id(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    loc.fail("cannot read dataset " + name);
  if (out_dims) {
    out_dims->assign(dims, dims + rank);
  }
  return v;
}

template <class T>
void write_attr(const Location& loc, const std::string& name, T value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  if (H5Aexists(loc.id(), name.c_str()) > 0) H5Adelete(loc.id(), name.c_str());
  Handle a(H5Acreate2(loc.id(), name.c_str(), mem_type<T>(), space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a.id() < 0 || H5Awrite(a.id(), mem_type<T>(), &value) < 0) loc.fail_write("cannot write attribute " + name);
}

template <class T>
T read_attr(const Location& loc, const std::string& name) {
  if (H5Aexists(loc.id(), name.c_str()) <= 0) loc.fail("missing attribute '" + name + "'");
  Handle a(H5Aopen(loc.id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  T v{};
  if (a.id() < 0 || H5Aread(a.id(), mem_type<T>(), &v) < 0) loc.fail("cannot read attribute " + name);
  return v;
}

}  // namespace

void Location::write(const std::string& name, const std::vector<double>& d, size_t cols, const std::string& u) const {
  write_dataset(*this, name, d, cols, u);
}
void Location::write(const std::string& name, const std::vector<std::int64_t>& d, size_t cols,
                     const std::string& u) const {
  write_dataset(*this, name, d, cols, u);
}
std::vector<double> Location::read_double(const std::string& name, std::vector<size_t>* dims) const {
  return read_dataset<double>(*this, name, dims);
}
std::vector<std::int64_t> Location::read_int(const std::string& name, std::vector<size_t>* dims) const {
  return read_dataset<std::int64_t>(*this, name, dims);
}
void Location::attr(const std::string& name, double v) const { write_attr(*this, name, v); }
void Location::attr(const std::string& name, std::int64_t v) const { write_attr(*this, name, v); }
double Location::attr_double(const std::string& name) const { return read_attr<double>(*this, name); }
std::int64_t Location::attr_int(const std::string& name) const { return read_attr<std::int64_t>(*this, name); }

void Location::attr(const std::string& name, const std::string& value) const {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.id(), value.empty() ? 1 : value.size());
  H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  if (H5Aexists(id_, name.c_str()) > 0) H5Adelete(id_, name.c_str());
  Handle a(H5Acreate2(id_, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char nul = '\0';
  if (a.id() < 0 || H5Awrite(a.id(), type.id(), value.empty() ? &nul : value.data()) < 0)
    fail_write("cannot write attribute " + name);
}

std::string Location::attr_string(const std::string& name) const {
  if (H5Aexists(id_, name.c_str()) <= 0) fail("missing attribute '" + name + "'");
  Handle a(H5Aopen(id_, name.c_str(), H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(a.id()), H5Tclose);
  if (H5Tget_class(type.id()) != H5T_STRING) fail("attribute " + name + " is not a string");
  if (H5Tis_variable_str(type.id()) > 0) fail("attribute " + name + " is a variable-length string");
  const size_t n = H5Tget_size(type.id());
  std::string s(n, '\0');
  if (H5Aread(a.id(), type.id(), s.data()) < 0) fail("cannot read attribute " + name);
  s.resize(s.find('\0') == std::string::npos ? n : s.find('\0'));
  return s;
}

bool Location::has(const std::string& name) const { return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0; }
bool Location::has_attr(const std::string& name) const { return H5Aexists(id_, name.c_str()) > 0; }

File File::create(const std::string& path) {
  quiet_errors();
  Handle h(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (h.id() < 0) throw io::WriteError(shown(path) + ": cannot create HDF5 file: " + std::strerror(errno));
  return File(std::move(h), path);
}

File File::open_read(const std::string& path) {
  quiet_errors();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw io::IoError(path + ": not an HDF5 file (or missing)");
  Handle h(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (h.id() < 0) throw io::IoError(path + ": cannot open HDF5 file");
  return File(std::move(h), path);
}

Group File::create_group(const std::string& name) const {
  Handle g(H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (g.id() < 0) fail_write("cannot create group " + name);
  return Group(std::move(g), file_, "/" + name + "/");
}

Group File::group(const std::string& name) const {
  if (!has(name)) fail("missing group '" + name + "'");
  Handle g(H5Gopen2(id_, name.c_str(), H5P_DEFAULT), H5Gclose);
  if (g.id() < 0) fail("cannot open group " + name);
  return Group(std::move(g), file_, "/" + name + "/");
}

void File::flush() const {
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0)
    throw io::WriteError(shown(file_) + ": cannot write HDF5 data: " + std::strerror(errno));
}

void File::close() {
  if (h_.id() < 0) return;
  errno = 0;
  const herr_t fl = H5Fflush(h_.id(), H5F_SCOPE_GLOBAL);
  const int e = errno;
  const hid_t id = h_.release();
  id_ = -1;
  // H5F_CLOSE_SEMI would refuse with open objects; the default (weak) closes when the last
  // object does, so a failure here is the write of the cached data
  const herr_t cl = H5Fclose(id);
  if (fl < 0 || cl < 0)
    throw io::WriteError(shown(file_) + ": cannot write HDF5 file: " + std::strerror(e ? e : (errno ? errno : EIO)));
}

}  // namespace rbc::h5
