#include "solve/critical_dt.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "core/random.hpp"

namespace ddem {
namespace {

// Degrees of freedom: (ux, uy[, theta]) per particle, scaled by M^{-1/2}.
struct Dofs {
  int per_particle;
  std::vector<double> inv_sqrt_mass;  // per dof; 0 for fixed particles
};

Dofs make_dofs(const System& s) {
  Dofs d;
  d.per_particle = s.has_rotation() ? 3 : 2;
  const std::size_t n = s.n_particles();
  d.inv_sqrt_mass.resize(n * static_cast<std::size_t>(d.per_particle));
  for (std::size_t i = 0; i < n; ++i) {
    const double im = std::sqrt(s.inv_mass[i]);
    d.inv_sqrt_mass[i * d.per_particle] = im;
    d.inv_sqrt_mass[i * d.per_particle + 1] = im;
    if (d.per_particle == 3) d.inv_sqrt_mass[i * 3 + 2] = std::sqrt(s.inv_inertia[i]);
  }
  return d;
}

// Linearised bond in the reference configuration.
LinearBond reference_linear_bond(const System& s, std::size_t b) {
  if (s.has_rotation()) return linear_bond(s.rest[b]);
  double nx, ny;
  s.rest_direction(b, nx, ny);
  return linear_bond(TangentialRest{nx, ny, 0.0, 0.0});
}

// Indices of the 6 dofs of bond b; -1 for a dof that does not exist (no rotation).
void bond_dofs(const System& s, std::size_t b, int per, long idx[6]) {
  const long i = s.bi[b], j = s.bj[b];
  idx[0] = i * per;
  idx[1] = i * per + 1;
  idx[2] = per == 3 ? i * per + 2 : -1;
  idx[3] = j * per;
  idx[4] = j * per + 1;
  idx[5] = per == 3 ? j * per + 2 : -1;
}

// w = M^{-1/2} K M^{-1/2} v
void apply(const System& s, const Dofs& d, const std::vector<double>& v, std::vector<double>& w) {
  std::fill(w.begin(), w.end(), 0.0);
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const LinearBond lb = reference_linear_bond(s, b);
    long idx[6];
    bond_dofs(s, b, d.per_particle, idx);
    double q[6];
    double un = 0, ut = 0;
    for (int k = 0; k < 6; ++k) {
      q[k] = idx[k] < 0 ? 0.0 : v[static_cast<std::size_t>(idx[k])] *
                                    d.inv_sqrt_mass[static_cast<std::size_t>(idx[k])];
      un += lb.gn[k] * q[k];
      ut += lb.gt[k] * q[k];
    }
    for (int k = 0; k < 6; ++k) {
      if (idx[k] < 0) continue;
      const auto r = static_cast<std::size_t>(idx[k]);
      w[r] += (s.kn * lb.gn[k] * un + s.kt * lb.gt[k] * ut) * d.inv_sqrt_mass[r];
    }
  }
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += a[k] * b[k];
  return sum;
}

// A portable, seeded start vector in [-1/2, 1/2).
double unit_random(std::uint64_t& state) { return unit_interval(splitmix64(state)) - 0.5; }

}  // namespace

double omega_max_squared_bound(const System& s) {
  const Dofs d = make_dofs(s);
  std::vector<double> row(d.inv_sqrt_mass.size(), 0.0);
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const LinearBond lb = reference_linear_bond(s, b);
    long idx[6];
    bond_dofs(s, b, d.per_particle, idx);
    for (int r = 0; r < 6; ++r) {
      if (idx[r] < 0) continue;
      const auto ir = static_cast<std::size_t>(idx[r]);
      for (int c = 0; c < 6; ++c) {
        if (idx[c] < 0) continue;
        const auto ic = static_cast<std::size_t>(idx[c]);
        const double k = s.kn * lb.gn[r] * lb.gn[c] + s.kt * lb.gt[r] * lb.gt[c];
        row[ir] += std::abs(k) * d.inv_sqrt_mass[ir] * d.inv_sqrt_mass[ic];
      }
    }
  }
  double bound = 0;
  for (double v : row) bound = std::max(bound, v);
  return bound;
}

CriticalStep critical_time_step(const System& s, const CriticalStepOptions& o) {
  CriticalStep out;
  const double bound = omega_max_squared_bound(s);
  out.omega_bound = std::sqrt(bound);
  const Dofs d = make_dofs(s);
  std::vector<double> v(d.inv_sqrt_mass.size()), w(v.size());
  std::uint64_t state = o.seed;
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = d.inv_sqrt_mass[k] > 0 ? unit_random(state) : 0;
  double norm = std::sqrt(dot(v, v));
  double lambda = 0;
  if (norm > 0 && bound > 0) {
    for (double& e : v) e /= norm;
    for (int it = 1; it <= o.max_iterations; ++it) {
      apply(s, d, v, w);
      const double next = dot(v, w);  // Rayleigh quotient, v normalised
      norm = std::sqrt(dot(w, w));
      out.iterations = it;
      if (!(norm > 0)) break;
      for (std::size_t k = 0; k < v.size(); ++k) v[k] = w[k] / norm;
      const bool settled = std::abs(next - lambda) <= o.tolerance * next;
      lambda = next;
      if (settled && it > 10) {
        out.converged = true;
        break;
      }
    }
  }
  if (out.converged && lambda <= bound * (1 + 1e-12)) {
    out.method = "power_iteration";
    out.omega_max = std::sqrt(lambda);
  } else {
    out.method = "gershgorin_bound";
    out.omega_max = out.omega_bound;
  }
  out.dt_cr = out.omega_max > 0 ? 2.0 / (out.omega_max * std::sqrt(1 + o.local_damping))
                                : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace ddem
