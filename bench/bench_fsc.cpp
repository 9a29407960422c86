// Benchmarks for FSC evaluation and Bounded Policy Iteration.
//
// Speeds are reported as ratios against baselines measured in the same run (the machine may be
// shared, so absolute times drift; ratios much less so):
//   * FSC evaluation (50 nodes on hallway, 3000 unknowns): the default solver (BiCGSTAB on the
//     factored P) against dense PartialPivLU on the assembled I − γP, and P assembly against the
//     naive O(|N|²|S|²|A||O|) loop.
//   * BPI: sweeps with column generation over a warm-started Clp model shared by the sweep, against
//     the full LP warm-started (dual simplex per node) and the full LP solved cold for every node;
//     the same sweeps with Clp's automatic scaling on (ppi's LPs are solved unscaled); and, by
//     controller size, a column pool per node against one shared by the sweep.
// Usage: bench_fsc [problem.POMDP]  (default PPI_PROBLEMS_DIR "/hallway.POMDP"; tiger if unreadable)
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <functional>
#include <string>

#include "inference/planning/bpi.hpp"
#include "inference/planning/fsc_evaluation.hpp"
#include "inference/planning/lp_solver.hpp"
#include "inference/planning/qmdp.hpp"
#include "runtime/fsc.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/domains/tiger.hpp"
#include "runtime/timing.hpp"

using namespace ppi;

namespace {

using Clock = std::chrono::steady_clock;

using timing::seconds_since;

// Best of `reps` runs (the least disturbed by other load), in seconds.
double best_of(int reps, const std::function<void()>& fn) {
  double best = 1e300;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    fn();
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

// 50-node controllers of three densities: every η row has `successors` non-zeros (0: dense),
// ψ puts its mass on `actions_per_node` actions.
Fsc random_controller(std::uint64_t seed, int N, int A, int Z, int successors, int actions_per_node) {
  Rng rng = make_rng(seed);
  Fsc f(N, A, Z);
  for (int n = 0; n < N; ++n) {
    f.psi().row(n).setZero();
    for (int k = 0; k < actions_per_node; ++k) f.psi()(n, static_cast<int>(uniform01(rng) * A)) += 0.2 + uniform01(rng);
    f.psi().row(n) /= f.psi().row(n).sum();
  }
  for (int a = 0; a < A; ++a)
    for (int o = 0; o < Z; ++o)
      for (int n = 0; n < N; ++n) {
        auto row = f.eta(a, o).row(n);
        if (successors == 0) {
          for (int m = 0; m < N; ++m) row[m] = uniform01(rng);
        } else {
          row.setZero();
          for (int k = 0; k < successors; ++k) row[static_cast<int>(uniform01(rng) * N)] += 0.1 + uniform01(rng);
        }
        row /= row.sum();
      }
  f.start().setZero();
  f.start()[0] = 1;
  f.validate();
  return f;
}

// The baseline: P built by the textbook six-fold loop over dense T and Ω.
Eigen::MatrixXd naive_P(const Fsc& fsc, const Pomdp& p) {
  const int N = fsc.num_nodes(), S = p.num_states(), A = p.num_actions(), Z = p.num_observations();
  std::vector<Eigen::MatrixXd> T, O;
  for (int a = 0; a < A; ++a) {
    T.emplace_back(p.T[static_cast<std::size_t>(a)]);
    O.emplace_back(p.O[static_cast<std::size_t>(a)]);
  }
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(N * S, N * S);
  for (int n = 0; n < N; ++n)
    for (int s = 0; s < S; ++s)
      for (int a = 0; a < A; ++a)
        for (int o = 0; o < Z; ++o)
          for (int m = 0; m < N; ++m)
            for (int sp = 0; sp < S; ++sp)
              P(n * S + s, m * S + sp) += fsc.psi()(n, a) * T[static_cast<std::size_t>(a)](s, sp) *
                                          O[static_cast<std::size_t>(a)](sp, o) * fsc.eta(n, a, o, m);
  return P;
}

void bench_evaluation(const Pomdp& p, const std::string& name) {
  const int N = 50, A = p.num_actions(), Z = p.num_observations();
  fmt::print("\n== FSC evaluation: {} nodes on {} ({} unknowns) ==\n", N, name, N * p.num_states());
  fmt::print("{:<34} {:>9} {:>10} {:>10} {:>11} {:>9} {:>11}\n", "controller", "nnz", "default ms", "GS ms",
             "dense LU ms", "LU/dflt", "iterations");
  struct Kind {
    const char* label;
    int successors, actions;
  };
  for (const Kind k :
       {Kind{"deterministic", 1, 1}, Kind{"sparse (3 succ., 2 actions)", 3, 2}, Kind{"dense η, 1 action", 0, 1}}) {
    const Fsc f = random_controller(11, N, A, Z, k.successors, k.actions);
    FscEvaluation ev;
    const double t_default = best_of(9, [&] { ev = evaluate_fsc(f, p); });
    FscEvaluationOptions gs;
    gs.solver = FscSolver::gauss_seidel;
    const double t_gs = best_of(3, [&] { evaluate_fsc(f, p, gs); });
    FscEvaluationOptions lu;
    lu.solver = FscSolver::dense_lu;
    FscEvaluation ev_lu;
    const double t_lu = best_of(1, [&] { ev_lu = evaluate_fsc(f, p, lu); });
    fmt::print("{:<34} {:>9} {:>10.2f} {:>10.2f} {:>11.1f} {:>8.0f}x {:>5} ({})  |ΔV| {:.1e}\n", k.label, ev.nonzeros,
               t_default * 1e3, t_gs * 1e3, t_lu * 1e3, t_lu / t_default, ev.iterations, to_string(ev.solver),
               (ev.V - ev_lu.V).cwiseAbs().maxCoeff());
  }
  const Fsc f = random_controller(11, N, A, Z, 1, 1);
  FscEvaluationOptions slu;
  slu.solver = FscSolver::sparse_lu;
  const double t_slu = best_of(1, [&] { evaluate_fsc(f, p, slu); });
  const double t_def = best_of(9, [&] { evaluate_fsc(f, p); });
  fmt::print("sparse LU (deterministic controller): {:.1f} ms = {:.0f}x the default solver (fill-in)\n", t_slu * 1e3,
             t_slu / t_def);
  Eigen::MatrixXd dense;
  const double t_naive = best_of(1, [&] { dense = naive_P(f, p); });
  FscLinearSystem sys;
  const double t_fast = best_of(5, [&] { sys = fsc_linear_system(f, p); });
  fmt::print(
      "P assembly: naive 6-fold loop {:.0f} ms, factored + sparse product {:.2f} ms: {:.0f}x faster (|ΔP| {:.1e})\n",
      t_naive * 1e3, t_fast * 1e3, t_naive / t_fast, (Eigen::MatrixXd(sys.P) - dense).cwiseAbs().maxCoeff());
}

// Cold LP solves: the base-class load/solve_loaded (copy the problem, solve from scratch).
struct ColdClp : LpSolver {
  ClpLpSolver inner;
  LpSolution solve(const LpProblem& lp) override { return inner.solve(lp); }
  std::string name() const override { return "clp-cold"; }
};

void bench_bpi(const Pomdp& p, const std::string& name, int nodes, int sweeps) {
  fmt::print("\n== BPI sweeps: {} nodes on {} (LP: {} columns, {} rows) ==\n", nodes, name,
             1 + p.num_actions() + p.num_actions() * p.num_observations() * nodes,
             p.num_states() + 1 + p.num_actions() * p.num_observations());
  const Fsc f = random_controller(5, nodes, p.num_actions(), p.num_observations(), 1, 1);
  BpiOptions opt;
  opt.iterations = sweeps;
  opt.stop_when_converged = false;
  ClpLpSolver warm;
  const BpiResult r = bounded_policy_iteration(p, f, opt, &warm);
  for (const auto& it : r.trace)
    fmt::print("  sweep {}: {:.1f} ms, improved {}/{} nodes, max ε {:.3g}, V(b0) {:.5f}, LP pool {} columns\n",
               it.iteration, it.seconds * 1e3, it.improved_nodes, it.nodes, it.max_improvement, it.value,
               it.lp_columns);
  // Clp's automatic scaling (ClpLpSolver::Options::scaling, off by default) on the same sweeps.
  const auto retries = [](const BpiResult& res) {
    int n = 0, failed = 0;
    for (const auto& it : res.trace) {
      n += it.lp_retries;
      failed += it.lp_failures;
    }
    return fmt::format("{} LP retries, {} failures", n, failed);
  };
  ClpLpSolver::Options scaled_options;
  scaled_options.scaling = true;
  BpiResult unscaled_result, scaled_result;
  const double t_unscaled = best_of(3, [&] {
    ClpLpSolver lp;
    unscaled_result = bounded_policy_iteration(p, f, opt, &lp);
  });
  const double t_scaled = best_of(3, [&] {
    ClpLpSolver lp(scaled_options);
    scaled_result = bounded_policy_iteration(p, f, opt, &lp);
  });
  fmt::print("  {} sweeps: unscaled LPs (default) {:.1f} ms, V(b0) {:.5f}, {}; Clp's scaling {:.1f} ms ({:.2f}x), V(b0) {:.5f}, {}\n",
             sweeps, t_unscaled * 1e3, unscaled_result.value_trace().back(), retries(unscaled_result), t_scaled * 1e3,
             t_scaled / t_unscaled, scaled_result.value_trace().back(), retries(scaled_result));
  BpiOptions one = opt;
  one.iterations = 1;
  BpiOptions full = one;
  full.column_generation = false;
  ColdClp cold;
  const double t_cg = best_of(3, [&] { bounded_policy_iteration(p, f, one, &warm); });
  const double t_full = best_of(1, [&] { bounded_policy_iteration(p, f, full, &warm); });
  const double t_cold = best_of(1, [&] { bounded_policy_iteration(p, f, full, &cold); });
  fmt::print(
      "  first sweep: column generation {:.1f} ms; full LP warm-started {:.1f} ms ({:.1f}x slower); "
      "full LP cold {:.1f} ms ({:.1f}x slower)\n",
      t_cg * 1e3, t_full * 1e3, t_full / t_cg, t_cold * 1e3, t_cold / t_cg);
}

// Where a column pool per node overtakes the shared one: one BPI sweep from random controllers of
// several sizes, both ways, by the full LP's c_{a,o,n'} column count A·Z·N.
void bench_pool_crossover(const Pomdp& p, const std::string& name) {
  fmt::print("\n== BPI column pools on {}: shared by the sweep against one per node (2 sweeps) ==\n", name);
  fmt::print("{:>6} {:>10} {:>11} {:>12} {:>9}\n", "nodes", "A*Z*N", "shared ms", "per node ms", "ratio");
  for (int nodes : {10, 25, 50, 100}) {
    const Fsc f = random_controller(7, nodes, p.num_actions(), p.num_observations(), 1, 1);
    BpiOptions shared;
    shared.iterations = 2;
    shared.stop_when_converged = false;
    shared.shared_pool_max_nodes = nodes;
    BpiOptions own = shared;
    own.shared_pool_max_nodes = 0;
    const double t_shared = best_of(2, [&] { bounded_policy_iteration(p, f, shared); });
    const double t_own = best_of(2, [&] { bounded_policy_iteration(p, f, own); });
    fmt::print("{:>6} {:>10} {:>11.1f} {:>12.1f} {:>9.2f}\n", nodes, p.num_actions() * p.num_observations() * nodes,
               t_shared * 1e3, t_own * 1e3, t_own / t_shared);
  }
}

// A controller drawn from a posterior is dense: every ψ and η entry positive. One BPI sweep from
// dense random controllers, each node's LP seeded with its whole support (pool_seed = always: every
// A·Z·N column) against the default, where such nodes start from each (a, o)'s best successor and
// share one pool that holds only the columns that priced in.
void bench_dense_seed(const Pomdp& p, const std::string& name) {
  fmt::print("\n== BPI from dense controllers on {}: each node's whole support seeded against the default (1 sweep) ==\n",
             name);
  fmt::print("{:>6} {:>10} {:>12} {:>9} {:>12} {:>9} {:>9} {:>14}\n", "nodes", "A*Z*N", "support ms", "columns",
             "default ms", "columns", "ratio", "max eps diff");
  for (int nodes : {10, 25, 50, 100}) {
    const Fsc f = random_controller(7, nodes, p.num_actions(), p.num_observations(), 0, p.num_actions());
    BpiOptions seeded;
    seeded.pool_seed = PoolSeed::always;
    seeded.reselect_start = false;
    BpiOptions by_price = seeded;
    by_price.pool_seed = PoolSeed::sparse;
    BpiResult a, b;
    const double t_seeded = best_of(1, [&] { a = bounded_policy_iteration(p, f, seeded); });
    const double t_default = best_of(2, [&] { b = bounded_policy_iteration(p, f, by_price); });
    fmt::print("{:>6} {:>10} {:>12.1f} {:>9} {:>12.1f} {:>9} {:>9.3f} {:>14.2e}\n", nodes,
               p.num_actions() * p.num_observations() * nodes, t_seeded * 1e3, a.trace.at(0).lp_columns, t_default * 1e3,
               b.trace.at(0).lp_columns, t_default / t_seeded,
               std::abs(a.trace.at(0).max_improvement - b.trace.at(0).max_improvement));
  }
}

void bench_bpi_tiger() {
  const Pomdp p = domains::tiger();
  fmt::print("\n== BPI on tiger.95 from one uniform node (optimum V*(b0) = 19.3714) ==\n");
  fmt::print("{:>9} {:>13} {:>11} {:>6} {:>10} {:>9}\n", "max nodes", "new per esc.", "iterations", "nodes", "V(b0)",
             "ms");
  for (int cap : {5, 10, 20, 40})
    for (int per : {1, 2}) {
      BpiOptions opt;
      opt.iterations = 500;
      opt.max_nodes = cap;
      opt.max_new_nodes_per_escape = per;
      BpiResult r;
      const double t = best_of(1, [&] { r = bounded_policy_iteration(p, Fsc(1, 3, 2), opt); });
      fmt::print("{:>9} {:>13} {:>11} {:>6} {:>10.4f} {:>9.1f}\n", cap, per, r.trace.size(), r.fsc.num_nodes(),
                 r.trace.empty() ? r.initial_value : r.trace.back().value, t * 1e3);
    }
  const QmdpResult q = solve_qmdp(p);
  fmt::print("QMDP upper bound at b0: {:.4f} ({} iterations)\n", qmdp_value(q.Q, p.start), q.iterations);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : PPI_PROBLEMS_DIR "/hallway.POMDP";
  Pomdp p;
  std::string name;
  try {
    p = read_cassandra_file(path);
    name = path.substr(path.find_last_of('/') + 1);
  } catch (const std::exception& e) {
    fmt::print("cannot read {} ({}); using tiger\n", path, e.what());
    p = domains::tiger();
    name = "tiger";
  }
  fmt::print("{}: {} states, {} actions, {} observations, γ = {}\n", name, p.num_states(), p.num_actions(),
             p.num_observations(), p.discount);
  bench_evaluation(p, name);
  bench_bpi(p, name, 50, 3);
  bench_pool_crossover(p, name);
  bench_dense_seed(p, name);
  bench_bpi_tiger();
  return 0;
}
