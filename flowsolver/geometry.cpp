#include "geometry.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rbc::flow {
namespace {
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
// Axial length of a transition of radial depth `depth` made of two tangent arcs of radius R.
double transition_length(double depth, double R) {
  if (depth <= 0) return 0;
  const double c = 1.0 - depth / (2.0 * R);
  return 2.0 * R * std::sqrt(std::max(0.0, 1.0 - c * c));
}
}  // namespace

CapillaryProfile::CapillaryProfile(const CapillaryParams& p) : p_(p) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  need(p.length > 0, "capillary.length must be positive, got " + num(p.length));
  need(p.d_in > 0, "capillary.inlet_diameter must be positive, got " + num(p.d_in));
  need(p.d_out > 0, "capillary.outlet_diameter must be positive, got " + num(p.d_out));
  need(p.d_c > 0, "capillary.constriction_diameter must be positive, got " + num(p.d_c));
  need(p.corner_radius > 0, "capillary.corner_radius must be positive, got " + num(p.corner_radius));
  need(p.narrow_length >= 0, "capillary.narrow_length must be >= 0, got " + num(p.narrow_length));
  need(p.d_c <= p.d_in && p.d_c <= p.d_out,
       "capillary.constriction_diameter (" + num(p.d_c) + ") must not exceed the inlet (" + num(p.d_in) +
           ") and outlet (" + num(p.d_out) + ") diameters");
  const double dmax = std::max(p.d_in, p.d_out);
  need(p.corner_radius >= (dmax - p.d_c) / 4.0,
       "capillary.corner_radius " + num(p.corner_radius) + " um is too small for the constriction depth: two tangent arcs need R >= (d - d_c)/4 = " +
           num((dmax - p.d_c) / 4.0) + " um");
  t_in_ = transition_length(0.5 * (p.d_in - p.d_c), p.corner_radius);
  t_out_ = transition_length(0.5 * (p.d_out - p.d_c), p.corner_radius);
  const double start = narrow_start() - t_in_, end = narrow_end() + t_out_;
  need(start >= -1e-12 && end <= p.length + 1e-12,
       "the constriction with its transitions spans x = " + num(start) + " .. " + num(end) +
           " um, outside the capillary 0 .. " + num(p.length) + " um (check constriction_x, narrow_length, corner_radius)");
}

double CapillaryProfile::max_radius() const { return 0.5 * std::max(p_.d_in, p_.d_out); }

double CapillaryProfile::radius(double x) const {
  const double R = p_.corner_radius, rc = 0.5 * p_.d_c;
  const double a = narrow_start(), b = narrow_end();
  auto side = [&](double s, double rw, double T) {
    // s: distance from the narrow section outward along the transition (0 at the narrow end)
    if (s >= T) return rw;
    const double half = 0.5 * T;
    if (s <= half) return rc + R - std::sqrt(std::max(0.0, R * R - s * s));  // convex arc near the throat
    const double u = T - s;
    return rw - R + std::sqrt(std::max(0.0, R * R - u * u));  // concave arc near the straight wall
  };
  if (x < a) return side(a - x, 0.5 * p_.d_in, t_in_);
  if (x > b) return side(x - b, 0.5 * p_.d_out, t_out_);
  return rc;
}

std::vector<CapillaryProfile::Segment> CapillaryProfile::segments() const {
  std::vector<Segment> s;
  const double R = p_.corner_radius, rc = 0.5 * p_.d_c, ri = 0.5 * p_.d_in, ro = 0.5 * p_.d_out;
  const double a = narrow_start(), b = narrow_end();
  double x = 0, r = ri;
  auto line_to = [&](double x1, double r1) {
    if (x1 - x > 1e-9 || std::abs(r1 - r) > 1e-9) s.push_back({x, r, x1, r1, false, 0, 0});
    x = x1;
    r = r1;
  };
  auto arc_to = [&](double x1, double r1, double cx, double cr) {
    if (x1 - x > 1e-9) s.push_back({x, r, x1, r1, true, cx, cr});
    x = x1;
    r = r1;
  };
  if (t_in_ > 0) {
    const double x0 = a - t_in_, h = 0.5 * t_in_;
    line_to(x0, ri);
    arc_to(x0 + h, radius(x0 + h), x0, ri - R);
    arc_to(a, rc, a, rc + R);
  }
  line_to(b, rc);
  if (t_out_ > 0) {
    const double h = 0.5 * t_out_;
    arc_to(b + h, radius(b + h), b, rc + R);
    arc_to(b + t_out_, ro, b + t_out_, ro - R);
  }
  line_to(p_.length, ro);
  return s;
}

}  // namespace rbc::flow
