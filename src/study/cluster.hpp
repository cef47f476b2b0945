#pragma once
// Running a study on several processes with MPI (CMake option DDEM_WITH_MPI, Debian's OpenMPI):
// `mpirun -np N ddem study STUDY.json -o DIR`. Without that option, or when ddem was not
// started by mpirun, everything here is the single process (rank 0 of 1) and costs nothing.
//
// Scheduling (run_points_on_cluster): rank 0 holds the journal and deals work units
// (study/runner.hpp) to the ranks that ask, a sample's undealt units at a time, preferring the
// sample a rank already holds (a rank keeps its last sample, so its chunks share one build);
// ranks ask for the next batch before running the current one. Rank 0 works on units itself,
// one at a time, on a thread of its own, while its main thread answers the other ranks,
// journals and reports progress (every RunnerOptions::heartbeat), so N ranks use N cores and no
// rank waits for rank 0's point. Before, rank 0 answered only between its own points: a study of
// 2 points (random_cell of 40 000 discs, kt/kn 0, realisations 2) under `mpirun -np 2` on 2
// cores took 30 s (rank 1 got its unit only when rank 0's first point ended) against 20 s now.
// Each finished point is sent to rank 0 at once and journaled there. The points and their keys
// are the same as a local run's, so the table is identical. MPI is started funneled
// (MPI_THREAD_FUNNELED): only a main thread calls it.
#include "study/runner.hpp"

namespace ddem {

/// Starts MPI if this build has it and the process was launched by mpirun (its environment says
/// so); call once, first thing in main. Safe to call without MPI.
void cluster_init(int* argc, char*** argv);
/// Ends MPI if cluster_init started it (call before returning from main).
void cluster_finalize();
/// Stops every rank (on an error in one of them).
[[noreturn]] void cluster_abort(int code);

int cluster_rank();  ///< 0 without MPI
int cluster_size();  ///< 1 without MPI

/// Rank 0's verdict sent to every rank (true without MPI): rank 0 checks the output folder, the
/// others wait for its word before the collective run starts, so an input error there stops them
/// all instead of leaving them waiting.
bool cluster_agree(bool ok_on_rank0);

/// run_points over every rank: on rank 0 the sink receives every point (from any rank) and the
/// report covers all of them; the other ranks only compute and return an empty report.
/// options.jobs threads per rank are not used on clusters: one point at a time per rank.
RunnerReport run_points_on_cluster(const std::vector<Point>& points,
                                   const std::set<std::string>& done, PointSink& sink,
                                   const RunnerOptions& options, const ProgressFn& progress = {});

}  // namespace ddem
