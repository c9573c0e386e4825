#pragma once
// Internal unit system shared by both tools.
//
//   length   1 um        = 1e-6 m
//   time     1 us        = 1e-6 s
//   mass     1 pg        = 1e-15 kg
// Derived:
//   velocity 1 um/us     = 1 m/s
//   force    1 pg um/us^2 = 1e-9 N  (nN)
//   energy   1 nN um     = 1e-15 J
//   pressure 1 nN/um^2   = 1e3 Pa   (kPa)
//   density  1 pg/um^3   = 1e3 kg/m^3
//   viscosity 1 kPa us   = 1e-3 Pa s
// With this choice water-like densities (~1.025) and viscosities (~1) are O(1), which keeps
// the SPH sums well conditioned. Config files use researcher units (um, ms, Pa, N/m, kg/m^3,
// Pa s); conversion happens only at the boundary (config load / file output) through these.
namespace rbc::units {

inline constexpr double m = 1e6;          // metres -> um
inline constexpr double s = 1e6;          // seconds -> us
inline constexpr double kg = 1e15;        // kilograms -> pg
inline constexpr double N = kg * m / (s * s);   // newtons -> nN      (1e9)
inline constexpr double J = N * m;              // joules -> nN um    (1e15)
inline constexpr double Pa = N / (m * m);       // pascals -> kPa     (1e-3)
inline constexpr double N_per_m = N / m;        // N/m -> nN/um       (1e3)
inline constexpr double kg_per_m3 = kg / (m * m * m);  // (1e-3)
inline constexpr double Pa_s = Pa * s;          // (1e3)
inline constexpr double ms = 1e-3 * s;          // milliseconds -> us (1e3)
inline constexpr double um = 1.0;
inline constexpr double us = 1.0;

}  // namespace rbc::units
