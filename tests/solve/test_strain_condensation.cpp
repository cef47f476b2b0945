// The strain condensation's own solve (solve/strain_condensation.hpp: METIS order, 3x3 blocks)
// against an independent direct solve of the unsymmetric compliance form (I + D H) eps = D tau0.
#include <Eigen/SparseLU>
#include <catch2/catch.hpp>
#include <cmath>

#include "fixtures.hpp"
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
