#include "measure/probes.hpp"

namespace ddem {

ProbeHistory make_probe_history(const System& system, std::vector<std::int32_t> particles) {
  ProbeHistory h;
  h.particles = std::move(particles);
  h.quantities = {"ux", "uy", "vx", "vy"};
  if (system.has_rotation()) h.quantities.push_back("theta");
  return h;
}

void record(const System& s, ProbeHistory& h) {
  h.time.push_back(s.time);
  for (const auto p : h.particles) {
    const auto i = static_cast<std::size_t>(p);
    h.values.push_back(s.x[i] - s.x0[i]);
    h.values.push_back(s.y[i] - s.y0[i]);
    h.values.push_back(s.full_vx(i));
    h.values.push_back(s.full_vy(i));
    if (s.has_rotation()) h.values.push_back(s.theta[i]);
  }
}

}  // namespace ddem
