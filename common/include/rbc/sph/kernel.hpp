#pragma once
// SPH smoothing kernels in 3D, support radius 2h. `grad_factor(r)` returns W'(r)/r so that
// grad_i W_ij = r_ij * grad_factor(|r_ij|) with r_ij = r_i - r_j.
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rbc::sph {

enum class KernelType { wendland_c2, cubic_spline };

inline KernelType parse_kernel(const std::string& s) {
  if (s == "wendland_c2") return KernelType::wendland_c2;
  if (s == "cubic_spline") return KernelType::cubic_spline;
  throw std::invalid_argument("unknown kernel '" + s + "'; valid: wendland_c2, cubic_spline");
}

class Kernel {
 public:
  Kernel(KernelType type, double h) : type_(type), h_(h) {
    if (!(h > 0)) throw std::invalid_argument("kernel: h must be positive");
    const double h3 = h * h * h;
    norm_ = type == KernelType::wendland_c2 ? 21.0 / (16.0 * std::numbers::pi * h3)
                                            : 1.0 / (std::numbers::pi * h3);
  }
  KernelType type() const { return type_; }
  double h() const { return h_; }
  double support() const { return 2.0 * h_; }

  double W(double r) const {
    const double q = r / h_;
    if (q >= 2.0) return 0.0;
    if (type_ == KernelType::wendland_c2) {
      const double t = 1.0 - 0.5 * q;
      const double t2 = t * t;
      return norm_ * t2 * t2 * (2.0 * q + 1.0);
    }
    if (q < 1.0) return norm_ * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    const double t = 2.0 - q;
    return norm_ * 0.25 * t * t * t;
  }

  // W'(r) / r (negative inside the support, 0 outside). Finite at r -> 0.
  double grad_factor(double r) const {
    const double q = r / h_;
    if (q >= 2.0) return 0.0;
    if (type_ == KernelType::wendland_c2) {
      // d/dr [(1-q/2)^4 (2q+1)] = -5 q (1-q/2)^3 / h
      const double t = 1.0 - 0.5 * q;
      return -5.0 * norm_ * t * t * t / (h_ * h_);
    }
    if (q < 1.0) return norm_ * (-3.0 + 2.25 * q) / (h_ * h_);
    const double t = 2.0 - q;
    return -0.75 * norm_ * t * t / (q * h_ * h_);
  }

 private:
  KernelType type_;
  double h_;
  double norm_;
};

}  // namespace rbc::sph
