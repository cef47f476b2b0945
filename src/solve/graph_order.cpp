#include "solve/graph_order.hpp"

#include <algorithm>
#include <mutex>
#include <numeric>

namespace ddem {

CsrGraph csr_graph(std::vector<std::vector<idx_t>> adjacency) {
  CsrGraph g;
  g.xadj.assign(adjacency.size() + 1, 0);
  for (std::size_t v = 0; v < adjacency.size(); ++v) {
    auto& a = adjacency[v];
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    a.erase(std::remove(a.begin(), a.end(), static_cast<idx_t>(v)), a.end());
    g.adjncy.insert(g.adjncy.end(), a.begin(), a.end());
    g.xadj[v + 1] = static_cast<idx_t>(g.adjncy.size());
  }
  return g;
}

std::vector<idx_t> nested_dissection(CsrGraph g) {
  const std::size_t n = g.vertices();
  std::vector<idx_t> order(n), inverse(n);
  std::iota(order.begin(), order.end(), idx_t{0});
  if (n <= 2 || g.adjncy.empty()) return order;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_NUMBERING] = 0;
  idx_t nv = static_cast<idx_t>(n);
  static std::mutex metis_mutex;
  const std::lock_guard<std::mutex> lock(metis_mutex);
  if (METIS_NodeND(&nv, g.xadj.data(), g.adjncy.data(), nullptr, options, order.data(), inverse.data()) !=
      METIS_OK)
    std::iota(order.begin(), order.end(), idx_t{0});
  return order;
}

}  // namespace ddem
