// A program of one's own that links ppi and registers the custom kernel at start-up (the
// compiled-in route; the plugin route is plugin.cpp). It checks a spec against the extended
// registry, prints the inference program, then runs the world-model prior's posterior kernel on
// histories simulated in the spec's environment with random actions.
//
//   ppi_sticky SPEC [PROBLEM_DIR]
#include <fmt/format.h>

#include <iostream>

#include "inference/iohmm_data.hpp"
#include "lang/lower.hpp"
#include "engine/registry.hpp"
#include "runtime/simulator.hpp"
#include "sticky_dirichlet.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: ppi_sticky SPEC [PROBLEM_DIR]\n";
    return 2;
  }
  try {
    ppi::Registry registry = ppi::make_registry();  // the built-ins
    sticky::register_sticky_dirichlet(registry);     // + ours, through the same API

    ppi::lang::CompileOptions options;
    if (argc > 2) options.check.search_path = {argv[2]};
    const ppi::lang::Compilation c = ppi::lang::compile_file(argv[1], registry, options);
    std::cerr << ppi::lang::render(c.sources, c.diagnostics);
    if (!c.ok()) return 2;
    std::cout << c.program->to_text();

    // The kernel the program's first step names, built from the checked prior.
    const ppi::KernelApplication& step = c.program->phases.at(0).steps.at(0);
    const ppi::Entry* kernel = registry.find(ppi::EntryKind::kernel, step.kernel);
    if (!kernel || !kernel->make_prior_kernel) {
      std::cerr << "the first step's kernel cannot sample a prior's posterior\n";
      return 1;
    }
    const ppi::ResolvedCall& world = c.checked->world.value;
    const auto sampler = kernel->make_prior_kernel(world);

    // Data: 20 episodes of 10 random actions in the environment.
    const ppi::Entry* env = registry.find(ppi::EntryKind::environment, c.checked->environment.value.entry);
    const ppi::Pomdp pomdp = env->make_environment(c.checked->environment.value);
    ppi::Rng rng = ppi::make_rng(1);
    ppi::Dataset data;
    for (int e = 0; e < 20; ++e) {
      ppi::Simulator sim(pomdp, rng);
      sim.reset();
      ppi::History h;
      for (int t = 0; t < 10; ++t) {
        const int a = static_cast<int>(ppi::uniform01(rng) * pomdp.num_actions()) % pomdp.num_actions();
        const ppi::StepResult r = sim.step(a);
        h.steps.push_back({a, r.observation, r.reward});
      }
      data.histories.push_back(h);
    }
    const auto rewards = ppi::RewardSymbolTable::from_pomdp(pomdp);
    const ppi::IohmmData seqs = ppi::world_model_data(data, pomdp.num_actions(), pomdp.num_observations(), rewards);
    ppi::RunSchedule schedule;
    schedule.burn_in = static_cast<int>(c.checked->infer.value.integer("burnin"));
    schedule.samples = static_cast<int>(c.checked->infer.value.integer("samples"));
    schedule.thin = static_cast<int>(c.checked->infer.value.integer("thin"));
    const ppi::RunResult result = sampler->sample_posterior(seqs, schedule, rng, {});
    for (const auto& s : result.samples) s.params.check(seqs.spec);
    std::cout << fmt::format("{} drew {} posterior samples of {} ({} states each); last log-likelihood {:.3f}\n", step.kernel,
                             result.samples.size(), world.entry, result.samples.empty() ? 0 : result.samples.back().params.K,
                             result.stats.empty() ? 0.0 : result.stats.back().log_likelihood);
    return result.samples.size() == static_cast<std::size_t>(schedule.samples) ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "ppi_sticky: " << e.what() << "\n";
    return 1;
  }
}
