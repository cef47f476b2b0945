#include "measure/energy.hpp"

#include "physics/ddem.hpp"

namespace ddem {

Energies energies(const System& s) {
  Energies e;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    if (s.fixed[i]) continue;
    const double vx = s.full_vx(i), vy = s.full_vy(i);
    e.kinetic += 0.5 * s.mass[i] * (vx * vx + vy * vy);
    if (s.has_rotation()) {
      const double w = s.full_omega(i);
      e.rotational += 0.5 * w * w / s.inv_inertia[i];
    }
  }
  if (s.has_strain()) {
    const Mat3 c = particle_stiffness(s.compliance);
    for (std::size_t i = 0; i < s.n_particles(); ++i) {
      const double* q = s.strain.data() + 3 * i;
      double w = 0;
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) w += q[r] * c[3 * r + k] * q[k];
      e.particle += 0.5 * s.particle_area(i) * w;
    }
  }
  for (std::size_t b = 0; b < s.n_bonds(); ++b) {
    const BondResponse r = s.evaluate_bond(b);
    e.normal += 0.5 * s.kn * r.h * r.h;
    e.tangential += 0.5 * s.kt * r.ut * r.ut;
  }
  return e;
}

double leapfrog_invariant(const System& s) {
  double f2 = 0;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    f2 += (s.fx(i) * s.fx(i) + s.fy(i) * s.fy(i)) * s.inv_mass[i];
    if (s.has_rotation()) f2 += s.torque[i] * s.torque[i] * s.inv_inertia[i];
  }
  return energies(s).total() - 0.125 * s.dt * s.dt * f2;
}

Momentum momentum(const System& s) {
  Momentum m;
  for (std::size_t i = 0; i < s.n_particles(); ++i) {
    if (s.fixed[i]) continue;
    const double px = s.mass[i] * s.full_vx(i), py = s.mass[i] * s.full_vy(i);
    m.px += px;
    m.py += py;
    m.lz += s.x[i] * py - s.y[i] * px;
    if (s.has_rotation()) m.lz += s.full_omega(i) / s.inv_inertia[i];
  }
  return m;
}

}  // namespace ddem
