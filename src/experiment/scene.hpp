#pragma once
// A scene: one explicit dynamic run of a bonded-disc sample (`ddem run`), as a library call with
// typed inputs and a typed result. No global state: safe to run many scenes in one process and
// in parallel (each owns its System).
//
//   Scene --prepare_scene--> PreparedScene (system built, dt checked) --run_scene--> SceneResult
//
// prepare_scene does all the checking that needs the built sample (critical time step, probe
// ids), so that a caller can refuse bad input before it writes anything.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "experiment/initial_fields.hpp"
#include "measure/energy.hpp"
#include "measure/probes.hpp"
#include "sample/edges.hpp"
#include "sample/sample.hpp"
#include "solve/critical_dt.hpp"
#include "solve/stepper.hpp"

namespace ddem {

/// Piecewise-linear macroscopic displacement gradient of the periodic cell over time.
struct CellMotion {
  std::vector<double> times;               ///< increasing (s)
  std::vector<CellGradient> gradients;     ///< one per time; held constant after the last
  CellGradient at(double t) const;
  bool empty() const { return times.empty(); }
};

/// A boundary velocity pulse: the particles at `edge` are driven with the velocity
/// v(t) = amplitude (1 - cos(2 pi t / duration)) / 2 for 0 <= t <= duration along `component`,
/// and held still afterwards (a raised-cosine pulse of length ~ c duration enters the sample).
struct VelocityPulse {
  Edge edge = Edge::left;
  Axis component = Axis::y;
  double amplitude = 0;  ///< peak velocity (m/s)
  double duration = 0;   ///< s, > 0
  double at(double t) const;
};

struct Probe {
  std::optional<std::int32_t> particle;    ///< a particle index, or
  std::optional<std::pair<double, double>> near;  ///< the particle nearest this point
};

struct Scene {
  Sample sample;
  Material material;
  // Boundary
  std::vector<Edge> fixed_edges;  ///< particles at these edges are fixed (besides sample.fixed)
  double edge_tolerance = 0;      ///< see sample/edges.hpp (m)
  CellMotion cell_motion;
  std::optional<VelocityPulse> velocity_pulse;
  double local_damping = 0;
  // Initial fields
  std::vector<Field> initial_displacement, initial_velocity;
  // Time
  std::optional<double> duration;      ///< s; or
  std::optional<std::int64_t> steps;   ///< a step count
  std::optional<double> dt;            ///< s; default safety * dt_cr
  double safety = 0.8;                 ///< dt = safety dt_cr when dt is not given
  /// Threads of the stepper (StepperOptions::threads: bit-identical results for any count).
  /// 1 inside studies, whose runner already runs one point per core.
  int threads = 1;
  CriticalStepOptions critical_step;
  // Measurements (each costs only when requested)
  std::vector<Probe> probes;
  /// Steps between probe samples; 0: automatic, every step unless the histories would exceed
  /// kAutoHistoryBytes, then the smallest cadence within it (the wave test's receivers).
  std::int64_t probe_every = 1;
  std::int64_t energy_every = 0;        ///< steps between energy samples; 0: none
  std::vector<double> snapshot_times;   ///< s; each rounded to the nearest step
};

/// Receives snapshots and progress while a scene runs (all optional).
class SceneObserver {
 public:
  virtual ~SceneObserver() = default;
  virtual void snapshot(const System& /*system*/, std::size_t /*index*/) {}
  /// Called about once per second of wall time.
  virtual void progress(std::int64_t /*step*/, std::int64_t /*total*/) {}
};

struct EnergySample {
  double time = 0;
  Energies energies;  ///< full-step energies: oscillate by O((omega dt)^2) about the invariant
  double leapfrog_invariant = 0;  ///< measure/energy.hpp: the conserved one (undamped, linear)
};

/// Most bytes a run's recorded histories (probes and energies) may take: beyond it the scene is
/// refused before it runs (sample less often), rather than the run failing for memory.
inline constexpr double kMaxHistoryBytes = 4.0 * 1024 * 1024 * 1024;
/// The budget of an automatic probe cadence (Scene::probe_every = 0): a study runs one point per
/// core, so a 2-core machine holds two of these.
inline constexpr double kAutoHistoryBytes = 256.0 * 1024 * 1024;

/// Most steps a run may have (the schema's maximum of time.steps): counts beyond it would
/// overflow the integer arithmetic of event steps, and no useful run comes near it.
inline constexpr std::int64_t kMaxSteps = 100'000'000'000;

struct SceneResult {
  std::int64_t steps = 0;
  double dt = 0;
  CriticalStep critical;
  std::string kernel;
  SampleStats stats;
  double bulk_density = 0;
  double bytes_per_particle = 0;
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  std::optional<Energies> initial_energy, final_energy;
  /// The leapfrog invariant at the first and last step (measure/energy.hpp): what an undamped
  /// run conserves; the full-step total above dips below it by dt^2/8 sum |f|^2/m.
  std::optional<double> initial_invariant, final_invariant;
  /// Why this run does not conserve the invariant ("" when it does): local damping, a lagged
  /// DDEM strain scheme (dissipative, first order in dt), or a drive that feeds energy in.
  std::string invariant_not_conserved;
  ProbeHistory probes;
  std::vector<EnergySample> energy;
  std::vector<double> snapshot_times;  ///< actual times of the snapshots written
};

struct PreparedScene {
  Scene scene;               ///< with fixed particles and probes resolved
  std::unique_ptr<System> system;
  CriticalStep critical;
  double dt = 0;
  std::int64_t steps = 0;
  std::vector<std::int64_t> snapshot_steps;
  std::vector<std::int32_t> probe_particles;
  double history_bytes = 0;  ///< the probe and energy histories the run records, in memory
  std::vector<std::int32_t> driven;  ///< particles moved by the velocity pulse
  /// Physics that is valid input but probably not what the user meant, at the scene file's
  /// pointers (no file): the CLI prints them as warnings.
  std::vector<Problem> warnings;
};

/// Largest bond strain |L / r0 - 1| the initial fields may impose under finite kinematics
/// without a warning (1 %: the linear regime the tables and wave predictions assume), and at all
/// (50 %: beyond any elastic regime of a bonded contact, an input error).
constexpr double kInitialStrainWarning = 0.01;
constexpr double kInitialStrainLimit = 0.5;

/// Applies the rule above to the current configuration of `s` (after the initial fields).
void check_initial_strain(const System& s, const Material& material,
                          std::vector<Problem>& warnings);

/// safety x dt_cr; InputError at `path` where it underflows to 0 s (a positive dt_cr). Every
/// step set as a fraction of dt_cr from an input goes through it (scenes, quasi-static, strain
/// stability).
double scaled_step(double safety, double dt_cr, const std::string& path);

/// Throws InputError when no time step runs the system stably: dt_cr = 0 (the bonds' stiffness
/// over the discs' masses beyond double precision, at /material/kn), or a lagged strain scheme
/// unstable at every step (CriticalStep::stable_step_exists, at /material/strain_scheme). Such a
/// scene is refused, not run into a blow-up. The experiments that step a system at its dt_cr
/// call it (scenes, waves, the step-limit, quasi-static and strain-stability experiments).
void require_stable_step(const CriticalStep& critical, const Material& material);

/// Adds the particles the scene holds (its fixed edges and a driven edge) to scene.sample.fixed
/// (sorted, once each; again on a resolved scene it adds nothing) and returns the driven ones.
/// An edge along a periodic axis is a problem, appended to `problems`.
std::vector<std::int32_t> hold_edges(Scene& scene, std::vector<Problem>& problems);

/// Builds the system, applies initial fields and checks what needs it. Throws InputError
/// (lines "/json/pointer = value: rule", no file prefix) for a dt above dt_cr, bad probe ids, ...
/// `system`: one already built from scene.sample and scene.material and not advanced (e.g. the
/// wave test's, whose predictions read it), used instead of a second build; the particles the
/// scene holds (fixed edges, a driven edge) are then held in it.
PreparedScene prepare_scene(Scene scene, std::unique_ptr<System> system = nullptr);

/// Runs a prepared scene. Throws NumericalError when the state stops being finite.
SceneResult run_scene(PreparedScene& prepared, SceneObserver* observer = nullptr);

}  // namespace ddem
