#include "solve/static_solver.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <dlfcn.h>
#include <mutex>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/random.hpp"
#include "solve/graph_order.hpp"

#include <cholmod.h>

namespace ddem {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Why a symmetric factorisation: once the zero-energy modes are removed K is symmetric positive
// definite, so Cholesky without pivoting is stable and needs half the storage and work of LU.
// The fast path (Supernodal below, CHOLMOD) is L L^T, whose pivots d_k = L_kk^2 are read off
// the supernodes' diagonals and put to the same near-zero test as LDL^T's; L L^T stops at the
// first non-positive pivot, so it cannot count the mechanisms. When it stops or shows a
// near-zero pivot the LDL^T path (SimplicialLDLT with AMD) takes over: it exposes every pivot
// d_k, which is how the floppy clusters left in the network are counted (SimplicialLDLT itself
// only fails on an exactly zero one), and find_null_space deflates them.
using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Factor = Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>>;

// Supernodal Cholesky K = L L^T (CHOLMOD) in a fill-reducing order given by the caller: the
// fast path for a positive definite K (see StaticSolver::Impl::assemble_and_factorise).
// CHOLMOD's dense kernels are the system BLAS (libblas.so.3): with scripts/setup.sh OpenBLAS,
// whose threaded build would otherwise start as many threads as cores in every call, on top of
// a study's own threads. One BLAS thread: the static solver runs on the caller's core, and
// OpenBLAS's threaded build is safe to call from several threads at once. Looked up at run time
// (no link dependency): with another BLAS there is nothing to set.
void single_threaded_blas() {
  static std::once_flag once;
  std::call_once(once, [] {
    using SetThreads = void (*)(int);
    if (void* f = dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))
      reinterpret_cast<SetThreads>(f)(1);
  });
}

// CHOLMOD 5's supernodal routines open OpenMP regions of a fixed four threads
// (num_threads(CHOLMOD_OMP_NUM_THREADS): OMP_NUM_THREADS does not apply) around workspace loops,
// once per supernode. Their fork and join cost more than the loops: perf put a quarter of a
// 2000-disc DDEM table point (2 cores, one job) on libgomp's futex waits, and with a study's two
// jobs that is eight threads on two cores. While CHOLMOD runs, the calling thread's
// max-active-levels ICV is 0, which makes every OpenMP region serial in that thread alone (the
// ICV is per thread in libgomp); it is restored after, so a caller's own OpenMP is untouched.
// Looked up at run time like the BLAS setting: nothing to do where libgomp is not loaded.
class SerialOpenMp {
 public:
  SerialOpenMp() {
    if (api().get != nullptr && api().set != nullptr) {
      saved_ = api().get();
      api().set(0);
    }
  }
  ~SerialOpenMp() {
    if (saved_ >= 0) api().set(saved_);
  }
  SerialOpenMp(const SerialOpenMp&) = delete;
  SerialOpenMp& operator=(const SerialOpenMp&) = delete;

 private:
  struct Api {
    int (*get)() = nullptr;
    void (*set)(int) = nullptr;
  };
  static const Api& api() {
    static const Api a{reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "omp_get_max_active_levels")),
                       reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"))};
    return a;
  }
  int saved_ = -1;
};

class Supernodal {
 public:
  Supernodal() {
    single_threaded_blas();
    cholmod_start(&common_);
    common_.print = 0;  // no messages on stdout: a failure is reported by status
  }
  ~Supernodal() {
    if (factor_ != nullptr) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
  }
  Supernodal(const Supernodal&) = delete;
  Supernodal& operator=(const Supernodal&) = delete;

  bool empty() const { return factor_ == nullptr; }

  /// Factorises the lower triangle `lower` in the order `perm` (perm[k]: the unknown
  /// eliminated k-th). Returns false, keeping no factor, when K is not positive definite or a
  /// pivot d_k = L_kk^2 is <= rel * diag[perm[k]] (the test SimplicialLDLT's pivots get);
  /// throws NumericalError when CHOLMOD fails otherwise (memory, size).
  bool factorise(SpMat& lower, std::vector<int>& perm, const std::vector<double>& diag,
                 double rel, double& ordering_s) {
    const auto t0 = Clock::now();
    const SerialOpenMp serial;
    lower.makeCompressed();
    cholmod_sparse a{};
    a.nrow = a.ncol = static_cast<std::size_t>(lower.rows());
    a.nzmax = static_cast<std::size_t>(lower.nonZeros());
    a.p = lower.outerIndexPtr();
    a.i = lower.innerIndexPtr();
    a.x = lower.valuePtr();
    a.stype = -1;  // lower triangle stored
    a.itype = CHOLMOD_INT;
    a.xtype = CHOLMOD_REAL;
    a.dtype = CHOLMOD_DOUBLE;
    a.sorted = 1;
    a.packed = 1;
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_GIVEN;
    common_.postorder = 1;
    common_.supernodal = CHOLMOD_SUPERNODAL;
    factor_ = cholmod_analyze_p(&a, perm.data(), nullptr, 0, &common_);
    check("analysis");
    ordering_s += seconds_since(t0);
    cholmod_factorize(&a, factor_, &common_);
    if (common_.status == CHOLMOD_NOT_POSDEF) {
      cholmod_free_factor(&factor_, &common_);
      return false;
    }
    check("factorisation");
    // Pivots: the diagonal of each supernode's dense block (column-major, nsrow rows).
    const auto* super = static_cast<const int*>(factor_->super);
    const auto* pi = static_cast<const int*>(factor_->pi);
    const auto* px = static_cast<const int*>(factor_->px);
    const auto* lx = static_cast<const double*>(factor_->x);
    const auto* fperm = static_cast<const int*>(factor_->Perm);
    for (std::size_t sn = 0; sn < factor_->nsuper; ++sn) {
      const int k1 = super[sn], k2 = super[sn + 1], nsrow = pi[sn + 1] - pi[sn];
      for (int c = 0; c < k2 - k1; ++c) {
        const double l = lx[px[sn] + static_cast<std::ptrdiff_t>(c) * (nsrow + 1)];
        if (!(l * l > rel * diag[static_cast<std::size_t>(fperm[k1 + c])])) {
          cholmod_free_factor(&factor_, &common_);
          return false;
        }
      }
    }
    return true;
  }

  /// Solves K X = B. Thread-safe: its own cholmod_common (workspace) per call.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& rhs) const {
    const SerialOpenMp serial;
    cholmod_common c;
    cholmod_start(&c);
    c.print = 0;
    cholmod_dense b{};
    b.nrow = static_cast<std::size_t>(rhs.rows());
    b.ncol = static_cast<std::size_t>(rhs.cols());
    b.nzmax = b.nrow * b.ncol;
    b.d = b.nrow;
    b.x = const_cast<double*>(rhs.data());  // read only
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* x = cholmod_solve(CHOLMOD_A, factor_, &b, &c);
    if (x == nullptr) {
      cholmod_finish(&c);
      throw NumericalError("static solver: the supernodal solve failed (CHOLMOD status " +
                           std::to_string(c.status) + ")");
    }
    Eigen::MatrixXd out = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x),
                                                            rhs.rows(), rhs.cols());
    cholmod_free_dense(&x, &c);
    cholmod_finish(&c);
    return out;
  }

  std::size_t nonzeros() const { return static_cast<std::size_t>(common_.lnz); }

 private:
  void check(const char* what) {
    if (common_.status >= CHOLMOD_OK && factor_ != nullptr) return;
    const int status = common_.status;
    if (factor_ != nullptr) cholmod_free_factor(&factor_, &common_);
    throw NumericalError(std::string("static solver: the supernodal ") + what +
                         " failed (CHOLMOD status " + std::to_string(status) +
                         (status == CHOLMOD_OUT_OF_MEMORY ? ": out of memory" : "") +
                         (status == CHOLMOD_TOO_LARGE ? ": the factor is too large" : "") + ")");
  }
  cholmod_common common_;
  cholmod_factor* factor_ = nullptr;
};

// Disjoint sets for the connected components of the active network.
struct DisjointSets {
  std::vector<std::int32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) {
    std::iota(parent.begin(), parent.end(), std::int32_t{0});
  }
  std::int32_t find(std::int32_t a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      auto& p = parent[static_cast<std::size_t>(a)];
      p = parent[static_cast<std::size_t>(p)];
      a = p;
    }
    return a;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// A bond's local vector holds (u_i, v_i, theta_i, u_j, v_j, theta_j) and, for DDEM, the strain
// coordinates c_i (ns) and c_j (ns): at most 6 + 2 * 3 entries.
constexpr int kMaxLocal = 12;

// Eigenvalues of S_p at or below this fraction of the largest are the incompressible limit
// (plane-strain nu_p = 0.5: lambda_vol / lambda_max = (1 - 2 nu_p) / 2, exactly 0 there). Far
// above the round-off of a 3x3 symmetric eigensolve (~1e-16), and treating such a direction as
// rigid changes the result by at most that ratio times kn / Ep.
constexpr double kCompliantRel = 1e-12;

// Null-space handling of load-free mechanisms (see the header): the regularisation eps D
// (D = diag K) of the shifted factorisation, and the Rayleigh quotient m.K.m / m.D.m below which
// a vector of the inverse-iteration subspace counts as a mechanism. Physical soft modes of a
// rigid network sit far above it (kt/kn = 1e-3 rotations: ~1e-4), round-off null vectors far
// below (~1e-16), and eps / (lowest physical quotient) ~ 1e-6 is the contraction factor of each
// inverse iteration and refinement sweep.
constexpr double kShift = 1e-10;
constexpr double kNullQuotient = 1e-9;
// Dense null basis at most this many doubles (n_dofs x mechanisms): 400 MB.
constexpr double kMaxNullBasis = 5e7;

}  // namespace

struct StaticSolver::Impl {
  // Reference geometry and constants
  std::size_t n = 0;
  int per = 2;  // dofs per particle: 2, or 3 with rotations (kt > 0)
  double lx = 0, ly = 0, area = 0, thickness = 1;
  double kn = 0, kt = 0;  // times thickness
  std::vector<double> x0, y0;
  // Bonds
  struct LinBond {
    std::int32_t i, j;
    double sx, sy;  // image offset (img_x Lx, img_y Ly)
    double lx, ly;  // reference branch vector
    LinearBond g;
    TangentialRest rest;
    bool active;
  };
  std::vector<LinBond> bonds;
  // DDEM (ns > 0; all empty for dem): eps_i = sum_k basis[k] c_ik, particle stiffness
  // A_i / lambda[k] on c_ik. Per bond, the strain coordinates' weights in the stretch and slip:
  // wn[k] = n.basis_k.n, wt[k] = t.basis_k.n (times -r_i or -r_j in the bond's local vector).
  int ns = 0;
  double basis[3][3] = {};
  double lambda[3] = {};
  std::vector<double> radius, particle_area;
  struct StrainWeights {
    double wn[3], wt[3];
  };
  std::vector<StrainWeights> weights;
  std::vector<std::int64_t> sdof;  // n * ns: strain coordinate's unknown, or -1 (removed)
  // Boundary
  bool periodic = false;
  bool prescribe_rotation = true;
  std::vector<std::int32_t> prescribed;
  std::vector<std::int32_t> prescribed_index;  // per particle: index into prescribed, or -1
  // Removal bookkeeping: particles removed as dangling, in removal order, with the bond that
  // still tied them to the network at removal (-1 for none).
  std::vector<std::pair<std::int32_t, std::int32_t>> removal_order;
  std::vector<std::uint8_t> removed;       // dangling or isolated
  std::vector<std::int32_t> isolated;      // ascending
  ZeroEnergyModes modes;
  // Dofs: index into the unknown vector or -1 (known)
  std::vector<std::int64_t> dof;  // n * per
  std::size_t n_dofs = 0;
  Factor factor;
  /// The fast path: supernodal L L^T of K when it is positive definite with no near-zero pivot
  /// (then `factor` is unused); else empty, and `factor` holds the LDL^T path.
  Supernodal supernodal;
  /// Load-free mechanisms (see the header): an orthonormal basis of the null space of K
  /// (n_dofs x k), empty when K is regular; then `factor` holds K + eps D and `kmat` K itself,
  /// for the projected iterative refinement in solve().
  Eigen::MatrixXd null_basis;
  SpMat kmat;  // lower triangle of K; only kept when null_basis is not empty
  std::size_t factor_nnz = 0;
  double assembly_s = 0, factor_s = 0, ordering_s = 0;

  void build(const System& sys, const StaticBoundary& boundary, const StaticOptions& options,
             Clock::time_point t0);
  void remove_dangling(const std::vector<std::vector<std::int32_t>>& adjacency);
  void remove_isolated();
  void number_dofs();
  void assemble_and_factorise(const StaticOptions& options);
  std::vector<int> nested_dissection() const;
  struct Pivots {
    std::size_t n_bad = 0;
    bool stopped = false;               // an exactly zero pivot stopped the factorisation
    std::vector<std::int32_t> owners;   // particles of the near-zero pivots
  };
  Pivots check_pivots(const StaticOptions& options, const std::vector<double>& diag) const;
  void find_null_space(const SpMat& k, const std::vector<double>& diag, std::size_t n_bad,
                       const StaticOptions& options);
  Eigen::MatrixXd solve_dofs(const Eigen::MatrixXd& rhs) const;

  // Known part c of the bond's local vector for a load (6 values; DDEM strain entries: 0).
  void known_values(const LinBond& b, const StaticLoad& load, const std::vector<double>& pux,
                    const std::vector<double>& puy, const std::vector<double>& pth,
                    double c[kMaxLocal]) const;
  int local_size() const { return 6 + 2 * ns; }
  std::int64_t& strain_dof(std::size_t p, int k) {
    return sdof[p * static_cast<std::size_t>(ns) + static_cast<std::size_t>(k)];
  }
  std::int64_t strain_dof(std::size_t p, int k) const {
    return sdof[p * static_cast<std::size_t>(ns) + static_cast<std::size_t>(k)];
  }
  void local_dofs(const LinBond& b, std::int64_t idx[kMaxLocal]) const {
    for (int k = 0; k < 2; ++k) {
      idx[k] = dof[static_cast<std::size_t>(b.i) * per + k];
      idx[3 + k] = dof[static_cast<std::size_t>(b.j) * per + k];
    }
    idx[2] = per == 3 ? dof[static_cast<std::size_t>(b.i) * 3 + 2] : -1;
    idx[5] = per == 3 ? dof[static_cast<std::size_t>(b.j) * 3 + 2] : -1;
    for (int k = 0; k < ns; ++k) {
      idx[6 + k] = strain_dof(static_cast<std::size_t>(b.i), k);
      idx[6 + ns + k] = strain_dof(static_cast<std::size_t>(b.j), k);
    }
  }
  // Stretch and slip of the local vector: du_n = gn . q, du_t = gt . q (local_size() entries).
  void bond_vectors(std::size_t bi, double gn[kMaxLocal], double gt[kMaxLocal]) const {
    const LinBond& b = bonds[bi];
    for (int k = 0; k < 6; ++k) {
      gn[k] = b.g.gn[k];
      gt[k] = b.g.gt[k];
    }
    if (ns == 0) return;
    const StrainWeights& w = weights[bi];
    const double ri = radius[static_cast<std::size_t>(b.i)];
    const double rj = radius[static_cast<std::size_t>(b.j)];
    for (int k = 0; k < ns; ++k) {
      gn[6 + k] = -ri * w.wn[k];
      gt[6 + k] = -ri * w.wt[k];
      gn[6 + ns + k] = -rj * w.wn[k];
      gt[6 + ns + k] = -rj * w.wt[k];
    }
  }
  void bond_stiffness(std::size_t bi, double k[kMaxLocal][kMaxLocal]) const {
    double gn[kMaxLocal], gt[kMaxLocal];
    bond_vectors(bi, gn, gt);
    const int nl = local_size();
    for (int r = 0; r < nl; ++r)
      for (int c = 0; c < nl; ++c) k[r][c] = kn * gn[r] * gn[c] + kt * gt[r] * gt[c];
  }
  // The particle owning unknown `index` (for messages).
  std::int32_t owner(std::int64_t index) const {
    auto it = std::find(dof.begin(), dof.end(), index);
    if (it != dof.end()) return static_cast<std::int32_t>((it - dof.begin()) / per);
    it = std::find(sdof.begin(), sdof.end(), index);
    return static_cast<std::int32_t>((it - sdof.begin()) / (ns > 0 ? ns : 1));
  }
  void setup_strain(const System& sys);
  // Why the network has more near-zero pivots than are deflated.
  std::string floppy() const {
    return std::string("the network is floppy (not rigid") +
           (per == 2 ? "; kt = 0: a central-force network needs Z >= 4)" : ")") +
           (ns > 0 ? ", or its particles are so much softer than its bonds (DDEM: Ep far below kn and "
                     "kt) that its stiffness is below their round-off"
                   : "");
  }
  std::vector<StaticSolution> solve(const std::vector<StaticLoad>& loads) const;
};

namespace {
// The boundary's and options' problems, one line each (the material's are material_problems).
std::vector<Problem> boundary_problems(std::size_t n, const Box& box, const StaticBoundary& boundary,
                                       const StaticOptions& options) {
  std::vector<Problem> problems;
  std::vector<std::uint8_t> seen(n, 0);
  for (const std::int32_t p : boundary.prescribed) {
    if (p < 0 || static_cast<std::size_t>(p) >= n) {
      problems.push_back({"boundary/prescribed", std::to_string(p), "no such particle; expected 0 to " + std::to_string(n - 1)});
      continue;
    }
    if (seen[static_cast<std::size_t>(p)])
      problems.push_back({"boundary/prescribed", std::to_string(p), "listed twice"});
    seen[static_cast<std::size_t>(p)] = 1;
  }
  if (boundary.prescribed.empty() && !(box.periodic_x && box.periodic_y))
    problems.push_back({"boundary/prescribed", "", "none: periodic homogenisation needs a sample periodic in x and y"});
  if (n == 0) problems.push_back({"sample", "", "has no particles"});
  if (!(options.near_zero_pivot > 0 && options.near_zero_pivot < 1))
    problems.push_back({"options/near_zero_pivot", format_number(options.near_zero_pivot), "must be in (0, 1)"});
  return problems;
}
}  // namespace

void StaticSolver::Impl::build(const System& sys, const StaticBoundary& boundary,
                               const StaticOptions& options, Clock::time_point t0) {
  n = sys.n_particles();
  lx = sys.box.lx();
  ly = sys.box.ly();
  area = sys.box.area();
  thickness = sys.thickness;
  x0 = sys.x0;
  y0 = sys.y0;
  prescribed = boundary.prescribed;
  prescribe_rotation = boundary.prescribe_rotation;
  periodic = prescribed.empty();
  prescribed_index.assign(n, -1);
  for (std::size_t k = 0; k < prescribed.size(); ++k)
    prescribed_index[static_cast<std::size_t>(prescribed[k])] = static_cast<std::int32_t>(k);

  // The System is the one place that turns (sample, material) into bond constants: its rest
  // directions and arms (kt > 0) and its stiffnesses times thickness.
  kn = sys.kn;
  kt = sys.kt;
  per = sys.has_rotation() ? 3 : 2;
  bonds.resize(sys.n_bonds());
  std::vector<std::vector<std::int32_t>> adjacency(n);
  for (std::size_t b = 0; b < sys.n_bonds(); ++b) {
    LinBond& lb = bonds[b];
    lb.i = sys.bi[b];
    lb.j = sys.bj[b];
    lb.sx = sys.img_x[b] * lx;
    lb.sy = sys.img_y[b] * ly;
    sys.branch(b, lb.lx, lb.ly);  // reference configuration: x = x0, G = 0
    if (sys.has_rotation()) {
      lb.rest = sys.rest[b];
    } else {
      // kt = 0: no rest state in the System; its rest direction is the reference branch (as in
      // solve/critical_dt.cpp); the arms do not enter (no tangential stiffness, no rotations).
      double nx, ny;
      sys.rest_direction(b, nx, ny);
      lb.rest = TangentialRest{nx, ny, 0.0, 0.0};
    }
    lb.g = linear_bond(lb.rest);
    lb.active = true;
    adjacency[static_cast<std::size_t>(lb.i)].push_back(static_cast<std::int32_t>(b));
    adjacency[static_cast<std::size_t>(lb.j)].push_back(static_cast<std::int32_t>(b));
  }

  if (sys.has_strain()) setup_strain(sys);

  removed.assign(n, 0);
  remove_dangling(adjacency);
  remove_isolated();
  number_dofs();
  // Nothing left to carry a load (no bonds, or every disc dangling): the stiffness is zero and
  // the moduli would be 0/0, never a measurement.
  if (modes.active_bonds == 0)
    throw NumericalError("static solver: no load-bearing network: none of the " + std::to_string(sys.n_bonds()) +
                         " bonds is left once the " + std::to_string(modes.dangling_particles.size()) +
                         " dangling discs (fewer than two bonds, iteratively) are removed; the sample has no stiffness");
  assembly_s = seconds_since(t0);
  assemble_and_factorise(options);
}

void StaticSolver::Impl::setup_strain(const System& sys) {
  // S_p = V diag(lambda) V^T (symmetric in this Voigt convention); keep the compliant directions.
  Eigen::Matrix3d sp;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) sp(r, c) = sys.compliance[static_cast<std::size_t>(3 * r + c)];
  sp = 0.5 * (sp + sp.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sp);
  const double lmax = eig.eigenvalues().maxCoeff();
  ns = 0;
  for (int k = 2; k >= 0; --k) {  // descending
    const double l = eig.eigenvalues()(k);
    if (!(l > kCompliantRel * lmax)) continue;
    lambda[ns] = l;
    for (int c = 0; c < 3; ++c) basis[ns][c] = eig.eigenvectors()(c, k);
    ++ns;
  }
  radius.assign(sys.r.begin(), sys.r.end());
  particle_area.resize(n);
  for (std::size_t p = 0; p < n; ++p) particle_area[p] = sys.particle_area(p);
  weights.resize(bonds.size());
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    const double nx = bonds[b].rest.n0x, ny = bonds[b].rest.n0y;
    for (int k = 0; k < ns; ++k) {
      weights[b].wn[k] = strain_nn(nx, ny, basis[k]);
      weights[b].wt[k] = strain_tn(nx, ny, basis[k]);
    }
  }
}

void StaticSolver::Impl::remove_dangling(const std::vector<std::vector<std::int32_t>>& adjacency) {
  std::vector<int> degree(n, 0);
  for (const auto& b : bonds) {
    ++degree[static_cast<std::size_t>(b.i)];
    ++degree[static_cast<std::size_t>(b.j)];
  }
  std::vector<std::int32_t> queue;
  for (std::size_t p = 0; p < n; ++p)
    if (degree[p] < 2 && prescribed_index[p] < 0) queue.push_back(static_cast<std::int32_t>(p));
  // Iterative: removing a disc lowers its neighbour's degree, which may then dangle too.
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const auto p = static_cast<std::size_t>(queue[head]);
    if (removed[p]) continue;
    removed[p] = 1;
    std::int32_t tie = -1;
    for (const std::int32_t b : adjacency[p]) {
      LinBond& lb = bonds[static_cast<std::size_t>(b)];
      if (!lb.active) continue;
      lb.active = false;
      ++modes.removed_bonds;
      tie = b;
      const auto q = static_cast<std::size_t>(lb.i == static_cast<std::int32_t>(p) ? lb.j : lb.i);
      if (--degree[q] < 2 && prescribed_index[q] < 0 && !removed[q])
        queue.push_back(static_cast<std::int32_t>(q));
    }
    removal_order.emplace_back(static_cast<std::int32_t>(p), tie);
    modes.dangling_particles.push_back(static_cast<std::int32_t>(p));
  }
  std::sort(modes.dangling_particles.begin(), modes.dangling_particles.end());
}

void StaticSolver::Impl::remove_isolated() {
  DisjointSets sets(n);
  for (const auto& b : bonds)
    if (b.active) sets.unite(b.i, b.j);
  std::vector<std::uint8_t> keep_root(n, 0);
  if (periodic) {
    // The largest component carries the load (ties: the one with the smallest particle index).
    std::vector<std::size_t> size(n, 0);
    for (std::size_t p = 0; p < n; ++p)
      if (!removed[p]) ++size[static_cast<std::size_t>(sets.find(static_cast<std::int32_t>(p)))];
    std::size_t best = n;
    for (std::size_t p = 0; p < n; ++p)
      if (size[p] > 0 && (best == n || size[p] > size[best])) best = p;
    if (best < n) keep_root[best] = 1;
  } else {
    for (const std::int32_t p : prescribed) keep_root[static_cast<std::size_t>(sets.find(p))] = 1;
  }
  for (std::size_t p = 0; p < n; ++p) {
    if (removed[p]) continue;
    if (!keep_root[static_cast<std::size_t>(sets.find(static_cast<std::int32_t>(p)))]) {
      removed[p] = 1;
      isolated.push_back(static_cast<std::int32_t>(p));
    }
  }
  for (auto& b : bonds)
    if (b.active && (removed[static_cast<std::size_t>(b.i)] || removed[static_cast<std::size_t>(b.j)])) {
      b.active = false;
      ++modes.removed_bonds;
    }
  modes.isolated_particles = isolated;
}

void StaticSolver::Impl::number_dofs() {
  dof.assign(n * static_cast<std::size_t>(per), -1);
  sdof.assign(n * static_cast<std::size_t>(ns), -1);
  std::int64_t next = 0;
  if (periodic) {
    for (std::size_t p = 0; p < n; ++p)
      if (!removed[p]) {
        modes.anchor = static_cast<std::int32_t>(p);
        break;
      }
    modes.rigid_translations = modes.anchor >= 0 ? 2 : 0;
  }
  for (std::size_t p = 0; p < n; ++p) {
    if (removed[p]) continue;
    ++modes.active_particles;
    const bool pres = prescribed_index[p] >= 0;
    const bool anchor = static_cast<std::int32_t>(p) == modes.anchor;
    if (!pres && !anchor) {
      dof[p * per] = next++;
      dof[p * per + 1] = next++;
    }
    if (per == 3 && !(pres && prescribe_rotation)) dof[p * 3 + 2] = next++;
    for (int k = 0; k < ns; ++k) strain_dof(p, k) = next++;
  }
  n_dofs = static_cast<std::size_t>(next);
  modes.free_rotations = per == 3 ? 0 : n;
  for (const auto& b : bonds) modes.active_bonds += b.active ? 1 : 0;
}

void StaticSolver::Impl::assemble_and_factorise(const StaticOptions& options) {
  const auto t0 = Clock::now();
  std::vector<Eigen::Triplet<double, int>> triplets;
  const int nl = local_size();
  const std::size_t per_bond = static_cast<std::size_t>((per + ns) * (per + ns) * 4);
  triplets.reserve(modes.active_bonds * per_bond + n * static_cast<std::size_t>(ns));
  std::vector<double> diag(n_dofs, 0.0);
  for (std::size_t bi = 0; bi < bonds.size(); ++bi) {
    const LinBond& b = bonds[bi];
    if (!b.active) continue;
    std::int64_t idx[kMaxLocal];
    local_dofs(b, idx);
    double k[kMaxLocal][kMaxLocal];
    bond_stiffness(bi, k);
    for (int r = 0; r < nl; ++r) {
      if (idx[r] < 0) continue;
      for (int c = 0; c < nl; ++c) {
        // Lower triangle only: that is all SimplicialLDLT<Lower> reads.
        if (idx[c] < 0 || idx[c] > idx[r] || k[r][c] == 0.0) continue;
        triplets.emplace_back(static_cast<int>(idx[r]), static_cast<int>(idx[c]), k[r][c]);
      }
      diag[static_cast<std::size_t>(idx[r])] += k[r][r];
    }
  }
  // DDEM: the particles' own stiffness A_i / lambda_k on their strain coordinates (diagonal:
  // the coordinates are along the eigenvectors of S_p).
  for (std::size_t p = 0; p < n && ns > 0; ++p)
    for (int k = 0; k < ns; ++k) {
      const std::int64_t i = strain_dof(p, k);
      if (i < 0) continue;
      const double v = particle_area[p] / lambda[k];
      triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), v);
      diag[static_cast<std::size_t>(i)] += v;
    }
  const int nd = static_cast<int>(n_dofs);
  SpMat k(nd, nd);
  k.setFromTriplets(triplets.begin(), triplets.end());
  triplets = {};
  assembly_s += seconds_since(t0);

  const auto t1 = Clock::now();
  if (n_dofs > 0) {
    // Factorise; a near-zero pivot is a zero-energy mode the topological rules could not see:
    // a mechanism (header, item 5), handled in find_null_space.
    // Fast path: supernodal L L^T in nested-dissection order, taken when every pivot passes the
    // near-zero test. Else (a mechanism, or a pivot too small to tell) the LDL^T path below,
    // which counts the near-zero pivots and deflates the mechanisms.
    if (options.supernodal) {
      const auto t2 = Clock::now();
      std::vector<int> perm = nested_dissection();
      ordering_s = seconds_since(t2);
      if (supernodal.factorise(k, perm, diag, options.near_zero_pivot, ordering_s)) {
        factor_nnz = supernodal.nonzeros();
        factor_s = seconds_since(t1);
        return;
      }
    }
    factor.compute(k);
    const Pivots pv = check_pivots(options, diag);
    if (pv.n_bad > 0 || pv.stopped) find_null_space(k, diag, pv.n_bad + (pv.stopped ? 1 : 0), options);
    factor_nnz = static_cast<std::size_t>(factor.matrixL().nestedExpression().nonZeros());
  }
  factor_s = seconds_since(t1);
}

std::vector<int> StaticSolver::Impl::nested_dissection() const {
  // METIS nested dissection of the particle graph (one vertex per particle with unknowns, one
  // edge per bonded pair), each particle's unknowns kept together: the graph is 1 / (unknowns
  // per particle) the size of K's, and its separators are whole particles.
  std::vector<int> vertex(n, -1), owner_of;
  for (std::size_t p = 0; p < n; ++p) {
    bool any = false;
    for (int c = 0; c < per; ++c) any = any || dof[p * per + static_cast<std::size_t>(c)] >= 0;
    for (int c = 0; c < ns; ++c) any = any || strain_dof(p, c) >= 0;
    if (!any) continue;
    vertex[p] = static_cast<int>(owner_of.size());
    owner_of.push_back(static_cast<int>(p));
  }
  const std::size_t nv = owner_of.size();
  std::vector<std::vector<idx_t>> adj(nv);
  for (const LinBond& b : bonds) {
    if (!b.active) continue;
    const int vi = vertex[static_cast<std::size_t>(b.i)], vj = vertex[static_cast<std::size_t>(b.j)];
    if (vi < 0 || vj < 0 || vi == vj) continue;
    adj[static_cast<std::size_t>(vi)].push_back(vj);
    adj[static_cast<std::size_t>(vj)].push_back(vi);
  }
  const std::vector<idx_t> order = ddem::nested_dissection(csr_graph(std::move(adj)));
  std::vector<int> perm;
  perm.reserve(n_dofs);
  for (const idx_t v : order) {
    const auto p = static_cast<std::size_t>(owner_of[static_cast<std::size_t>(v)]);
    for (int c = 0; c < per; ++c)
      if (dof[p * per + static_cast<std::size_t>(c)] >= 0)
        perm.push_back(static_cast<int>(dof[p * per + static_cast<std::size_t>(c)]));
    for (int c = 0; c < ns; ++c)
      if (strain_dof(p, c) >= 0) perm.push_back(static_cast<int>(strain_dof(p, c)));
  }
  return perm;
}

StaticSolver::Impl::Pivots StaticSolver::Impl::check_pivots(const StaticOptions& options,
                                                            const std::vector<double>& diag) const {
  // Near-zero (or negative) pivots, mapped back to their particles through the AMD permutation.
  // On an exactly zero pivot SimplicialLDLT stops there (d_k = 0, the later d undefined): scan up
  // to it, so that its particle is named too.
  Pivots pv;
  pv.stopped = factor.info() != Eigen::Success;
  const Eigen::VectorXd d = factor.vectorD();
  const auto& pinv = factor.permutationPinv().indices();
  const int nd = static_cast<int>(n_dofs);
  for (int k = 0; k < nd; ++k) {
    const int orig = pinv.size() ? pinv(k) : k;
    if (pv.stopped && d(k) == 0.0) {
      ++pv.n_bad;
      pv.owners.push_back(owner(orig));
      break;
    }
    if (d(k) <= options.near_zero_pivot * diag[static_cast<std::size_t>(orig)]) {
      ++pv.n_bad;
      pv.owners.push_back(owner(orig));
    }
  }
  std::sort(pv.owners.begin(), pv.owners.end());
  pv.owners.erase(std::unique(pv.owners.begin(), pv.owners.end()), pv.owners.end());
  return pv;
}

void StaticSolver::Impl::find_null_space(const SpMat& k, const std::vector<double>& diag,
                                         std::size_t n_bad, const StaticOptions& options) {
  const auto nd = static_cast<Eigen::Index>(n_dofs);
  // Many mechanisms mean a network below rigidity (kt = 0 with Z under ~4): its moduli vanish or
  // hinge on near-floppy modes, and a dense null basis would cost O(n m^2). Refused.
  const std::size_t most = 64 + modes.active_particles / 100;
  if (n_bad > most)
    throw NumericalError("static solver: " + std::to_string(n_bad) + " near-zero pivots over " +
                         std::to_string(modes.active_particles) +
                         " particles: " + floppy() + "; more mechanisms than the " +
                         std::to_string(most) + " that are deflated");
  Eigen::VectorXd d(nd);
  for (Eigen::Index i = 0; i < nd; ++i) d(i) = diag[static_cast<std::size_t>(i)];
  // K + eps D, regular whatever the mechanisms (its null-space eigenvalues are eps D).
  SpMat shifted = k;
  for (Eigen::Index i = 0; i < nd; ++i) shifted.coeffRef(i, i) += kShift * d(i);
  factor.compute(shifted);
  if (factor.info() != Eigen::Success)
    throw NumericalError("static solver: the regularised network cannot be factorised");
  const auto kfull = k.selfadjointView<Eigen::Lower>();
  // Block inverse iteration X <- (K + eps D)^-1 D X, seeded, with a block larger than the
  // number of near-zero pivots; grown while the whole block turns out null.
  std::uint64_t state = 0x5eed5eedull;
  for (std::size_t block = n_bad + 4;; block *= 2) {
    if (block > 2 * most + 8)
      throw NumericalError("static solver: more than " + std::to_string(2 * most) +
                           " mechanisms over " + std::to_string(modes.active_particles) +
                           " particles: " + floppy());
    const auto p = static_cast<Eigen::Index>(std::min<std::size_t>(block, n_dofs));
    if (static_cast<double>(nd) * static_cast<double>(p) > kMaxNullBasis)
      throw NumericalError("static solver: the network has more than " + std::to_string(n_bad) +
                           " mechanisms over " + std::to_string(n_dofs) +
                           " unknowns: too many to deflate (the network is not rigid)");
    Eigen::MatrixXd x(nd, p);
    for (Eigen::Index c = 0; c < p; ++c)
      for (Eigen::Index i = 0; i < nd; ++i)
        x(i, c) = unit_interval(splitmix64(state)) - 0.5;
    for (int it = 0; it < 3; ++it) {
      const Eigen::MatrixXd dx = d.asDiagonal() * x;  // a temporary: solve() must not alias x
      x = factor.solve(dx);
      x = Eigen::HouseholderQR<Eigen::MatrixXd>(x).householderQ() * Eigen::MatrixXd::Identity(nd, p);
    }
    // Rayleigh-Ritz: m.K.m / m.D.m in the subspace.
    const Eigen::MatrixXd a = x.transpose() * (kfull * x);
    const Eigen::MatrixXd b = x.transpose() * d.asDiagonal() * x;
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ritz(0.5 * (a + a.transpose()),
                                                                      0.5 * (b + b.transpose()));
    Eigen::Index null = 0;
    while (null < p && ritz.eigenvalues()(null) <= kNullQuotient) ++null;
    if (null == p && p < nd) continue;  // the block may be too small: grow it
    if (null == 0)
      throw NumericalError("static solver: " + std::to_string(n_bad) +
                           " near-zero pivots (d_k <= " + format_number(options.near_zero_pivot) +
                           " K_kk) but no mechanism: the network is too ill-conditioned");
    const Eigen::MatrixXd m = x * ritz.eigenvectors().leftCols(null);
    null_basis = Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ() *
                 Eigen::MatrixXd::Identity(nd, null);
    break;
  }
  kmat = k;
  modes.mechanisms = static_cast<std::size_t>(null_basis.cols());
  // The particles that move in them: a component above 1e-6 of the largest.
  const double big = null_basis.cwiseAbs().maxCoeff();
  std::vector<std::int32_t> where;
  std::vector<std::int32_t> owner_of(n_dofs, -1);
  for (std::size_t pp = 0; pp < n; ++pp) {
    for (int c = 0; c < per; ++c)
      if (dof[pp * per + c] >= 0) owner_of[static_cast<std::size_t>(dof[pp * per + c])] = static_cast<std::int32_t>(pp);
    for (int c = 0; c < ns; ++c)
      if (strain_dof(pp, c) >= 0) owner_of[static_cast<std::size_t>(strain_dof(pp, c))] = static_cast<std::int32_t>(pp);
  }
  for (Eigen::Index i = 0; i < nd; ++i)
    if (null_basis.row(i).cwiseAbs().maxCoeff() > 1e-6 * big) where.push_back(owner_of[static_cast<std::size_t>(i)]);
  std::sort(where.begin(), where.end());
  where.erase(std::unique(where.begin(), where.end()), where.end());
  modes.mechanism_particles = where;
}

Eigen::MatrixXd StaticSolver::Impl::solve_dofs(const Eigen::MatrixXd& rhs) const {
  if (!supernodal.empty()) return supernodal.solve(rhs);
  if (null_basis.cols() == 0) return factor.solve(rhs);
  // Mechanisms: a load that works on one has no equilibrium. By the header's argument none does,
  // up to round-off; 1e-8 |f| is far above that and far below a real load.
  const Eigen::MatrixXd work = null_basis.transpose() * rhs;
  for (Eigen::Index l = 0; l < rhs.cols(); ++l) {
    const double size = rhs.col(l).norm();
    if (work.col(l).norm() > 1e-8 * size)
      throw NumericalError("static solver: load " + std::to_string(l) +
                           " works on a mechanism of the network (|M^T f| / |f| = " +
                           format_number(work.col(l).norm() / size) + "): no equilibrium exists");
  }
  // Projected iterative refinement on K + eps D: on range(K) each sweep contracts the error by
  // ~eps / (lowest physical quotient); the result is K^+ f to round-off (no mechanism component).
  const auto kfull = kmat.selfadjointView<Eigen::Lower>();
  auto project = [&](Eigen::MatrixXd& u) { u -= null_basis * (null_basis.transpose() * u); };
  Eigen::MatrixXd u = factor.solve(rhs);
  project(u);
  for (int sweep = 0; sweep < 30; ++sweep) {
    const Eigen::MatrixXd r = rhs - kfull * u;
    bool converged = true;
    for (Eigen::Index l = 0; l < rhs.cols(); ++l)
      if (r.col(l).norm() > 1e-13 * rhs.col(l).norm()) converged = false;
    if (converged) return u;
    Eigen::MatrixXd du = factor.solve(r);
    project(du);
    u += du;
  }
  throw NumericalError("static solver: the refinement around the network's mechanisms did not "
                       "converge in 30 sweeps (the network is nearly singular beyond them)");
}

void StaticSolver::Impl::known_values(const LinBond& b, const StaticLoad& load,
                                      const std::vector<double>& pux,
                                      const std::vector<double>& puy,
                                      const std::vector<double>& pth, double c[kMaxLocal]) const {
  for (int k = 6; k < kMaxLocal; ++k) c[k] = 0.0;  // strains are never prescribed
  const std::int32_t ends[2] = {b.i, b.j};
  for (int e = 0; e < 2; ++e) {
    const auto p = static_cast<std::size_t>(ends[e]);
    const std::int32_t k = prescribed_index[p];
    c[3 * e] = c[3 * e + 1] = c[3 * e + 2] = 0.0;
    if (k >= 0) {
      c[3 * e] = pux[static_cast<std::size_t>(k)];
      c[3 * e + 1] = puy[static_cast<std::size_t>(k)];
      if (per == 3 && prescribe_rotation) c[3 * e + 2] = pth[static_cast<std::size_t>(k)];
    }
  }
  // The image of j is displaced by u_j + G (img_x Lx, img_y Ly).
  const CellGradient& g = load.gradient;
  c[3] += g.xx * b.sx + g.xy * b.sy;
  c[4] += g.yx * b.sx + g.yy * b.sy;
}

std::vector<StaticSolution> StaticSolver::Impl::solve(const std::vector<StaticLoad>& loads) const {
  const std::size_t m = loads.size();
  const std::size_t np = prescribed.size();
  // Prescribed values per load (affine when not given).
  std::vector<std::vector<double>> pux(m), puy(m), pth(m);
  std::vector<Problem> problems;
  for (std::size_t l = 0; l < m; ++l) {
    const StaticLoad& load = loads[l];
    const CellGradient& g = load.gradient;
    if (load.ux.empty() && load.uy.empty() && load.theta.empty()) {
      pux[l].resize(np);
      puy[l].resize(np);
      pth[l].assign(np, 0.5 * (g.yx - g.xy));
      for (std::size_t k = 0; k < np; ++k) {
        const auto p = static_cast<std::size_t>(prescribed[k]);
        pux[l][k] = g.xx * x0[p] + g.xy * y0[p];
        puy[l][k] = g.yx * x0[p] + g.yy * y0[p];
      }
    } else {
      const bool need_theta = per == 3 && prescribe_rotation;
      if (load.ux.size() != np || load.uy.size() != np || (need_theta && load.theta.size() != np))
        problems.push_back({"loads/" + std::to_string(l), "", "expected " + std::to_string(np) + " prescribed values of ux, uy" + (need_theta ? ", theta" : "") + " (one per prescribed particle)"});
      pux[l] = load.ux;
      puy[l] = load.uy;
      pth[l] = need_theta ? load.theta : std::vector<double>(np, 0.0);
    }
  }
  throw_if_any(problems);

  // Right-hand sides: f = -sum_b P_b^T K_b c_b.
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n_dofs),
                                              static_cast<Eigen::Index>(m));
  const int nl = local_size();
  for (std::size_t bi = 0; bi < bonds.size(); ++bi) {
    const LinBond& b = bonds[bi];
    if (!b.active) continue;
    std::int64_t idx[kMaxLocal];
    local_dofs(b, idx);
    double k[kMaxLocal][kMaxLocal];
    bond_stiffness(bi, k);
    for (std::size_t l = 0; l < m; ++l) {
      double c[kMaxLocal];
      known_values(b, loads[l], pux[l], puy[l], pth[l], c);
      for (int r = 0; r < nl; ++r) {
        if (idx[r] < 0) continue;
        double f = 0;
        for (int q = 0; q < 6; ++q) f += k[r][q] * c[q];  // c[6..]: strains, never known
        rhs(idx[r], static_cast<Eigen::Index>(l)) -= f;
      }
    }
  }
  Eigen::MatrixXd w;
  if (n_dofs > 0) w = solve_dofs(rhs);

  std::vector<StaticSolution> out(m);
  for (std::size_t l = 0; l < m; ++l) {
    StaticSolution& s = out[l];
    const CellGradient& g = loads[l].gradient;
    s.gradient = g;
    s.ux.assign(n, 0.0);
    s.uy.assign(n, 0.0);
    if (per == 3) s.theta.assign(n, 0.0);
    if (ns > 0) s.strain.assign(3 * n, 0.0);
    const double spin = 0.5 * (g.yx - g.xy);
    for (std::size_t p = 0; p < n; ++p) {
      if (removed[p]) continue;
      const std::int32_t k = prescribed_index[p];
      for (int d = 0; d < per; ++d) {
        const std::int64_t i = dof[p * per + d];
        double v = 0;
        if (i >= 0)
          v = w(i, static_cast<Eigen::Index>(l));
        else if (k >= 0)
          v = d == 0 ? pux[l][static_cast<std::size_t>(k)]
                     : d == 1 ? puy[l][static_cast<std::size_t>(k)] : pth[l][static_cast<std::size_t>(k)];
        (d == 0 ? s.ux : d == 1 ? s.uy : s.theta)[p] = v;  // anchor: 0
      }
      for (int k = 0; k < ns; ++k) {
        const double ck = w(strain_dof(p, k), static_cast<Eigen::Index>(l));
        for (std::size_t c = 0; c < 3; ++c) s.strain[3 * p + c] += ck * basis[k][c];
      }
    }
    // Isolated clusters move rigidly (translation, bonds unstressed): a breadth-first walk from
    // the smallest index of each cluster, u_q = u_p -/+ G (img offset) along each bond.
    if (!isolated.empty()) {
      std::vector<std::vector<std::pair<std::int32_t, int>>> adj(n);  // (bond, +1 if p is i)
      for (std::size_t bi = 0; bi < bonds.size(); ++bi) {
        const auto& b = bonds[bi];
        if (removed[static_cast<std::size_t>(b.i)] && removed[static_cast<std::size_t>(b.j)]) {
          adj[static_cast<std::size_t>(b.i)].emplace_back(static_cast<std::int32_t>(bi), 1);
          adj[static_cast<std::size_t>(b.j)].emplace_back(static_cast<std::int32_t>(bi), -1);
        }
      }
      std::vector<std::uint8_t> seen(n, 1);
      for (const std::int32_t p : isolated) seen[static_cast<std::size_t>(p)] = 0;
      for (const std::int32_t root : isolated) {
        if (seen[static_cast<std::size_t>(root)]) continue;
        seen[static_cast<std::size_t>(root)] = 1;
        std::vector<std::int32_t> stack{root};
        while (!stack.empty()) {
          const auto p = static_cast<std::size_t>(stack.back());
          stack.pop_back();
          for (const auto& [bidx, sign] : adj[p]) {
            const auto& b = bonds[static_cast<std::size_t>(bidx)];
            const auto q = static_cast<std::size_t>(sign > 0 ? b.j : b.i);
            if (seen[q]) continue;  // visited, or not isolated (dangling: placed below)
            seen[q] = 1;
            const double sx = g.xx * b.sx + g.xy * b.sy, sy = g.yx * b.sx + g.yy * b.sy;
            // unstressed: u_j + s - u_i = 0
            s.ux[q] = s.ux[p] - sign * sx;
            s.uy[q] = s.uy[p] - sign * sy;
            stack.push_back(static_cast<std::int32_t>(q));
          }
        }
      }
    }
    // Dangling particles, last removed first: each follows the particle its bond tied it to
    // (that one is already known), so that the bond is unstressed. Without a bond: the affine
    // field's motion.
    for (auto it = removal_order.rbegin(); it != removal_order.rend(); ++it) {
      const auto p = static_cast<std::size_t>(it->first);
      if (it->second < 0) {
        s.ux[p] = g.xx * x0[p] + g.xy * y0[p];
        s.uy[p] = g.yx * x0[p] + g.yy * y0[p];
        if (per == 3) s.theta[p] = spin;
        continue;
      }
      const LinBond& b = bonds[static_cast<std::size_t>(it->second)];
      const double sx = g.xx * b.sx + g.xy * b.sy, sy = g.yx * b.sx + g.yy * b.sy;
      const bool p_is_i = static_cast<std::size_t>(b.i) == p;
      const auto q = static_cast<std::size_t>(p_is_i ? b.j : b.i);
      // Relative displacement D = u_j + s - u_i that leaves the bond unstressed: zero for DEM;
      // DDEM: n.D = r_q n.eps_q.n and t.D = r_q t.eps_q.n (eps_p = 0: p carries no force).
      double dx = 0, dy = 0;
      if (ns > 0) {
        const double nx = b.rest.n0x, ny = b.rest.n0y;
        const double* eq = &s.strain[3 * q];
        const double dn = radius[q] * strain_nn(nx, ny, eq);
        const double dt = radius[q] * strain_tn(nx, ny, eq);
        dx = dn * nx - dt * ny;  // t = (-ny, nx)
        dy = dn * ny + dt * nx;
      }
      s.ux[p] = p_is_i ? s.ux[q] + sx - dx : s.ux[q] - sx + dx;
      s.uy[p] = p_is_i ? s.uy[q] + sy - dy : s.uy[q] - sy + dy;
      // slip -a_i theta_i - a_j theta_j = 0 (the translation D took the rest of the slip)
      if (per == 3) {
        const double ap = p_is_i ? b.rest.ai : b.rest.aj, aq = p_is_i ? b.rest.aj : b.rest.ai;
        s.theta[p] = -aq * s.theta[q] / ap;
      }
    }
    // Linear bond forces: generalised forces -K_b q on the bond's six dofs.
    double sxx = 0, syy = 0, sxy = 0;
    if (!periodic) {
      s.rx.assign(np, 0.0);
      s.ry.assign(np, 0.0);
      s.rm.assign(np, 0.0);
    }
    for (std::size_t bi = 0; bi < bonds.size(); ++bi) {
      const LinBond& b = bonds[bi];
      if (!b.active) continue;
      const auto i = static_cast<std::size_t>(b.i), j = static_cast<std::size_t>(b.j);
      const double sx = g.xx * b.sx + g.xy * b.sy, sy = g.yx * b.sx + g.yy * b.sy;
      const double q[6] = {s.ux[i], s.uy[i], per == 3 ? s.theta[i] : 0.0,
                           s.ux[j] + sx, s.uy[j] + sy, per == 3 ? s.theta[j] : 0.0};
      double un = 0, ut = 0;
      for (int k = 0; k < 6; ++k) {
        un += b.g.gn[k] * q[k];
        ut += b.g.gt[k] * q[k];
      }
      if (ns > 0) {
        // Effective stretch and slip: the particle strains move the contact.
        const double ri = radius[i], rj = radius[j];
        const double nx = b.rest.n0x, ny = b.rest.n0y;
        un -= ri * strain_nn(nx, ny, &s.strain[3 * i]) + rj * strain_nn(nx, ny, &s.strain[3 * j]);
        ut -= ri * strain_tn(nx, ny, &s.strain[3 * i]) + rj * strain_tn(nx, ny, &s.strain[3 * j]);
      }
      double f[6];
      for (int k = 0; k < 6; ++k) f[k] = -(kn * un * b.g.gn[k] + kt * ut * b.g.gt[k]);
      // f[0..1]: force on i
      sxx += b.lx * f[0];
      syy += b.ly * f[1];
      sxy += 0.5 * (b.lx * f[1] + b.ly * f[0]);
      if (!periodic) {
        const std::int32_t ki = prescribed_index[i], kj = prescribed_index[j];
        if (ki >= 0) {
          s.rx[static_cast<std::size_t>(ki)] -= f[0];
          s.ry[static_cast<std::size_t>(ki)] -= f[1];
          s.rm[static_cast<std::size_t>(ki)] -= f[2];
        }
        if (kj >= 0) {
          s.rx[static_cast<std::size_t>(kj)] -= f[3];
          s.ry[static_cast<std::size_t>(kj)] -= f[4];
          s.rm[static_cast<std::size_t>(kj)] -= f[5];
        }
      }
    }
    const double scale = 1.0 / (area * thickness);
    s.stress = Stress2{sxx * scale, syy * scale, sxy * scale};
  }
  return out;
}

StaticSolver::StaticSolver(const Sample& sample, const Material& material,
                           const StaticBoundary& boundary, const StaticOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = Clock::now();
  std::vector<Problem> problems = boundary_problems(sample.size(), sample.box, boundary, options);
  for (Problem& p : material_problems(material, false)) problems.push_back(std::move(p));
  throw_if_any(problems);
  impl_->build(System(sample, material), boundary, options, t0);
}

StaticSolver::StaticSolver(const System& system, const StaticBoundary& boundary,
                           const StaticOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = Clock::now();
  throw_if_any(boundary_problems(system.n_particles(), system.box, boundary, options));
  impl_->build(system, boundary, options, t0);
}
StaticSolver::~StaticSolver() = default;
StaticSolver::StaticSolver(StaticSolver&&) noexcept = default;
StaticSolver& StaticSolver::operator=(StaticSolver&&) noexcept = default;

StaticSolution StaticSolver::solve(const StaticLoad& load) const {
  return impl_->solve({load}).front();
}
std::vector<StaticSolution> StaticSolver::solve(const std::vector<StaticLoad>& loads) const {
  return impl_->solve(loads);
}
const ZeroEnergyModes& StaticSolver::modes() const { return impl_->modes; }
std::size_t StaticSolver::n_dofs() const { return impl_->n_dofs; }
int StaticSolver::strain_rank() const { return impl_->ns; }
std::size_t StaticSolver::n_nonzeros_factor() const { return impl_->factor_nnz; }
double StaticSolver::assembly_seconds() const { return impl_->assembly_s; }
double StaticSolver::factorisation_seconds() const { return impl_->factor_s; }
double StaticSolver::ordering_seconds() const { return impl_->ordering_s; }
bool StaticSolver::periodic_mode() const { return impl_->periodic; }

void apply_solution(const StaticSolution& solution, System& system) {
  const std::size_t n = system.n_particles();
  for (std::size_t p = 0; p < n; ++p) {
    system.x[p] = system.x0[p] + solution.ux[p];
    system.y[p] = system.y0[p] + solution.uy[p];
  }
  if (system.has_rotation() && !solution.theta.empty())
    for (std::size_t p = 0; p < n; ++p) {
      system.theta[p] = solution.theta[p];
      rotation_cos_sin_any(solution.theta[p], system.cos_theta[p], system.sin_theta[p]);
    }
  if (system.has_strain() && solution.strain.size() == system.strain.size())
    system.strain = solution.strain;
  system.set_cell(solution.gradient);
}

}  // namespace ddem
