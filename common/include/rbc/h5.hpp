#pragma once
// Thin RAII layer over the HDF5 C API: files, groups, 1-D/2-D datasets of double and int64
// with a `units` attribute, and scalar/string attributes. Errors throw rbc::io::IoError naming
// the file and the object.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "rbc/io.hpp"

namespace rbc::h5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t id() const { return id_; }
  void reset();
  hid_t release() {  // gives up ownership (the caller closes)
    const hid_t i = id_;
    id_ = -1;
    return i;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// A location (file or group) to read from or write to.
class Location {
 public:
  Location(hid_t id, std::string file, std::string path) : id_(id), file_(std::move(file)), path_(std::move(path)) {}
  hid_t id() const { return id_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

  // Writers. rows x cols, row-major; cols == 0 means a 1-D dataset.
  void write(const std::string& name, const std::vector<double>& data, size_t cols,
             const std::string& units) const;
  void write(const std::string& name, const std::vector<std::int64_t>& data, size_t cols,
             const std::string& units) const;
  void attr(const std::string& name, const std::string& value) const;
  void attr(const std::string& name, double value) const;
  void attr(const std::string& name, std::int64_t value) const;

  // Readers: shape checked by the caller through `dims`.
  std::vector<double> read_double(const std::string& name, std::vector<size_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_int(const std::string& name, std::vector<size_t>* dims = nullptr) const;
  std::string attr_string(const std::string& name) const;
  double attr_double(const std::string& name) const;
  std::int64_t attr_int(const std::string& name) const;
  bool has(const std::string& name) const;
  bool has_attr(const std::string& name) const;

  [[noreturn]] void fail(const std::string& what) const;        // IoError
  [[noreturn]] void fail_write(const std::string& what) const;  // WriteError, with errno

 protected:
  hid_t id_;
  std::string file_, path_;
};

class Group : public Location {
 public:
  Group(Handle h, std::string file, std::string path)
      : Location(h.id(), std::move(file), std::move(path)), h_(std::move(h)) {}

 private:
  Handle h_;
};

class File : public Location {
 public:
  static File create(const std::string& path);     // truncates
  static File open_read(const std::string& path);  // throws if missing / not HDF5
  Group create_group(const std::string& name) const;
  Group group(const std::string& name) const;
  void flush() const;
  // Flushes and closes, checking both (a full disk shows here, when HDF5 writes its cached
  // data and metadata): call before committing a written file. Throws IoError.
  void close();

 private:
  File(Handle h, std::string path) : Location(h.id(), path, "/"), h_(std::move(h)) {}
  Handle h_;
};

// Silences the HDF5 library's own error stack printing (errors are reported by us).
void quiet_errors();

}  // namespace rbc::h5
