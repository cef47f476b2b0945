#include "solve/stepper.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "solve/strain_condensation.hpp"

namespace ddem {
namespace {

// Before a loop whose iterations are independent (each writes only its own slots): vectorise
// it. GCC's ivdep rather than `omp simd`, which would put the loop body's aggregates (the bond
// law's EndStrains, BondResponse) in per-lane arrays and keep the strain kernels scalar.
// Clang (the sanitizer builds) decides for itself.
#if defined(__clang__)
#define DDEM_IVDEP
#else
#define DDEM_IVDEP _Pragma("GCC ivdep")
#endif

// Finite kinematics' passes (bond_pass_wide, kick_drift_wide: the loops over blocks of bonds
// and the rotations' cos and sin, which vectorise) are compiled twice by GCC on x86-64: for the
// baseline and for x86-64-v4 (AVX-512), the clone picked once at load time where the CPU and
// the OS support it (target_clones; stepper_isa() says which). Without contraction
// (-ffp-contract=off, cmake/ddem_target.cmake) both do the same IEEE operations in the same
// order: the same bits (17-digit snapshots of DEM kt/kn 0 and 0.5 on the 5e4 strip of
// studies/bench/, DDEM block_jacobi kt/kn 0 and 0.5 and equilibrated on the seed strip, one and
// two threads). `ddem bench --quick`, 5e4 discs, one thread, alternate runs on an AVX-512 EPYC:
// +15 to +21 % on the four finite kernels (DEM and DDEM, kt = 0 and kt > 0). Small strain keeps
// the baseline: its fused scalar loop ran up to 17 % slower as a v4 clone. Sanitizer builds
// have one build: the loader runs the clones' resolver before the sanitizer's runtime is up
// (GCC with -fsanitize=thread: a crash at start).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#define DDEM_WIDE __attribute__((target_clones("arch=x86-64-v4", "default")))
#define DDEM_WIDE_ISA "x86-64-v4"
#else
#define DDEM_WIDE
#endif
// A pass's body, inlined into each clone of its caller.
#define DDEM_INLINE inline __attribute__((always_inline))

// Two doubles in one register (the vector extension of GCC and clang): a particle's (x, y) in an
// interleaved array, loaded or stored with one instruction. Its arithmetic is per lane, the
// bits those of the two scalar operations. `ddem run` of the 5e4 strip (studies/bench/
// scene-5e4-kt0.json, its material varied; 6000 steps, one thread, alternate runs against
// separate x and y arrays): forces as pairs +3 % (small strain, kt = 0) to +13 % (finite,
// kt = 0); with small strain's positions as pairs too +24 % (kt = 0) and +13 % (kt > 0). Finite
// kinematics keeps System's x and y (as pairs 4 % slower: its vectorised gathers gain nothing).
// Small strain then gathers the displacements x - x0 as one pair per end instead of x and x0
// (two): on the seed strip tiled 1000 times (682 000 discs, 300 steps) 5.9-6.2e7 -> 7.0-7.7e7
// (kt = 0) and 5.0-5.2e7 -> 5.4-5.8e7 (kt > 0), 5e4 discs within noise; (ux, uy, theta) records
// for kt > 0 were slower (4.0-4.2e7), as were the contact arms formed from the radii.
using Pair = double __attribute__((vector_size(16)));
inline Pair load_pair(const double* p) {
  Pair v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void store_pair(double* p, Pair v) { __builtin_memcpy(p, &v, sizeof v); }

// The equilibrated scheme's balance at every step: relative residual and evaluations allowed.
// 1e-6: on the seed DDEM shear scene (`ddem run studies/seed-wave/ddem-shear.json` with
// time.safety 0.1 to 0.8; finite kinematics, kt/kn 0.5, kn/Ep 5) the leapfrog
// invariant then changes as with 1e-12 (to 0.2 % of its change, at 0.2 and 0.8 dt_cr), while
// one evaluation per step (a single defect correction) leaves it 1.6x (0.2 dt_cr) to 5000x
// (0.1 dt_cr, -3.9e-3) further from its start. Small-strain kinematics: exact at the first.
constexpr double kBalanceTolerance = 1e-6;
constexpr int kBalanceEvaluations = 100;
// The initial balance (equilibrate()): to round-off (or the residual's round-off floor), from
// zero strains and for the block-diagonal preconditioner too, for which conjugate gradients
// need ~sqrt(condition) evaluations per decade.
constexpr double kEquilibrateTolerance = 1e-14;
constexpr int kEquilibrateEvaluations = 20000;
// block_jacobi under finite kinematics: steps between refreshes of its update matrices.
constexpr std::int64_t kRefreshEvery = 16;

// The stepper's threads (StepperOptions::threads > 1). A job of `count` chunks is run by the
// calling thread together with helpers that join whenever the system schedules them: a chunk is
// claimed once (compare-and-swap on a ticket that also names the job), and the caller waits
// only for chunks already claimed. On a machine shared with other work (a descheduled helper)
// the caller carries on alone instead of waiting a whole time slice at a barrier. Which thread
// runs a chunk never changes a result: a chunk's work is the same whoever does it. Helpers
// spin (yielding) while advance() runs and sleep between calls.
// Affinity: the chunks are split into one contiguous range per thread, and thread t claims from
// its own range first (then takes what is left of the others'). A chunk is a block of particles
// and the bonds of their end i (Kernel::build_blocks), so a thread's chunks in one pass touch
// mostly the particles of its chunks in the others: their positions and forces stay in its
// cache instead of moving between cores every step. With one shared ticket, 2 threads gave
// 1.11x on 5e4 discs (DEM, small strain, kt = 0; perf put a third of the time on the stores of
// the kick that the other core then read); with the ranges 1.55x.
class Team {
 public:
  explicit Team(int threads)
      : blocks_(static_cast<std::uint32_t>(threads)), tickets_(new std::atomic<std::uint64_t>[static_cast<std::size_t>(threads)]) {
    for (std::uint32_t b = 0; b < blocks_; ++b) tickets_[b].store(0, std::memory_order_relaxed);
    for (std::uint32_t t = 1; t < blocks_; ++t) helpers_.emplace_back([this, t] { helper(t); });
  }
  ~Team() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    for (auto& h : helpers_) h.join();
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;

  /// Helpers stay awake (spinning) between start() and stop().
  void start() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      awake_ = true;
    }
    wake_.notify_all();
  }
  void stop() {
    const std::lock_guard<std::mutex> lock(mutex_);
    awake_ = false;
  }

  /// Runs job(c) for every chunk c in [0, count) and returns when all have finished.
  void run(std::uint32_t count, const std::function<void(std::uint32_t)>& job) {
    job_ = &job;
    done_.store(0, std::memory_order_relaxed);
    const std::uint32_t id = ++job_id_;
    // The job (its id and chunk count in one word) is published before its tickets: a claim
    // reads both at once and takes only a ticket of that job, so a ticket left from the last job
    // (exhausted, or read before it was reset) never runs a chunk of this one.
    job_state_.store((static_cast<std::uint64_t>(id) << 32) | count, std::memory_order_release);
    for (std::uint32_t b = 0; b < blocks_; ++b)
      tickets_[b].store((static_cast<std::uint64_t>(id) << 32) | first(count, b), std::memory_order_release);
    work(0);
    while (done_.load(std::memory_order_acquire) < count) std::this_thread::yield();
  }

 private:
  std::uint32_t first(std::uint32_t count, std::uint32_t block) const {
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(count) * block / blocks_);
  }
  // Claims and runs chunks of the current job, thread `self`'s block first; false if none.
  bool work(std::uint32_t self) {
    bool any = false;
    for (std::uint32_t k = 0; k < blocks_; ++k)
      while (claim((self + k) % blocks_)) any = true;
    return any;
  }
  // Claims and runs one chunk of block b of the current job; false when none is left.
  bool claim(std::uint32_t b) {
    const std::uint64_t job = job_state_.load(std::memory_order_acquire);
    const auto id = static_cast<std::uint32_t>(job >> 32), end = first(static_cast<std::uint32_t>(job), b + 1);
    std::uint64_t t = tickets_[b].load(std::memory_order_acquire);
    for (;;) {
      if (static_cast<std::uint32_t>(t >> 32) != id) return false;  // not this job's (yet)
      const auto chunk = static_cast<std::uint32_t>(t);
      if (chunk >= end) return false;
      if (tickets_[b].compare_exchange_weak(t, t + 1, std::memory_order_acq_rel)) {
        (*job_)(chunk);
        done_.fetch_add(1, std::memory_order_release);
        return true;
      }
    }
  }
  void helper(std::uint32_t self) {
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return awake_ || quit_; });
        if (quit_) return;
      }
      for (int idle = 0; idle < 1000; ++idle)  // then back to the lock, to check for sleep
        if (work(self)) idle = 0;
        else std::this_thread::yield();
    }
  }

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool awake_ = false, quit_ = false;
  const std::uint32_t blocks_;  ///< one per thread
  // job_state_ = (job id << 32) | chunk count; tickets_[b] = (job id << 32) | next chunk of
  // block b. job_ is written before job_state_'s release store, the tickets after it; a claim
  // reads job_ only after its successful exchange on a ticket of the job it read, which cannot
  // change until that job is done.
  std::unique_ptr<std::atomic<std::uint64_t>[]> tickets_;
  std::atomic<std::uint64_t> job_state_{0};
  std::atomic<std::uint32_t> done_{0};
  std::uint32_t job_id_ = 0;
  const std::function<void(std::uint32_t)>* job_ = nullptr;
};

template <bool kSmall, bool kRotation, bool kStrain, bool kDamping>
class Kernel final : public Stepper {
  /// Bonds per block of the finite-kinematics pass: its slots (7 arrays, 14 KiB) stay in L1.
  static constexpr std::size_t kBondBlock = 256;
  // The bond responses of a block of bonds, one slot per bond and quantity (structure of
  // arrays), on the stack of the pass that fills them (each thread has its own); the arrays a
  // kernel does not use stay untouched.
  struct alignas(64) BlockBuffer {
    double v[7][kBondBlock];
  };
  // Restrict views of a BlockBuffer's arrays: a bond's response put into its slot, and got back
  // (the parts the particles receive).
  struct BondSlots {
    double* __restrict fx;  ///< force on i
    double* __restrict fy;
    double* __restrict mi;  ///< rotation: moments on i and j
    double* __restrict mj;
    double* __restrict d0;  ///< DDEM: stress dyad (physics/bond_law.hpp)
    double* __restrict d1;
    double* __restrict d2;
    explicit BondSlots(BlockBuffer& b)
        : fx(b.v[0]), fy(b.v[1]), mi(b.v[2]), mj(b.v[3]), d0(b.v[4]), d1(b.v[5]), d2(b.v[6]) {}
    void put(std::size_t k, const BondResponse& f) {
      fx[k] = f.fx;
      fy[k] = f.fy;
      if constexpr (kRotation) {
        mi[k] = f.mi;
        mj[k] = f.mj;
      }
      if constexpr (kStrain) {
        d0[k] = f.dyad[0];
        d1[k] = f.dyad[1];
        d2[k] = f.dyad[2];
      }
    }
    BondResponse get(std::size_t k) const {
      BondResponse f;
      f.fx = fx[k];
      f.fy = fy[k];
      if constexpr (kRotation) {
        f.mi = mi[k];
        f.mj = mj[k];
      }
      if constexpr (kStrain) {
        f.dyad[0] = d0[k];
        f.dyad[1] = d1[k];
        f.dyad[2] = d2[k];
      }
      return f;
    }
  };

  /// A particle's sums: force, moment, stress (bond_loop's incoming bonds).
  struct Sums {
    double fx = 0, fy = 0, m = 0;
    double t[3] = {0, 0, 0};
  };

 public:
  Kernel(System& s, const StepperOptions& o, const Features& f) : s_(s), opt_(o), features_(f) {
    if constexpr (kStrain) {
      if (s_.strain_scheme == StrainScheme::equilibrated)
        condensation_ = std::make_unique<StrainCondensation>(s_);
      if constexpr (!kSmall) current_self_ = s_.strain_scheme == StrainScheme::block_jacobi;
    }
    if (current_self_) self_sum_.resize(6 * s_.n_particles());
    if constexpr (kRotation != kSmall) {  // small strain with rotation reads System::rest
      rest_x_.resize(s_.n_bonds());
      rest_y_.resize(s_.n_bonds());
      for (std::size_t b = 0; b < s_.n_bonds(); ++b) {
        rest_x_[b] = s_.rest[b].n0x;
        rest_y_[b] = s_.rest[b].n0y;
      }
    }
    if constexpr (kSmall) u_.resize(2 * s_.n_particles());
    if constexpr (kStrain) re_.resize(3 * s_.n_particles());
    // The equilibrated scheme's solve is serial: it keeps the one-thread path.
    if (opt_.threads > 1 && !condensation_) {
      build_blocks();
      team_ = std::make_unique<Team>(opt_.threads);
    }
  }

  std::string kernel() const override {
    std::string name = kRotation ? "translation+rotation" : "translation";
    if (kSmall) name = "small_strain:" + name;
    if (kStrain) name += "+strain";
    if (kDamping) name += "+local_damping";
    return name;
  }
  const Features& features() const override { return features_; }
  std::size_t own_bytes() const override {
    const auto b = [](const auto& v) { return v.size() * sizeof(v[0]); };
    return b(self_sum_) + b(first_particle_) + b(first_bond_) + b(incoming_offset_) +
           b(incoming_) + b(rest_x_) + b(rest_y_) + b(u_) + b(re_) +
           (condensation_ ? condensation_->bytes() : 0);
  }

  void compute_forces() override {
    if (opt_.cell_motion) s_.set_cell(opt_.cell_motion(s_.time));
    const std::size_t n = s_.n_particles();
    std::fill(s_.f.begin(), s_.f.end(), 0.0);
    if constexpr (kRotation)
      for (std::size_t i = 0; i < n; ++i) s_.torque[i] = 0.0;
    if constexpr (kStrain) std::fill(s_.tau.begin(), s_.tau.end(), 0.0);
    if constexpr (kSmall) displacements(0, n);  // else written by the kick
    if constexpr (kStrain) scaled_strains(0, n);
    bond_loop<false>(0, s_.n_bonds(), 0, n);
    if constexpr (kStrain) scale_stress_sums(0, n);
  }

  void advance(std::int64_t steps) override {
    if (team_) return advance_threads(steps);
    for (std::int64_t k = 0; k < steps; ++k) {
      if (opt_.drive) opt_.drive(s_, s_.time + 0.5 * s_.dt);
      kick_drift(0, s_.n_particles());
      next_clock();
      bond_loop<false>(0, s_.n_bonds(), 0, s_.n_particles());
      if constexpr (kStrain) {
        if (condensation_) {
          // Balance the strains at x_{n+1}, with the forces of the balanced state: the step
          // integrates the condensed conservative system (solve/strain_condensation.hpp).
          scale_stress_sums(0, s_.n_particles());
          condensation_->balance(s_, [this] { compute_forces(); }, kBalanceTolerance,
                                 kBalanceEvaluations);
        } else {
          if (refresh_now()) current_update_matrices(0, s_.n_particles());
          // From the forces of the previous strains: lagged by a step.
          update_strains(0, s_.n_particles());
        }
      }
    }
  }

  double equilibrate() override {
    if constexpr (kStrain) {
      // The equilibrated scheme balances with its factor; the others need no factor of their
      // own, and a block-diagonal preconditioner converges for them (plain block-Jacobi sweeps
      // diverge where the coupling between particles is strong, e.g. kn/Ep 1000).
      std::unique_ptr<StrainCondensation> diagonal;
      if (!condensation_)
        diagonal = std::make_unique<StrainCondensation>(s_, StrainCondensation::Preconditioner::block_diagonal);
      StrainCondensation& c = condensation_ ? *condensation_ : *diagonal;
      compute_forces();
      c.balance(s_, [this] { compute_forces(); }, kEquilibrateTolerance, kEquilibrateEvaluations);
      return c.residual(s_);
    }
    return -1;
  }

 private:
  // Small strain: u_ = x - x0 of the particles [p0, p1).
  void displacements(std::size_t p0, std::size_t p1) {
    for (std::size_t i = p0; i < p1; ++i) {
      u_[2 * i] = s_.x[i] - s_.x0[i];
      u_[2 * i + 1] = s_.y[i] - s_.y0[i];
    }
  }
  static double damped(double f, double v, double alpha) {
    // Cundall local damping: a force of magnitude alpha |f| opposing the velocity.
    return f - alpha * std::abs(f) * ((v > 0) - (v < 0));
  }

  void next_clock() {
    ++s_.step;
    s_.time = static_cast<double>(s_.step) * s_.dt;
    if (opt_.cell_motion) s_.set_cell(opt_.cell_motion(s_.time));
  }

  // Threads (StepperOptions::threads > 1): the particles are split into blocks of consecutive
  // indices, and block c's bond pass (one job, whichever thread runs it) takes the bonds whose
  // end i lies in it, a range of bonds as they are sorted by i. Each block writes the sums of
  // its own particles only. A bond whose end j lies in a later block (a crossing bond) is
  // evaluated by both blocks: by its own for end i, and by j's, which starts its particles' sums
  // from these incoming bonds before its own pass. With i <= j, the bonds a particle receives
  // from earlier blocks precede its own block's in bond order, so every particle gets the same
  // additions in the same order as in the one-thread pass: bit-identical for any thread count,
  // with no atomics and no reduction order. Positions, rotations and strains are only read
  // during the pass; the kick and the strain update run in a pass of their own.
  // The blocks are ~2048 particles, at least one per thread and at most 64 (the results do not
  // depend on their number). If the bonds are not sorted by i with i <= j (System accepts any
  // order; a checked sample has it), one block takes everything.
  void build_blocks() {
    const std::size_t n = s_.n_particles(), nb = s_.n_bonds();
    const std::int32_t* bi = s_.bi.data();
    const std::int32_t* bj = s_.bj.data();
    bool sorted = true;
    for (std::size_t b = 0; b < nb; ++b)
      sorted = sorted && bi[b] <= bj[b] && (b == 0 || bi[b - 1] <= bi[b]);
    const std::size_t blocks =
        std::min<std::size_t>(std::max<std::size_t>(n / 2048, static_cast<std::size_t>(opt_.threads)), 64);
    const auto count = sorted ? static_cast<std::uint32_t>(blocks) : 1u;
    first_particle_.resize(count + 1);
    first_bond_.resize(count + 1);
    for (std::uint32_t c = 0; c <= count; ++c) {
      first_particle_[c] = part(n, c, count);
      first_bond_[c] = static_cast<std::size_t>(
          std::lower_bound(bi, bi + nb, static_cast<std::int32_t>(first_particle_[c])) - bi);
    }  // first_bond_[count] = nb: every bi < n
    // Incoming bonds of every particle, in ascending bond order.
    incoming_offset_.assign(n + 1, 0);
    const auto crossing = [&](std::uint32_t c, std::size_t b) {
      return static_cast<std::size_t>(bj[b]) >= first_particle_[c + 1];
    };
    for (std::uint32_t c = 0; c < count; ++c)
      for (std::size_t b = first_bond_[c]; b < first_bond_[c + 1]; ++b)
        if (crossing(c, b)) ++incoming_offset_[static_cast<std::size_t>(bj[b]) + 1];
    for (std::size_t p = 0; p < n; ++p) incoming_offset_[p + 1] += incoming_offset_[p];
    incoming_.resize(static_cast<std::size_t>(incoming_offset_[n]));
    std::vector<std::int32_t> next(incoming_offset_.begin(), incoming_offset_.end() - 1);
    for (std::uint32_t c = 0; c < count; ++c)
      for (std::size_t b = first_bond_[c]; b < first_bond_[c + 1]; ++b)
        if (crossing(c, b)) {
          const auto j = static_cast<std::size_t>(bj[b]);
          incoming_[static_cast<std::size_t>(next[j]++)] = static_cast<std::int32_t>(b);
        }
  }
  // block_jacobi under finite kinematics: its update matrices (physics/ddem.hpp) from the
  // self-stiffness B_i at the current bond directions, for the particles in [p0, p1), before
  // their update. With B_i of the rest directions the lagged map lost its stability at large
  // amplitudes and stiff coupling (1.3 % shear pulses on random strips at kn/Ep 1000, or kt/kn
  // 100: results/stability/extreme-cases.csv, study ddem-strip-waves). Directions computed here
  // as the bond law does (the same bits).
  // Every kRefreshEvery steps, as the bonds turn little within them: `ddem bench
  // --strain-schemes` measured +10 % on block_jacobi's step this way and 2.7x with a refresh
  // at every step; on the kt/kn 0, kn/Ep 1000 strip both are bounded (tests/solve/
  // test_ddem_dynamics.cpp). Where the coupling is stiffer (kt/Ep >= 9e3) neither kept the
  // undamped update bounded; the damping (kBlockJacobiDamping, physics/ddem.hpp) does, and it
  // tolerates B_i that far (1 - w) from the current one, not the rest directions' (with those,
  // damped: x = NaN within 7e3 steps on the kt/kn 0 to 100, kn/Ep 1000 strips).
  // The bond pass of a refresh step adds every bond's bond_self_stiffness at its current
  // direction (from the pass's own geometry: once per bond, not once per end) to the sums of
  // its two ends (self_sum_), in bond order as the forces, so the same sums whichever thread
  // runs which particles; current_update_matrices forms B_i and the update from them after the
  // pass. Before, each end computed its bond's geometry and part from incidence lists: perf
  // (`perf record` of `ddem run` of the 5e4-disc bench strip as DDEM, finite, kt = 0) put 17 % of
  // the step there. DEM / DDEM step, block_jacobi at 5e4 discs, finite kinematics, on a loaded
  // VM: `ddem bench --strain-schemes --seconds 1`, one run each, 3.94 -> 3.26 (kt = 0) and 3.16
  // -> 2.91 (kt/kn 0.5) (its small-strain rows, whose step this does not change, moved 3.97 ->
  // 3.19 and 2.70 -> 2.56 in the same runs: the noise).
  bool refresh_now() const { return current_self_ && s_.step % kRefreshEvery == 0; }
  void current_update_matrices(std::size_t p0, std::size_t p1) {
    for (std::size_t p = p0; p < p1; ++p) {
      const double area = s_.particle_area(p);
      const Mat3 self = self_stiffness_matrix(s_.r[p] * s_.r[p] / area, &self_sum_[6 * p]);
      s_.strain_updates[p] = strain_update(StrainScheme::block_jacobi, s_.compliance, self, area, 0.0);
    }
  }

  // Start of part t of `count` items split into `parts`.
  static std::size_t part(std::size_t count, std::uint32_t t, std::uint32_t parts) {
    return count * t / parts;
  }

  // Per step: the bond pass of every block (build_blocks), then the particle pass, which
  // updates the strains and does the next step's kick and drift (its particles' forces are
  // final) unless a drive must run between. The clock and the drive run on the calling thread
  // between passes.
  void advance_threads(std::int64_t steps) {
    const auto blocks = static_cast<std::uint32_t>(first_particle_.size() - 1);
    bool fused = false;
    const std::function<void(std::uint32_t)> kick = [&](std::uint32_t c) {
      kick_drift(first_particle_[c], first_particle_[c + 1]);
    };
    const std::function<void(std::uint32_t)> bonds = [&](std::uint32_t c) {
      const std::size_t p0 = first_particle_[c], p1 = first_particle_[c + 1];
      bond_loop<true>(first_bond_[c], first_bond_[c + 1], p0, p1);
    };
    const std::function<void(std::uint32_t)> particles = [&](std::uint32_t c) {
      const std::size_t p0 = first_particle_[c], p1 = first_particle_[c + 1];
      if constexpr (kStrain) {
        if (refresh_now()) current_update_matrices(p0, p1);  // sums complete: all bonds jobs ran
        update_strains(p0, p1);
      }
      if (fused) kick_drift(p0, p1);
    };
    team_->start();
    for (std::int64_t k = 0; k < steps; ++k) {
      if (opt_.drive) opt_.drive(s_, s_.time + 0.5 * s_.dt);
      if (k == 0 || opt_.drive) team_->run(blocks, kick);
      next_clock();
      team_->run(blocks, bonds);
      fused = !opt_.drive && k + 1 < steps;
      if (kStrain || fused) team_->run(blocks, particles);
    }
    team_->stop();
  }

  // DDEM: the bond pass adds each bond's dyad at both ends (tau is then the sum of dyads), and
  // each particle's sum is multiplied by its radius once after the pass (System::tau: r sym(n (x)
  // c) per bond): one product per particle instead of three per bond end and no radius gather.
  // After a bond pass, before anything reads tau: compute_forces() here, advance() in
  // update_strains or here. With re_ (scaled_strains) and the law on S = r_i e_i + r_j e_j
  // (EndStrains): DEM step over block_jacobi step at 5e4 discs, `ddem bench --strain-schemes
  // --seconds 1` (ratios within one run, a loaded VM; one run of each binary, about +-15 %),
  // before -> after: 4.92 -> 3.94 (finite, kt = 0), 2.83 -> 3.16 (finite, kt/kn 0.5), 4.89 ->
  // 3.97 (small strain, kt = 0), 3.66 -> 2.70 (small strain, kt/kn 0.5). The rounding of the
  // strain terms and the stress sums changes (round-off), not the model.
  static void scale_stress_sum(double* tau, double r) {
    tau[0] *= r;
    tau[1] *= r;
    tau[2] *= r;
  }
  void scale_stress_sums(std::size_t p0, std::size_t p1) {
    for (std::size_t i = p0; i < p1; ++i) scale_stress_sum(s_.tau.data() + 3 * i, s_.r[i]);
  }
  // DDEM: re_ = r e of the particles [p0, p1), what the bond law takes (EndStrains::of_scaled),
  // from System::strain before every bond pass (by the kick, or by compute_forces), so that
  // strains set between calls (the equilibrated scheme's balance, a test's rescaling) are
  // always the ones the pass sees.
  void scaled_strains(std::size_t p0, std::size_t p1) {
    const double* e = s_.strain.data();
    const double* rad = s_.r.data();
    double* a = re_.data();
    for (std::size_t i = p0; i < p1; ++i) {
      a[3 * i] = rad[i] * e[3 * i];
      a[3 * i + 1] = rad[i] * e[3 * i + 1];
      a[3 * i + 2] = rad[i] * e[3 * i + 2];
    }
  }
  // eps <- M (tau + X eps) + c eps for the particles [p0, p1) (apply_strain_update), right after
  // a bond pass, whose sums of dyads become the stress sums first (scale_stress_sums).
  void update_strains(std::size_t p0, std::size_t p1) {
    if constexpr (kStrain) {
      double* e = s_.strain.data();
      double* tau = s_.tau.data();
      const double* rad = s_.r.data();
      const StrainUpdate* u = s_.strain_updates.data();
      const double c = s_.strain_carry;
      for (std::size_t i = p0; i < p1; ++i) {
        scale_stress_sum(tau + 3 * i, rad[i]);
        apply_strain_update(u[i], c, tau + 3 * i, e + 3 * i);
      }
    }
  }

  // cos and sin of the rotations in [p0, p1), for the finite law's rotated rest directions: in
  // loops of their own, over restrict pointers, so that they vectorise.
  DDEM_INLINE static void rotate_rest_directions(std::size_t p0, std::size_t p1,
                                                 const double* __restrict th, double* __restrict c,
                                                 double* __restrict sn) {
    for (std::size_t i = p0; i < p1; ++i) rotation_cos_sin(th[i], c[i], sn[i]);
    int outside = 0;  // an integer OR reduction keeps the loop vectorisable
    for (std::size_t i = p0; i < p1; ++i) outside |= std::abs(th[i]) > kRotationCosSinRange;
    if (outside)  // never in an elastic run; kept exact all the same
      for (std::size_t i = p0; i < p1; ++i) rotation_cos_sin_any(th[i], c[i], sn[i]);
  }

  // v += dt f / m; x += dt v; then f = 0 ready for the bond loop (one pass over the particles
  // [p0, p1)).
  void kick_drift(std::size_t p0, std::size_t p1) {
    if constexpr (kSmall)
      kick_drift_pass(p0, p1);
    else
      kick_drift_wide(p0, p1);
  }
  DDEM_WIDE void kick_drift_wide(std::size_t p0, std::size_t p1) { kick_drift_pass(p0, p1); }
  DDEM_INLINE void kick_drift_pass(std::size_t p0, std::size_t p1) {
    const double dt = s_.dt;
    double* x = s_.x.data();
    double* y = s_.y.data();
    double* vx = s_.vx.data();
    double* vy = s_.vy.data();
    double* __restrict force = s_.f.data();
    const double* im = s_.inv_mass.data();
    const double alpha = opt_.local_damping;
    [[maybe_unused]] const double* x0 = s_.x0.data();
    [[maybe_unused]] const double* y0 = s_.y0.data();
    [[maybe_unused]] double* __restrict u = u_.data();
    for (std::size_t i = p0; i < p1; ++i) {
      double gx = force[2 * i], gy = force[2 * i + 1];
      if constexpr (kDamping) {
        gx = damped(gx, vx[i], alpha);
        gy = damped(gy, vy[i], alpha);
      }
      vx[i] += dt * gx * im[i];
      vy[i] += dt * gy * im[i];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
      force[2 * i] = 0.0;
      force[2 * i + 1] = 0.0;
      if constexpr (kSmall) {  // the bond loop's displacements
        u[2 * i] = x[i] - x0[i];
        u[2 * i + 1] = y[i] - y0[i];
      }
    }
    if constexpr (kStrain) {
      std::fill(s_.tau.begin() + 3 * p0, s_.tau.begin() + 3 * p1, 0.0);
      scaled_strains(p0, p1);
    }
    if constexpr (kRotation) {
      double* th = s_.theta.data();
      double* om = s_.omega.data();
      double* tq = s_.torque.data();
      double* c = s_.cos_theta.data();
      double* sn = s_.sin_theta.data();
      const double* ii = s_.inv_inertia.data();
      for (std::size_t i = p0; i < p1; ++i) {
        double g = tq[i];
        if constexpr (kDamping) g = damped(g, om[i], alpha);
        om[i] += dt * g * ii[i];
        th[i] += dt * om[i];
        tq[i] = 0.0;
      }
      if constexpr (!kSmall) rotate_rest_directions(p0, p1, th, c, sn);
    }
  }

  // The bond pass over [b0, b1). Finite kinematics: per block of bonds, a loop computes the
  // responses into the block's slots (structure of arrays; an iteration writes only its own
  // bond's slots, so the loop vectorises, the square root and division of the bond's length
  // included; with rotations or strains the geometry has a loop of its own before the law's),
  // then a last loop adds them to the particles in bond order. Small strain has no
  // square root: one fused loop, scalar, is faster there. Either way each particle receives the
  // same additions in the same order. The bonds [b0, b1) are those of the particles [p0, p1)
  // at end i; the pass adds to no other particle's sums. Threads (build_blocks): first the
  // particles' sums are set from their incoming bonds.
  template <bool kBlock>
  void bond_loop(std::size_t b0, std::size_t b1, std::size_t p0, std::size_t p1) {
    if constexpr (kSmall)
      bond_pass<kBlock>(b0, b1, p0, p1);
    else
      bond_pass_wide<kBlock>(b0, b1, p0, p1);
  }
  template <bool kBlock>
  DDEM_WIDE void bond_pass_wide(std::size_t b0, std::size_t b1, std::size_t p0, std::size_t p1) {
    bond_pass<kBlock>(b0, b1, p0, p1);
  }
  template <bool kBlock>
  DDEM_INLINE void bond_pass(std::size_t b0, std::size_t b1, std::size_t p0, std::size_t p1) {
    // Every array through a local restrict pointer: the compiler need not reload the System's
    // vectors after each store.
    const std::int32_t* __restrict bi = s_.bi.data();
    const std::int32_t* __restrict bj = s_.bj.data();
    const std::int8_t* __restrict ix = s_.img_x.data();
    const std::int8_t* __restrict iy = s_.img_y.data();
    const double* __restrict r0 = s_.r0.data();
    const double* __restrict x = s_.x.data();
    const double* __restrict y = s_.y.data();
    double* __restrict force = s_.f.data();  // (fx, fy) pairs
    const double a1x = s_.a1x, a1y = s_.a1y, a2x = s_.a2x, a2y = s_.a2y;
    const double kn = s_.kn, kt = s_.kt;
    [[maybe_unused]] const TangentialRest* __restrict rest = s_.rest.data();
    [[maybe_unused]] const double* __restrict ct = s_.cos_theta.data();
    [[maybe_unused]] const double* __restrict sn = s_.sin_theta.data();
    [[maybe_unused]] double* __restrict tq = s_.torque.data();
    [[maybe_unused]] const double* __restrict re = re_.data();
    // block_jacobi, finite kinematics: a refresh step sums the bonds' parts of B_i per particle.
    [[maybe_unused]] const bool refresh = refresh_now();
    [[maybe_unused]] double* __restrict self = self_sum_.data();
    [[maybe_unused]] const auto add_self = [&](std::int32_t p, const double* k) {
      for (std::size_t c = 0; c < 6; ++c) self[6 * static_cast<std::size_t>(p) + c] += k[c];
    };
    [[maybe_unused]] double* __restrict tau = s_.tau.data();
    [[maybe_unused]] const double* __restrict rad = s_.r.data();
    [[maybe_unused]] const double* __restrict u = u_.data();
    [[maybe_unused]] const double* __restrict th = s_.theta.data();
    // Image displacement of the periodic cell: (I + G) L - L.
    [[maybe_unused]] const double g1x = a1x - s_.box.lx(), g2y = a2y - s_.box.ly();

    [[maybe_unused]] const auto end_strains = [&](std::size_t b) {
      return kStrain ? EndStrains::of_scaled(re, bi[b], bj[b]) : EndStrains{};
    };
    // Finite kinematics: bond b's current geometry, and its law from it.
    [[maybe_unused]] const auto geometry = [&](std::size_t b) {
      const std::int32_t i = bi[b], j = bj[b];
      return bond_geometry(x[j] - x[i] + ix[b] * a1x + iy[b] * a2x,
                           y[j] - y[i] + ix[b] * a1y + iy[b] * a2y);
    };
    // Finite kinematics with rotation: the rest directions from the kernel's own two streams
    // and the contact arms formed again from the radii as System forms them (the same values):
    // 16 bytes per bond instead of TangentialRest's 32.
    [[maybe_unused]] const double* __restrict n0x = rest_x_.data();
    [[maybe_unused]] const double* __restrict n0y = rest_y_.data();
    [[maybe_unused]] const auto finite_rest = [&](std::size_t b, std::int32_t i, std::int32_t j) {
      return TangentialRest{n0x[b], n0y[b], contact_arm_i(rad[i], rad[j], r0[b]),
                            contact_arm_j(rad[i], rad[j], r0[b])};
    };
    [[maybe_unused]] const auto response_at = [&](std::size_t b, const BondGeometry& g,
                                                  const EndStrains& st) {
      const std::int32_t i = bi[b], j = bj[b];
      if constexpr (kRotation)
        return bond_tangential_at<kStrain>(g, r0[b], kn, kt, finite_rest(b, i, j), ct[i], sn[i],
                                           ct[j], sn[j], st);
      else
        return bond_normal_at<kStrain>(g, r0[b], kn, st);
    };
    const auto response = [&](std::size_t b) {
      const std::int32_t i = bi[b], j = bj[b];
      const EndStrains st = end_strains(b);
      if constexpr (kSmall) {
        // System::relative_displacement's operations, on (ux, uy) pairs.
        const double kx = ix[b], ky = iy[b];  // image counts
        const Pair d = load_pair(u + 2 * j) - load_pair(u + 2 * i) + kx * Pair{g1x, a1y} +
                       ky * Pair{a2x, g2y};
        const double dux = d[0], duy = d[1];
        if constexpr (kRotation)
          return bond_small_strain<true, kStrain>(dux, duy, kn, kt, rest[b], th[i], th[j], st);
        else
          return bond_small_strain<false, kStrain>(dux, duy, kn, kt,
                                                   TangentialRest{n0x[b], n0y[b], 0.0, 0.0}, 0.0,
                                                   0.0, st);
      } else {
        return response_at(b, geometry(b), st);
      }
    };
    // Bond b's response to the particles (end j only if it lies in [p0, p1)).
    const auto add = [&](std::size_t b, const BondResponse& f) {
      const std::int32_t i = bi[b], j = bj[b];
      store_pair(force + 2 * i, load_pair(force + 2 * i) + Pair{f.fx, f.fy});
      if constexpr (kRotation) tq[i] += f.mi;
      // Particle stress sums: both ends add r sym(n (x) c) (s_j = -r_j n, c_j = -c_i), the
      // factor r after the pass (scale_stress_sums).
      if constexpr (kStrain) add_dyad(tau + 3 * i, f.dyad);
      if (kBlock && static_cast<std::size_t>(j) >= p1) return;  // crossing: j's block adds it
      store_pair(force + 2 * j, load_pair(force + 2 * j) - Pair{f.fx, f.fy});
      if constexpr (kRotation) tq[j] += f.mj;
      if constexpr (kStrain) add_dyad(tau + 3 * j, f.dyad);
    };

    if constexpr (kStrain && !kSmall)
      if (refresh) std::fill(self_sum_.begin() + 6 * p0, self_sum_.begin() + 6 * p1, 0.0);
    if constexpr (kBlock) {
      const std::int32_t* __restrict off = incoming_offset_.data();
      const std::int32_t* __restrict in = incoming_.data();
      for (std::size_t p = p0; p < p1; ++p) {
        Sums sum;
        for (std::int32_t k = off[p]; k < off[p + 1]; ++k) {  // end j: f_j = -f_i
          const auto b = static_cast<std::size_t>(in[k]);
          const BondResponse f = response(b);
          sum.fx -= f.fx;
          sum.fy -= f.fy;
          if constexpr (kRotation) sum.m += f.mj;
          if constexpr (kStrain) add_dyad(sum.t, f.dyad);
          if constexpr (kStrain && !kSmall)
            if (refresh) {
              double kb[6];
              const BondGeometry g = geometry(b);
              bond_self_stiffness(g.nx, g.ny, kn, kt, kb);
              add_self(static_cast<std::int32_t>(p), kb);
            }
        }
        force[2 * p] = sum.fx;
        force[2 * p + 1] = sum.fy;
        if constexpr (kRotation) tq[p] = sum.m;
        if constexpr (kStrain) {
          tau[3 * p] = sum.t[0];
          tau[3 * p + 1] = sum.t[1];
          tau[3 * p + 2] = sum.t[2];
        }
      }
    }
    if constexpr (kSmall) {
      for (std::size_t b = b0; b < b1; ++b) add(b, response(b));
    } else {
      BlockBuffer buffer;
      BondSlots o(buffer);
      for (std::size_t lo = b0; lo < b1; lo += kBondBlock) {
        const std::size_t hi = std::min(lo + kBondBlock, b1);
        if constexpr (kRotation || kStrain) {
          // The geometry first, into slots that the bond law's pass then overwrites: in one
          // loop the law spilled most of its registers (SSE2 has 16); the two passes gave +22 %
          // (DEM, kt > 0), +20 % (DDEM, kt = 0) and +40 % (DDEM, kt > 0) at 5e4 discs on one
          // thread (`ddem bench --quick`, alternate runs), the same bits. DEM at kt = 0 keeps
          // one loop (within noise there, not faster).
          DDEM_IVDEP
          for (std::size_t b = lo; b < hi; ++b) {
            const BondGeometry g = geometry(b);
            o.mi[b - lo] = g.len;
            o.mj[b - lo] = g.inv_len;
            o.fx[b - lo] = g.nx;
            o.fy[b - lo] = g.ny;
          }
          if constexpr (kStrain)
            if (refresh)
              for (std::size_t b = lo; b < hi; ++b) {
                double kb[6];
                bond_self_stiffness(o.fx[b - lo], o.fy[b - lo], kn, kt, kb);
                add_self(bi[b], kb);
                if (!kBlock || static_cast<std::size_t>(bj[b]) < p1) add_self(bj[b], kb);  // else j's block
              }
          DDEM_IVDEP
          for (std::size_t b = lo; b < hi; ++b) {
            const std::size_t k = b - lo;
            o.put(k, response_at(b, BondGeometry{o.mi[k], o.mj[k], o.fx[k], o.fy[k]}, end_strains(b)));
          }
        } else {
          DDEM_IVDEP
          for (std::size_t b = lo; b < hi; ++b) o.put(b - lo, response(b));
        }
        for (std::size_t b = lo; b < hi; ++b) add(b, o.get(b - lo));
      }
    }
  }

  System& s_;
  StepperOptions opt_;
  Features features_;
  std::unique_ptr<StrainCondensation> condensation_;  ///< equilibrated scheme only
  // Threads (build_blocks): block c holds particles [first_particle_[c], first_particle_[c + 1])
  // and bonds [first_bond_[c], first_bond_[c + 1]); particle p's incoming bonds are
  // incoming_[incoming_offset_[p], incoming_offset_[p + 1]).
  std::vector<std::size_t> first_particle_, first_bond_;
  std::vector<std::int32_t> incoming_offset_, incoming_;
  bool current_self_ = false;            ///< block_jacobi, finite kinematics (current_update_matrices)
  std::vector<double> self_sum_;         ///< its particles' sums of bond_self_stiffness, 6 each (refresh steps)
  std::vector<double> rest_x_, rest_y_;  ///< System::rest's n0: finite with rotation, small strain without
  // Small strain: the displacements x - x0 interleaved, (ux, uy) of particle i at 2i, the bond
  // loop's gathers (one load per end). Written by the kick beside System::x, y (and by
  // compute_forces from them).
  std::vector<double> u_;
  std::vector<double> re_;  ///< DDEM: r e, 3 per particle (scaled_strains)
  std::unique_ptr<Team> team_;
};

// Dispatch, once per stepper: one branch per compiled axis.
template <bool kSmall, bool kRotation, bool kStrain>
std::unique_ptr<Stepper> pick_damping(System& s, const StepperOptions& o, const Features& f) {
  if (f.local_damping) return std::make_unique<Kernel<kSmall, kRotation, kStrain, true>>(s, o, f);
  return std::make_unique<Kernel<kSmall, kRotation, kStrain, false>>(s, o, f);
}
template <bool kSmall, bool kRotation>
std::unique_ptr<Stepper> pick_strain(System& s, const StepperOptions& o, const Features& f) {
  if (f.strain) return pick_damping<kSmall, kRotation, true>(s, o, f);
  return pick_damping<kSmall, kRotation, false>(s, o, f);
}
template <bool kSmall>
std::unique_ptr<Stepper> pick_rotation(System& s, const StepperOptions& o, const Features& f) {
  if (f.rotation) return pick_strain<kSmall, true>(s, o, f);
  return pick_strain<kSmall, false>(s, o, f);
}

}  // namespace

Features required_features(const System& system, const StepperOptions& options) {
  Features f;
  f.small_strain = system.small_strain();
  f.rotation = system.has_rotation();
  f.strain = system.has_strain();
  f.local_damping = options.local_damping > 0;
  return f;
}

std::string stepper_isa() {
#ifdef DDEM_WIDE_ISA
  __builtin_cpu_init();
  if (__builtin_cpu_supports(DDEM_WIDE_ISA)) return DDEM_WIDE_ISA;
#endif
  return "default";
}

double bytes_per_particle(const System& system, const Stepper& stepper) {
  const auto n = static_cast<double>(system.n_particles());
  return n > 0 ? system.bytes_per_particle() + static_cast<double>(stepper.own_bytes()) / n : 0.0;
}

std::unique_ptr<Stepper> make_stepper(System& system, const StepperOptions& options) {
  return make_stepper(system, options, required_features(system, options));
}

std::unique_ptr<Stepper> make_stepper(System& system, const StepperOptions& options,
                                      const Features& features) {
  const Features need = required_features(system, options);
  if (features.small_strain != need.small_strain)
    throw std::logic_error("make_stepper: the kinematics kernel must match the system's");
  if ((need.rotation && !features.rotation) || (need.strain && !features.strain) ||
      (need.local_damping && !features.local_damping))
    throw std::logic_error("make_stepper: features lack what the system requires");
  if (features.rotation && !system.has_rotation())
    throw std::logic_error("make_stepper: rotation kernel needs rotation state (kt > 0)");
  if (features.strain && !system.has_strain())
    throw std::logic_error("make_stepper: strain kernel needs a ddem system");
  if (!(options.dt > 0)) throw std::logic_error("make_stepper: dt must be > 0");
  if (options.threads < 1) throw std::logic_error("make_stepper: threads must be >= 1");
  if (options.local_damping < 0 || options.local_damping >= 1)
    throw std::logic_error("make_stepper: local damping must be in [0, 1)");
  system.dt = options.dt;

  std::unique_ptr<Stepper> stepper = features.small_strain
                                         ? pick_rotation<true>(system, options, features)
                                         : pick_rotation<false>(system, options, features);
  if (features.strain) stepper->equilibrate();
  // Full-step velocities in, half-step velocities out: v_{-1/2} = v_0 - dt/2 f_0 / m.
  stepper->compute_forces();
  const double h = 0.5 * options.dt;
  for (std::size_t i = 0; i < system.n_particles(); ++i) {
    system.vx[i] -= h * system.fx(i) * system.inv_mass[i];
    system.vy[i] -= h * system.fy(i) * system.inv_mass[i];
  }
  if (system.has_rotation())
    for (std::size_t i = 0; i < system.n_particles(); ++i)
      system.omega[i] -= h * system.torque[i] * system.inv_inertia[i];
  return stepper;
}

}  // namespace ddem
