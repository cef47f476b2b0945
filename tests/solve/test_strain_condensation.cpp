// The strain condensation's own solve (solve/strain_condensation.hpp: METIS order, 3x3 blocks)
// against an independent direct solve of the unsymmetric compliance form (I + D H) eps = D tau0.
#include <Eigen/SparseLU>
#include <catch2/catch.hpp>
#include <cmath>

#include "fixtures.hpp"
#include "physics/bond_law.hpp"
#include "solve/stepper.hpp"
#include "solve/strain_condensation.hpp"

using namespace ddem;

TEST_CASE("strain condensation: the blocked solve is the balance (I + D H) eps = D tau0 to round-off") {
  for (const double a : {0.0, 0.5})
    for (const double nu : {0.3, 0.5}) {
      const System s(test::seed_sample(),
                     test::ddem_material(a, 5.0, nu, Plane::plane_strain, StrainScheme::equilibrated));
      const std::size_t n = s.n_particles();
      const StrainCondensation cond(s);
      REQUIRE(cond.n_particles() == n);
      REQUIRE(cond.factor_nonzeros() > static_cast<long>(6 * n));
      std::vector<double> tau0(3 * n), eps;
      for (std::size_t k = 0; k < tau0.size(); ++k)
        tau0[k] = 1e3 * std::sin(0.7 + 1.9 * static_cast<double>(k));
      cond.balanced_strains(tau0, eps);
      // Reference: A = I + D H, b = D tau0 with D_i = S_p / A_i, by sparse LU.
      const Eigen::SparseMatrix<double> h = strain_hessian(s);
      std::vector<Eigen::Triplet<double>> dt;
      for (std::size_t i = 0; i < n; ++i)
        for (int u = 0; u < 3; ++u)
          for (int w = 0; w < 3; ++w)
            dt.emplace_back(static_cast<int>(3 * i) + u, static_cast<int>(3 * i) + w,
                            s.compliance[static_cast<std::size_t>(3 * u + w)] / s.particle_area(i));
      Eigen::SparseMatrix<double> d(static_cast<int>(3 * n), static_cast<int>(3 * n));
      d.setFromTriplets(dt.begin(), dt.end());
      Eigen::SparseMatrix<double> id(d.rows(), d.cols());
      id.setIdentity();
      Eigen::SparseMatrix<double> sys = id + d * h;
      sys.makeCompressed();
      const Eigen::VectorXd b = d * Eigen::Map<const Eigen::VectorXd>(tau0.data(), d.rows());
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(sys);
      REQUIRE(lu.info() == Eigen::Success);
      const Eigen::VectorXd ref = lu.solve(b);
      const Eigen::Map<const Eigen::VectorXd> got(eps.data(), d.rows());
      INFO("kt/kn " << a << ", nu_p " << nu << ": |eps - ref| " << (got - ref).lpNorm<Eigen::Infinity>()
                    << " of " << ref.lpNorm<Eigen::Infinity>());
      REQUIRE(ref.lpNorm<Eigen::Infinity>() > 0);
      REQUIRE((got - ref).lpNorm<Eigen::Infinity>() <= 1e-12 * ref.lpNorm<Eigen::Infinity>());
      // The balance itself: eps + D H eps - D tau0 = 0.
      const Eigen::VectorXd res = got + d * (h * got) - b;
      REQUIRE(res.lpNorm<Eigen::Infinity>() <= 1e-12 * got.lpNorm<Eigen::Infinity>());
    }
}

namespace {
// Largest |a - b| over the largest |b|.
double relative_gap(const std::vector<double>& a, const std::vector<double>& b) {
  double gap = 0, size = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    gap = std::max(gap, std::abs(a[k] - b[k]));
    size = std::max(size, std::abs(b[k]));
  }
  return gap / size;
}
}  // namespace

TEST_CASE("strain balance, finite kinematics: a rigid rotation of a strained sample rotates its "
          "balanced strains, where the rest-geometry correction alone does not converge") {
  // Objectivity of the finite DDEM law: rotating positions and discs by phi leaves h_eff and
  // ut_eff unchanged when every strain is rotated too (E -> R E R^T), so the balanced strains of
  // the rotated sample are the rotated strains. The balance (conjugate gradients on K(x)) must
  // find them; the plain defect correction with the rest-geometry K is a fixed-point iteration
  // whose contraction is lost when the bonds turn far from their rest directions.
  const double phi = 20 * M_PI / 180, c = std::cos(phi), sn = std::sin(phi);
  for (const double a : {0.0, 0.5}) {
    Material m = test::ddem_material(a, 10.0, 0.3, Plane::plane_strain, StrainScheme::equilibrated);
    m.kinematics = Kinematics::finite;
    System s(test::cut_free(test::small_random(3)), m);
    const std::size_t n = s.n_particles();
    // A non-uniform stretch (bond strains up to ~1e-3 of both signs), strains balanced with it.
    for (std::size_t i = 0; i < n; ++i) {
      s.x[i] = s.x0[i] * (1 + 1e-3) + 2e-7 * std::sin(1.0 + 3.7 * static_cast<double>(i));
      s.y[i] = s.y0[i] * (1 - 5e-4) + 2e-7 * std::cos(2.0 + 1.3 * static_cast<double>(i));
    }
    auto stepper = make_stepper(s, StepperOptions{1e-9});
    const std::vector<double> eps = s.strain;
    // Rotate about the origin: positions, disc rotations, and the expected strains.
    for (std::size_t i = 0; i < n; ++i) {
      const double x = s.x[i], y = s.y[i];
      s.x[i] = c * x - sn * y;
      s.y[i] = sn * x + c * y;
      if (s.has_rotation()) {
        s.theta[i] += phi;
        rotation_cos_sin(s.theta[i], s.cos_theta[i], s.sin_theta[i]);
      }
    }
    std::vector<double> rotated(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const double exx = eps[3 * i], eyy = eps[3 * i + 1], exy = 0.5 * eps[3 * i + 2];
      rotated[3 * i] = c * c * exx - 2 * c * sn * exy + sn * sn * eyy;
      rotated[3 * i + 1] = sn * sn * exx + 2 * c * sn * exy + c * c * eyy;
      rotated[3 * i + 2] = 2 * ((c * c - sn * sn) * exy + c * sn * (exx - eyy));
    }
    // The plain correction from the unrotated strains: 30 corrections leave it far off (at 20
    // degrees it diverges).
    StrainCondensation cond(s);
    stepper->compute_forces();
    for (int k = 0; k < 30; ++k) {
      cond.correct(s);
      stepper->compute_forces();
    }
    const double plain = relative_gap(s.strain, rotated);
    // The balance.
    s.strain = eps;
    const double residual = stepper->equilibrate();
    const double gap = relative_gap(s.strain, rotated);
    INFO("kt/kn " << a << ": rotated strains off by " << gap << " (plain correction: " << plain
                  << "), residual " << residual);
    // Round-off floor of the residual: h and u_t are differences of coordinates of ~4e-3 m
    // (ulps ~1e-18 m) for bond stretches ~1e-7 m, summed over ~5 bonds: ~1e-10 relative (the
    // balance stops there, solve/strain_condensation.cpp). K's eigenvalues are >= 1, so the
    // strain error is at most the residual; 1e-9 is 10x the floor.
    REQUIRE(residual <= 1e-9);
    REQUIRE(gap <= 1e-9);
    REQUIRE(!(plain <= 1e-3));  // (the plain correction diverges here: also NaN)
  }
}
