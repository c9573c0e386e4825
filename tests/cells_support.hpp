#pragma once
// Helpers shared by the tests that put red blood cells into flowsolver (test_cells, test_shear).
#include <unistd.h>

#include <filesystem>
#include <string>

#include "rbc/membrane_file.hpp"
#include "rest_shape.hpp"

namespace rbc::test {

// A fresh, empty directory <tmp>/<prefix><name>_<pid>.
inline std::string fresh_dir(const std::string& prefix, const std::string& name) {
  namespace fs = std::filesystem;
  const auto d = fs::temp_directory_path() / (prefix + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// The quick preset's membrane: a 600-node rest shape made as `make s0-quick` makes it,
// written once per test process.
inline const std::string& quick_membrane_file() {
  static const std::string path = [] {
    const std::string p = fresh_dir("rbc_membrane_", "quick") + "/rbc600.h5";
    write_membrane_file(p, shapegen::default_rest_shape(600));
    return p;
  }();
  return path;
}

}  // namespace rbc::test
