#pragma once
// The cohesive linear elastic bond (design.md §2; the seed's Eq. 3): the one place that states
// the bond's kinematics, forces, moments, energy and linearisation. Change the bond model here.
//
// Kinematics of bond i -> j with current branch vector d (length L, n = d / L, t = (-n_y, n_x)):
//   normal overlap      h   = r0 - L                       (h < 0 is tension; r0 stored at bonding)
//   tangential slip     u_t = a_i (e_i x n) + a_j (e_j x n)
// where e_i = R(theta_i) n0 is the bond's rest direction n0 carried along by the rotation of disc
// i, "x" is the 2D cross product, and a_i = (r0 + r_i - r_j)/2, a_j = (r0 - r_i + r_j)/2 are the
// contact-point arms (a_i + a_j = r0: the contact point sits mid-overlap).
//
// Why this total form: u_t is a function of the current configuration only, so
//  * it is exactly objective: a rigid rotation of positions and discs leaves h and u_t unchanged;
//  * the forces derive from the potential U = kn h^2 / 2 + kt u_t^2 / 2 (per unit thickness),
//    so an undamped run conserves energy with no secular drift and conserves angular momentum;
//  * to first order it is the design's incremental law du_t = (v_j - v_i).t dt - (a_i w_i +
//    a_j w_j) dt with the contact-point arms (with arms r_i, r_j an overlapped bond would not be
//    objective), and an initial displacement field is already "stored" in u_t.
//
// Forces and moments (-dU/dx, -dU/dtheta), F_n = kn h, F_t = kt u_t, c_i = e_i . n:
//   f_i = -F_n n + F_t (a_i c_i + a_j c_j) / L t,   f_j = -f_i,
//   M_i = F_t a_i c_i,   M_j = F_t a_j c_j.
// At the rest state (c = 1, L = r0) this is the design's f_i = -F_n n + F_t t, M = F_t a.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "physics/ddem.hpp"

namespace ddem {

/// cos and sin of a disc rotation theta (rad), for the finite law's e = R(theta) n0: the one place
/// that computes them (stepper, static solution, initial state), so the state (theta, cos, sin)
/// is a function of theta alone and a restarted run matches an uninterrupted one.
/// Why not std::cos and std::sin: two library calls per particle per step were the rotation
/// kernel's largest cost, and they do not vectorise. Here: Cody–Waite reduction by pi/2 (three
/// parts, exact products for |theta| < 1e5) and fdlibm's minimax kernels on [-pi/4, pi/4]
/// (error below one ulp), the quadrant applied with integer masks; branch free, so a loop over
/// particles vectorises. Beyond |theta| = 1e5 rad (never reached by an elastic run) the library
/// functions are used (rotation_cos_sin_any).
inline void rotation_cos_sin(double theta, double& c, double& s) {
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2_1 = 1.57079632673412561417e+00;  // first 33 bits of pi/2
  constexpr double kPio2_2 = 6.07710050630396597660e-11;  // next 33 bits
  constexpr double kPio2_3 = 2.02226624871116645580e-21;  // the rest
  constexpr double kShift = 6755399441055744.0;           // 1.5 2^52: rounds to an integer
  const double t = theta * kTwoOverPi + kShift;
  const double k = t - kShift;
  std::uint64_t q;
  std::memcpy(&q, &t, sizeof q);  // low bits: k mod 4
  const double r = ((theta - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
  const double z = r * r;
  const double ps = 8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 +
                              z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)));
  const double sin_r = r + z * r * (-1.66666666666666324348e-01 + z * ps);
  const double pc =
      z * (4.16666666666666019037e-02 +
           z * (-1.38888888888741095749e-03 +
                z * (2.48015872894767294178e-05 +
                     z * (-2.75573143513906633035e-07 +
                          z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double cos_r = w + (((1.0 - w) - hz) + z * pc);
  std::uint64_t sb, cb;
  std::memcpy(&sb, &sin_r, sizeof sb);
  std::memcpy(&cb, &cos_r, sizeof cb);
  const std::uint64_t swap = 0 - (q & 1);  // odd quadrant: sin and cos exchange
  std::uint64_t sv = (sb & ~swap) | (cb & swap), cv = (cb & ~swap) | (sb & swap);
  sv ^= (q & 2) << 62;        // quadrants 2, 3: sin < 0
  cv ^= ((q + 1) & 2) << 62;  // quadrants 1, 2: cos < 0
  std::memcpy(&s, &sv, sizeof s);
  std::memcpy(&c, &cv, sizeof c);
}
/// Largest |theta| rotation_cos_sin reduces exactly.
constexpr double kRotationCosSinRange = 1e5;
/// rotation_cos_sin for any theta (the library functions beyond kRotationCosSinRange).
inline void rotation_cos_sin_any(double theta, double& c, double& s) {
  if (std::abs(theta) <= kRotationCosSinRange) return rotation_cos_sin(theta, c, s);
  c = std::cos(theta);
  s = std::sin(theta);
}

/// Contact-point arms of a bond: a_i + a_j = r0.
inline double contact_arm_i(double ri, double rj, double r0) { return 0.5 * (r0 + ri - rj); }
inline double contact_arm_j(double ri, double rj, double r0) { return 0.5 * (r0 - ri + rj); }

/// Per-bond constants of the tangential law.
struct TangentialRest {
  double n0x, n0y;  ///< rest unit direction i -> j
  double ai, aj;    ///< contact-point arms
};

/// Result of one bond evaluation: force on i (force on j is its negative) and moments.
struct BondResponse {
  double fx = 0, fy = 0;  ///< force on i (N)
  double mi = 0, mj = 0;  ///< moments on i and j (N m), zero without tangential stiffness
  double h = 0, ut = 0;   ///< normal overlap and tangential slip (m), DDEM: h_eff, ut_eff
  double nx = 0, ny = 0;  ///< current unit direction i -> j
  /// DDEM only: the bond's stress dyad per unit arm, Voigt sym(n (x) c) with c = -F_n n + F_t t
  /// the contact force on i. The particle stress sums add r times it at both ends
  /// (physics/ddem.hpp). c is the force without the parts that come from the direction
  /// dependence of the strain terms and of the finite tangential law, so the sums are exactly
  /// -dU/d eps (work conjugate to the strains) in every configuration.
  double dyad[3] = {0, 0, 0};
};

/// Sets b.dyad from b.nx, b.ny and the contact force (-F_n n + F_t t), F_n = kn h, F_t = kt u_t.
inline void set_stress_dyad(BondResponse& b, double fn, double ft) {
  const double cx = -fn * b.nx - ft * b.ny, cy = -fn * b.ny + ft * b.nx;
  b.dyad[0] = b.nx * cx;
  b.dyad[1] = b.ny * cy;
  b.dyad[2] = 0.5 * (b.nx * cy + b.ny * cx);
}

/// DDEM particle strains at the two ends of a bond (physics/ddem.hpp), as the bond law takes
/// them: every strain term of h_eff and ut_eff, and of their derivatives by the bond direction,
/// is linear in r_i e_i and r_j e_j alike (r_i n.e_i.n + r_j n.e_j.n = n.S.n), so the law needs
/// only their sum S = r_i e_i + r_j e_j (Voigt), not the two strains and radii. Held by value
/// (not pointers into the strain array), so that a loop over bonds vectorises.
struct EndStrains {
  double s[3] = {0, 0, 0};  ///< S = r_i e_i + r_j e_j
  /// The ends i, j of a bond, from every particle's Voigt strain (3 per particle) and radius.
  static EndStrains of(const double* strain, const double* radius, std::size_t i, std::size_t j) {
    const double ri = radius[i], rj = radius[j];
    return EndStrains{{ri * strain[3 * i] + rj * strain[3 * j],
                       ri * strain[3 * i + 1] + rj * strain[3 * j + 1],
                       ri * strain[3 * i + 2] + rj * strain[3 * j + 2]}};
  }
  /// The same from every particle's strain times its radius, r e (3 per particle).
  static EndStrains of_scaled(const double* scaled, std::size_t i, std::size_t j) {
    return EndStrains{{scaled[3 * i] + scaled[3 * j], scaled[3 * i + 1] + scaled[3 * j + 1],
                       scaled[3 * i + 2] + scaled[3 * j + 2]}};
  }
};

/// A bond's current geometry from its branch vector (dx, dy): length, its inverse and the unit
/// direction i -> j, as every finite law takes them (the stepper computes them in a pass of
/// their own: solve/stepper.cpp bond_loop).
struct BondGeometry {
  double len, inv_len, nx, ny;
};
inline BondGeometry bond_geometry(double dx, double dy) {
  const double len = std::sqrt(dx * dx + dy * dy);
  const double inv_len = 1.0 / len;
  return BondGeometry{len, inv_len, dx * inv_len, dy * inv_len};
}

/// Normal-only bond (kt = 0: no tangential force, no moments, no rotation state), from its
/// geometry g; kn: stiffness times thickness. kStrain: DDEM, the particle strains move the
/// contact (h_eff of physics/ddem.hpp). bond_normal: from the branch vector dx, dy.
template <bool kStrain = false>
inline BondResponse bond_normal_at(const BondGeometry& g, double r0, double kn,
                                   EndStrains st = {}) {
  const double len = g.len, inv_len = g.inv_len, nx = g.nx, ny = g.ny;
  BondResponse b;
  b.nx = nx;
  b.ny = ny;
  b.h = r0 - len;
  if constexpr (kStrain) b.h += strain_nn(nx, ny, st.s);
  const double fn = kn * b.h;
  b.fx = -fn * nx;
  b.fy = -fn * ny;
  if constexpr (kStrain) {
    // h_eff depends on the bond's direction through n.eps.n (d/dtheta = 2 t.eps.n): the force
    // that is the gradient of kn h_eff^2 / 2 has a tangential part. Without it the DDEM force
    // is not conservative (a circulatory term of relative size r eps / L), and a kt = 0 network
    // of soft particles flutters: its energy grows at any time step.
    const double ftt = 2 * fn * strain_tn(nx, ny, st.s) * inv_len;
    b.fx -= ftt * ny;  // t = (-ny, nx)
    b.fy += ftt * nx;
    set_stress_dyad(b, fn, 0.0);
  }
  return b;
}
template <bool kStrain = false>
inline BondResponse bond_normal(double dx, double dy, double r0, double kn,
                                EndStrains st = {}) {
  return bond_normal_at<kStrain>(bond_geometry(dx, dy), r0, kn, st);
}

/// Bond with tangential stiffness, from its geometry g. (ci, si) and (cj, sj) are cos/sin of
/// the disc rotations. kStrain: DDEM (h_eff, ut_eff of physics/ddem.hpp). bond_tangential:
/// from the branch vector dx, dy.
template <bool kStrain = false>
inline BondResponse bond_tangential_at(const BondGeometry& g, double r0, double kn, double kt,
                                       const TangentialRest& rest, double ci, double si, double cj,
                                       double sj, EndStrains st = {}) {
  const double len = g.len, inv_len = g.inv_len, nx = g.nx, ny = g.ny;
  BondResponse b;
  b.nx = nx;
  b.ny = ny;
  // e = R(theta) n0
  const double eix = ci * rest.n0x - si * rest.n0y, eiy = si * rest.n0x + ci * rest.n0y;
  const double ejx = cj * rest.n0x - sj * rest.n0y, ejy = sj * rest.n0x + cj * rest.n0y;
  const double cos_i = eix * nx + eiy * ny, cos_j = ejx * nx + ejy * ny;
  const double sin_i = eix * ny - eiy * nx, sin_j = ejx * ny - ejy * nx;  // e x n
  b.h = r0 - len;
  b.ut = rest.ai * sin_i + rest.aj * sin_j;
  if constexpr (kStrain) {
    b.h += strain_nn(nx, ny, st.s);
    b.ut -= strain_tn(nx, ny, st.s);
  }
  const double fn = kn * b.h;
  const double ft = kt * b.ut;
  const double arm_i = rest.ai * cos_i, arm_j = rest.aj * cos_j;
  double ftt = ft * (arm_i + arm_j) * inv_len;
  if constexpr (kStrain) {
    // The strain terms' dependence on the bond direction (as in bond_normal): d(n.eps.n)/dtheta
    // = 2 t.eps.n and d(t.eps.n)/dtheta = t.eps.t - n.eps.n, so that the force is the gradient
    // of the bond energy (conservative).
    auto tt_minus_nn = [&](const double* e) {
      return e[0] * (ny * ny - nx * nx) + e[1] * (nx * nx - ny * ny) - 2 * e[2] * nx * ny;
    };
    ftt += (2 * fn * strain_tn(nx, ny, st.s) - ft * tt_minus_nn(st.s)) * inv_len;
  }
  // t = (-ny, nx)
  b.fx = -fn * nx - ftt * ny;
  b.fy = -fn * ny + ftt * nx;
  b.mi = ft * arm_i;
  b.mj = ft * arm_j;
  if constexpr (kStrain) set_stress_dyad(b, fn, ft);
  return b;
}
template <bool kStrain = false>
inline BondResponse bond_tangential(double dx, double dy, double r0, double kn, double kt,
                                    const TangentialRest& rest, double ci, double si, double cj,
                                    double sj, EndStrains st = {}) {
  return bond_tangential_at<kStrain>(bond_geometry(dx, dy), r0, kn, kt, rest, ci, si, cj, sj, st);
}

/// Small-strain (geometrically linear) bond: the kinematics linearised about the rest state,
///   h = -du.n0,  u_t = du.t0 - a_i theta_i - a_j theta_j   (du: displacement of the image of j
/// minus that of i), plus the DDEM strain terms with n0; forces f_i = -F_n n0 + F_t t0,
/// M = F_t a. Exactly linear, so the leapfrog conserves its discrete energy exactly; not
/// objective under finite rotations (use the finite law for those).
template <bool kTangential, bool kStrain = false>
inline BondResponse bond_small_strain(double dux, double duy, double kn, double kt,
                                      const TangentialRest& rest, double thi, double thj,
                                      EndStrains st = {}) {
  BondResponse b;
  const double nx = rest.n0x, ny = rest.n0y;
  b.nx = nx;
  b.ny = ny;
  b.h = -(dux * nx + duy * ny);
  if constexpr (kStrain) b.h += strain_nn(nx, ny, st.s);
  const double fn = kn * b.h;
  b.fx = -fn * nx;
  b.fy = -fn * ny;
  if constexpr (kTangential) {
    b.ut = -dux * ny + duy * nx - rest.ai * thi - rest.aj * thj;  // t0 = (-ny, nx)
    if constexpr (kStrain)
      b.ut -= strain_tn(nx, ny, st.s);
    const double ft = kt * b.ut;
    b.fx -= ft * ny;
    b.fy += ft * nx;
    b.mi = ft * rest.ai;
    b.mj = ft * rest.aj;
    if constexpr (kStrain) set_stress_dyad(b, fn, ft);
  } else if constexpr (kStrain) {
    set_stress_dyad(b, fn, 0.0);
  }
  return b;
}

/// Strain energy of a bond (J per unit thickness times the thickness folded into kn, kt).
inline double bond_energy(const BondResponse& b, double kn, double kt) {
  return 0.5 * (kn * b.h * b.h + kt * b.ut * b.ut);
}

/// Linearisation about the rest state: with q = (u_i, v_i, theta_i, u_j, v_j, theta_j),
///   du_n = g_n . q (stretch),  du_t = g_t . q (slip),  U = (kn du_n^2 + kt du_t^2) / 2,
/// so the bond stiffness is K_b = kn g_n g_n^T + kt g_t g_t^T.
struct LinearBond {
  double gn[6];
  double gt[6];
};
inline LinearBond linear_bond(const TangentialRest& rest) {
  const double nx = rest.n0x, ny = rest.n0y, tx = -ny, ty = nx;
  return LinearBond{{-nx, -ny, 0.0, nx, ny, 0.0}, {-tx, -ty, -rest.ai, tx, ty, -rest.aj}};
}

}  // namespace ddem
