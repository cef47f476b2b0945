#include "solve/system.hpp"

#include <algorithm>
#include <cmath>

namespace ddem {

System::System(const Sample& sample, const Material& material)
    : box(sample.box), x0(sample.x), y0(sample.y), r(sample.r) {
  const std::size_t n = r.size();
  kn = material.kn * material.thickness;
  kt = material.kt * material.thickness;
  kinematics = material.kinematics;
  mass.resize(n);
  inv_mass.resize(n);
  fixed.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    mass[i] = material.mass(r[i]);
    inv_mass[i] = 1.0 / mass[i];
  }
  x = x0;
  y = y0;
  vx.assign(n, 0.0);
  vy.assign(n, 0.0);
  f.assign(2 * n, 0.0);

  const std::size_t nb = sample.bonds.size();
  bi.resize(nb);
  bj.resize(nb);
  img_x.resize(nb);
  img_y.resize(nb);
  r0.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const Bond& bond = sample.bonds[b];
    bi[b] = bond.i;
    bj[b] = bond.j;
    img_x[b] = bond.img_x;
    img_y[b] = bond.img_y;
    r0[b] = bond.r0;
  }
  set_cell(CellGradient{});

  if (kt > 0 || small_strain()) {
    rest.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      double nx, ny;
      rest_direction(b, nx, ny);
      const double ri = r[static_cast<std::size_t>(bi[b])], rj = r[static_cast<std::size_t>(bj[b])];
      rest[b] = TangentialRest{nx, ny, contact_arm_i(ri, rj, r0[b]), contact_arm_j(ri, rj, r0[b])};
    }
  }
  if (kt > 0) {
    theta.assign(n, 0.0);
    omega.assign(n, 0.0);
    torque.assign(n, 0.0);
    cos_theta.assign(n, 1.0);
    sin_theta.assign(n, 0.0);
    inv_inertia.resize(n);
    for (std::size_t i = 0; i < n; ++i) inv_inertia[i] = 1.0 / material.inertia(r[i]);
  }
  hold(sample.fixed);

  thickness = material.thickness;
  if (material.model == Model::ddem) {
    strain.assign(3 * n, 0.0);
    tau.assign(3 * n, 0.0);
    strain_scheme = material.strain_scheme;
    compliance = particle_compliance(material.ep, material.nu_p, material.plane);
    if (material.particle_area == ParticleArea::porosity_scaled)
      area_factor = 1.0 / (1.0 - compute_stats(sample).porosity);
    const std::vector<Mat3> self = self_stiffness();
    lagged_rho = 0;
    for (std::size_t i = 0; i < n; ++i)
      lagged_rho = std::max(lagged_rho, lagged_spectral_radius(compliance, self[i]));
    relaxation = material.relaxation ? *material.relaxation : safe_relaxation(lagged_rho);
    strain_updates.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      strain_updates[i] = strain_update(material.strain_scheme, compliance, self[i],
                                        particle_area(i), relaxation);
    strain_carry = strain_update_carry(material.strain_scheme, relaxation);
  }
}

void System::hold(const std::vector<std::int32_t>& particles) {
  for (const auto f : particles) {
    const auto i = static_cast<std::size_t>(f);
    fixed[i] = 1;
    inv_mass[i] = 0.0;
    if (has_rotation()) inv_inertia[i] = 0.0;
  }
}

void System::rest_direction(std::size_t b, double& nx, double& ny) const {
  const auto i = static_cast<std::size_t>(bi[b]), j = static_cast<std::size_t>(bj[b]);
  const double dx = x0[j] - x0[i] + img_x[b] * box.lx();
  const double dy = y0[j] - y0[i] + img_y[b] * box.ly();
  const double len = std::sqrt(dx * dx + dy * dy);
  nx = dx / len;
  ny = dy / len;
}

std::vector<Mat3> System::self_stiffness() const {
  std::vector<std::array<double, 6>> sum(n_particles(), std::array<double, 6>{});
  for (std::size_t b = 0; b < n_bonds(); ++b) {
    double nx, ny, k[6];
    rest_direction(b, nx, ny);
    bond_self_stiffness(nx, ny, kn, kt, k);
    for (const auto p : {static_cast<std::size_t>(bi[b]), static_cast<std::size_t>(bj[b])})
      for (int c = 0; c < 6; ++c) sum[p][static_cast<std::size_t>(c)] += k[c];
  }
  std::vector<Mat3> self(n_particles());
  for (std::size_t p = 0; p < n_particles(); ++p)
    self[p] = self_stiffness_matrix(r[p] * r[p] / particle_area(p), sum[p].data());
  return self;
}

void System::set_cell(const CellGradient& g) {
  cell = g;
  const double lx = box.lx(), ly = box.ly();
  a1x = (1 + g.xx) * lx;
  a1y = g.yx * lx;
  a2x = g.xy * ly;
  a2y = (1 + g.yy) * ly;
}

BondResponse System::evaluate_bond(std::size_t b) const {
  const auto i = static_cast<std::size_t>(bi[b]), j = static_cast<std::size_t>(bj[b]);
  if (small_strain()) {
    double dux, duy;
    relative_displacement(b, dux, duy);
    const double thi = has_rotation() ? theta[i] : 0.0, thj = has_rotation() ? theta[j] : 0.0;
    if (has_strain()) {
      const EndStrains st = EndStrains::of(strain.data(), r.data(), i, j);
      return bond_small_strain<true, true>(dux, duy, kn, kt, rest[b], thi, thj, st);
    }
    return bond_small_strain<true>(dux, duy, kn, kt, rest[b], thi, thj);
  }
  double dx, dy;
  branch(b, dx, dy);
  if (has_strain()) {
    const EndStrains st = EndStrains::of(strain.data(), r.data(), i, j);
    if (!has_rotation()) return bond_normal<true>(dx, dy, r0[b], kn, st);
    return bond_tangential<true>(dx, dy, r0[b], kn, kt, rest[b], cos_theta[i], sin_theta[i],
                                 cos_theta[j], sin_theta[j], st);
  }
  if (!has_rotation()) return bond_normal(dx, dy, r0[b], kn);
  return bond_tangential(dx, dy, r0[b], kn, kt, rest[b], cos_theta[i], sin_theta[i],
                         cos_theta[j], sin_theta[j]);
}

double System::bytes_per_particle() const {
  auto bytes = [](const auto& v) { return v.size() * sizeof(v[0]); };
  const double total =
      bytes(x0) + bytes(y0) + bytes(r) + bytes(mass) + bytes(inv_mass) + bytes(fixed) + bytes(x) +
      bytes(y) + bytes(vx) + bytes(vy) + bytes(f) + bytes(theta) + bytes(omega) +
      bytes(torque) + bytes(inv_inertia) + bytes(cos_theta) + bytes(sin_theta) + bytes(bi) +
      bytes(bj) + bytes(img_x) + bytes(img_y) + bytes(r0) + bytes(rest) + bytes(strain) +
      bytes(tau) + bytes(strain_updates);
  return n_particles() ? total / static_cast<double>(n_particles()) : 0.0;
}

}  // namespace ddem
