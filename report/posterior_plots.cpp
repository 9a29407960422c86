#include "report/posterior_plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "runtime/diagnostic.hpp"

namespace ppi::report {

ChainAgreement chain_agreement(const RunRecord& run, const std::vector<SweepPoint>& trace, int update) {
  std::map<int, std::pair<std::vector<double>, std::vector<double>>> by_chain;  // chain → (log likelihood, log joint)
  for (const SweepPoint& p : trace)
    if (p.update == update && p.sweep > run.burnin && p.world_states >= 0 && std::isfinite(p.world_log_likelihood)) {
      auto& [ll, lj] = by_chain[p.chain];
      ll.push_back(p.world_log_likelihood);
      lj.push_back(p.world_log_joint);
    }
  ChainAgreement out;
  if (by_chain.empty()) return out;
  std::size_t n = std::numeric_limits<std::size_t>::max();
  for (const auto& [c, draws] : by_chain) n = std::min(n, draws.first.size());
  ChainDraws ll, lj;
  for (const auto& [c, draws] : by_chain) {
    ll.emplace_back(draws.first.begin(), draws.first.begin() + static_cast<std::ptrdiff_t>(n));
    lj.emplace_back(draws.second.begin(), draws.second.begin() + static_cast<std::ptrdiff_t>(n));
  }
  out.world_log_likelihood = summarize("world_log_likelihood", ll);
  out.world_log_joint = summarize("world_log_joint", lj);
  return out;
}

int last_update(const std::vector<SweepPoint>& trace) {
  int u = 0;
  for (const SweepPoint& p : trace) u = std::max(u, p.update);
  return u;
}

PlotJob posterior_plot(const RunRecord& run, const std::vector<SweepPoint>& trace, int trial, int update) {
  std::map<int, std::vector<const SweepPoint*>> chains;
  for (const SweepPoint& p : trace)
    if (p.update == update) chains[p.chain].push_back(&p);
  if (chains.empty())
    throw UsageError(fmt::format("{}: trial {} has no update {} in its trace (it has updates 1..{})", run.dir.string(), trial,
                                 update, last_update(trace)));
  PlotJob job;
  // Histogram over the retained sweeps (after each phase's burn-in).
  std::map<int, std::pair<int, int>> hist;  // K → (world sweeps, policy sweeps)
  bool any_world = false, any_policy = false, any_hyper = false;
  for (const auto& [c, rows] : chains)
    for (const SweepPoint* p : rows) {
      if (p->sweep <= run.burnin) continue;
      if (p->world_states >= 0) ++hist[p->world_states].first, any_world = true;
      if (p->policy_nodes >= 0) ++hist[p->policy_nodes].second, any_policy = true;
    }
  std::string h;
  for (const auto& [k, n] : hist) h += fmt::format("{},{},{}\n", k, n.first, n.second);
  job.data.emplace_back("hist.csv", h);
  for (const auto& [c, rows] : chains) {
    std::string d;
    int i = 0;
    for (const SweepPoint* p : rows) {
      d += fmt::format("{},{},{},{},{},{},{}\n", ++i, p->world_states >= 0 ? data_field(p->world_log_joint) : "",
                       p->policy_nodes >= 0 ? data_field(p->policy_log_joint) : "", data_field(p->world_alpha), data_field(p->world_gamma),
                       data_field(p->policy_alpha), data_field(p->policy_gamma));
      any_hyper = any_hyper || std::isfinite(p->world_alpha) || std::isfinite(p->policy_alpha);
    }
    job.data.emplace_back(fmt::format("chain{}.csv", c), d);
  }
  std::string e;
  for (const CurvePoint& p : run.curves)
    if (p.trial == trial) e += fmt::format("{},{},{}\n", p.update, data_field(p.ess), p.samples);
  job.data.emplace_back("ess.csv", e);

  std::string cmd = "set datafile separator ','\n";
  cmd += fmt::format("set multiplot layout 2,2 title {}\n",
                     gnuplot_quote(fmt::format("{} on {}: trial {}, update {}", run.approach, run.problem(), trial, update)));
  cmd += "set grid lc rgb '#dddddd'\nset key top right opaque box\n";
  // (1) states / nodes
  cmd += fmt::format("set title 'instantiated states / nodes (sweeps after {} burn-in)'\n", run.burnin);
  cmd += "set xlabel 'number instantiated'\nset ylabel 'sweeps'\nset style fill solid 0.6 border -1\nset boxwidth 0.4\n";
  {
    std::vector<std::string> p;
    if (any_world) p.push_back("'hist.csv' using ($1-0.2):2 with boxes lc rgb '#0072B2' title 'world-model states'");
    if (any_policy) p.push_back("'hist.csv' using ($1+0.2):3 with boxes lc rgb '#D55E00' title 'controller nodes'");
    if (p.empty()) p.push_back("NaN title 'no sampled model or controller'");
    cmd += "plot " + fmt::format("{}", fmt::join(p, ", ")) + "\n";
  }
  // (2) log joint per chain
  cmd += "set title 'log joint, every sweep of the update'\nset xlabel 'sweep'\nset ylabel 'log joint of M'\n";
  if (any_policy && any_world) cmd += "set y2label 'log joint of pi'\nset y2tics\nset ytics nomirror\n";
  {
    std::vector<std::string> p;
    for (const auto& [c, rows] : chains) {
      const std::string& colour = line_colour(static_cast<std::size_t>(c));
      if (any_world) p.push_back(fmt::format("'chain{}.csv' using 1:2 with lines lc rgb '{}' title 'M, chain {}'", c, colour, c));
      if (any_policy)
        p.push_back(fmt::format("'chain{}.csv' using 1:3 axes x1y{} with lines dt 2 lc rgb '{}' title 'pi, chain {}'", c,
                                any_world ? 2 : 1, colour, c));
    }
    if (p.empty()) p.push_back("NaN notitle");
    cmd += "plot " + fmt::format("{}", fmt::join(p, ", ")) + "\n";
  }
  // (3) α0 and γ per chain
  cmd += "unset y2label\nunset y2tics\nset ytics mirror\n";
  cmd += "set title 'concentrations alpha0 and gamma'\nset xlabel 'sweep'\nset ylabel 'value (log scale)'\nset logscale y\n";
  {
    std::vector<std::string> p;
    if (any_hyper)
      for (const auto& [c, rows] : chains) {
        const std::string& colour = line_colour(static_cast<std::size_t>(c));
        if (any_world) {
          p.push_back(fmt::format("'chain{}.csv' using 1:4 with lines lc rgb '{}' title 'M alpha0, chain {}'", c, colour, c));
          p.push_back(fmt::format("'chain{}.csv' using 1:5 with lines dt 3 lc rgb '{}' title 'M gamma, chain {}'", c, colour, c));
        }
        if (any_policy) {
          p.push_back(fmt::format("'chain{}.csv' using 1:6 with lines dt 2 lc rgb '{}' title 'pi alpha0, chain {}'", c, colour, c));
          p.push_back(fmt::format("'chain{}.csv' using 1:7 with lines dt 4 lc rgb '{}' title 'pi gamma, chain {}'", c, colour, c));
        }
      }
    if (p.empty()) p.push_back("NaN title 'no concentrations (a finite model)'");
    cmd += "plot " + fmt::format("{}", fmt::join(p, ", ")) + "\n";
  }
  cmd += "unset logscale y\n";
  // (4) ESS over updates
  cmd += fmt::format("set title 'effective sample size of the weights, trial {}'\nset xlabel 'update'\nset ylabel 'samples'\n", trial);
  cmd += "set yrange [0:*]\nset offsets 0, 0, graph 0.12, 0\n";
  cmd += "plot 'ess.csv' using 1:2 with linespoints pt 7 lc rgb '#0072B2' title 'ESS', "
         "'ess.csv' using 1:3 with lines dt 2 lc rgb '#555555' title 'samples acted with'\n";
  cmd += "set yrange [*:*]\nset offsets 0, 0, 0, 0\nunset multiplot\n";
  job.commands = std::move(cmd);
  return job;
}

}  // namespace ppi::report
