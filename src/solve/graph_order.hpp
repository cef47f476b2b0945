#pragma once
// Fill-reducing order of a particle graph by METIS nested dissection: the one call to METIS,
// shared by the static solver (solve/static_solver.cpp) and the equilibrated scheme's strain
// condensation (solve/strain_condensation.cpp). METIS keeps its random generator in global
// state, so concurrent calls (a study's threads) would race on it and the order, hence the
// round-off, would depend on the timing: the calls are serialised here, in one place.
#include <metis.h>

#include <vector>

namespace ddem {

/// An undirected graph in METIS's CSR form (no self loops, each neighbour once).
struct CsrGraph {
  std::vector<idx_t> xadj{0}, adjncy;
  std::size_t vertices() const { return xadj.size() - 1; }
};

/// The CSR form of adjacency lists (self loops and repeated neighbours dropped).
CsrGraph csr_graph(std::vector<std::vector<idx_t>> adjacency);

/// order[k] is the vertex eliminated k-th. Deterministic (METIS's default seed); the natural
/// order where METIS has nothing to do or fails (correct, only slower).
std::vector<idx_t> nested_dissection(CsrGraph g);

}  // namespace ddem
