#include "runtime/evaluation.hpp"

#include <cmath>
#include <stdexcept>

#include "runtime/simulator.hpp"

namespace ppi {

SimulatedReturn simulate_return(const Pomdp& pomdp, Controller& controller, int episodes, int steps,
                                std::uint64_t seed) {
  if (episodes < 1 || steps < 1) throw std::invalid_argument("simulation needs at least one episode of one step");
  double sum = 0, sumsq = 0, undiscounted = 0;
  for (int e = 0; e < episodes; ++e) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(e)});
    Simulator sim(pomdp, rng);
    controller.reset(rng);
    double ret = 0, disc = 1, plain = 0;
    for (int t = 0; t < steps; ++t) {
      const int a = controller.act(rng);
      const StepResult r = sim.step(a);
      ret += disc * r.reward;
      plain += r.reward;
      disc *= pomdp.discount;
      controller.observe(a, r.observation, rng);
    }
    sum += ret;
    sumsq += ret * ret;
    undiscounted += plain;
  }
  SimulatedReturn out;
  out.episodes = episodes;
  out.steps = steps;
  out.mean = sum / episodes;
  out.undiscounted_mean = undiscounted / episodes;
  const double var = episodes > 1 ? std::max(0.0, (sumsq - episodes * out.mean * out.mean) / (episodes - 1)) : 0.0;
  out.ci95 = 1.96 * std::sqrt(var / episodes);
  return out;
}

}  // namespace ppi
