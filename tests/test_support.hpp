#pragma once
// Helpers shared by the tests: meshes, random perturbations, finite differences.
#include <functional>
#include <memory>
#include <random>

#include "rbc/membrane.hpp"

namespace rbc::test {

inline SurfaceMesh sphere(int n = 954, double r = 3.1) { return make_sphere_mesh(n, r); }

inline Points perturbed(const Points& x, double amplitude, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  Points y = x;
  for (int i = 0; i < y.cols(); ++i)
    for (int c = 0; c < 3; ++c) y(c, i) += u(gen);
  return y;
}

// Central finite-difference force -dE/dx.
inline Points fd_forces(const std::function<double(const Points&)>& E, const Points& x, double h) {
  Points f(3, x.cols());
  Points y = x;
  for (int i = 0; i < x.cols(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double x0 = y(c, i);
      y(c, i) = x0 + h;
      const double ep = E(y);
      y(c, i) = x0 - h;
      const double em = E(y);
      y(c, i) = x0;
      f(c, i) = -(ep - em) / (2 * h);
    }
  }
  return f;
}

// max over nodes |F - F_FD| / max over nodes |F|
inline double relative_force_error(const Points& f, const Points& ffd) {
  return (f - ffd).colwise().norm().maxCoeff() / f.colwise().norm().maxCoeff();
}

}  // namespace rbc::test
