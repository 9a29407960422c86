// `ppi report DIR [DIR...]`: Table 1, learning curves and report.html from run directories
// (report/report.hpp); `--samples` draws one update's posterior pictures (report/posterior_plots.hpp).
#include <fmt/format.h>

#include <iostream>

#include "app/command.hpp"
#include "report/gnuplot.hpp"
#include "report/posterior_plots.hpp"
#include "report/report.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi::cli {
namespace {

struct ReportFlags {
  std::vector<std::string> dirs;
  bool latex = false;
  bool no_plots = false;
  std::string curves = "return";
  bool samples = false;
  int trial = 1;
  int update = 0;
};

}  // namespace

Action add_report_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<ReportFlags>();
  app.add_option("dirs", o->dirs, "Run directories written by ppi infer, or sweep directories written by ppi sweep (any mix of problems and approaches)")
      ->required()
      ->type_name("DIR");
  app.add_flag("--latex", o->latex, "Also write table.tex (a booktabs tabular)");
  app.add_flag("--no-plots", o->no_plots, "Skip the gnuplot pictures (table and report.html only)");
  app.add_option("--curves", o->curves,
                 "What the learning curves show: return (each test episode's undiscounted return) or per_step (its return "
                 "over its length, the scale of the authors' plotting code)")
      ->check(CLI::IsMember({"return", "per_step"}))
      ->capture_default_str();
  app.add_flag("--samples", o->samples,
               "Draw one update's posterior pictures instead: states/nodes histogram, log joint, alpha and gamma per chain, "
               "the weights' ESS over updates");
  app.add_option("--trial", o->trial, "--samples: the trial")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--update", o->update, "--samples: the update (default: the trial's last)")->check(CLI::NonNegativeNumber);

  return [o, &g]() -> int {
    const std::filesystem::path out = g.out_dir.empty() ? std::filesystem::path(o->dirs.front()) : std::filesystem::path(g.out_dir);
    if (o->samples) {
      if (o->dirs.size() != 1) throw UsageError("--samples draws one run: give one directory");
      const report::RunRecord run = report::read_run(o->dirs.front());
      const auto trace = report::read_trace(run, o->trial);
      const int update = o->update > 0 ? o->update : report::last_update(trace);
      const auto stem = out / fmt::format("posterior-trial-{}-update-{}", o->trial, update);
      try {
        report::draw(report::posterior_plot(run, trace, o->trial, update), stem, 1400, 1000, 960, 700);
      } catch (const report::PlotError& e) {
        std::cerr << fmt::format("ppi: error: {}\n", e.what());
        return kExitRuntime;
      }
      const report::ChainAgreement agree = report::chain_agreement(run, trace, update);
      const SummaryRow& ll = agree.world_log_likelihood;
      if (g.json) {
        nlohmann::json j = {{"files", {stem.string() + ".png", stem.string() + ".svg"}}, {"trial", o->trial}, {"update", update}};
        if (ll.chains > 0) j["chains"] = {to_json(ll), to_json(agree.world_log_joint)};
        emit_json(j);
      } else {
        say(g, fmt::format("Wrote {0}.png and {0}.svg (trial {1}, update {2}).\n", stem.string(), o->trial, update));
        if (ll.chains > 0) {
          say(g, fmt::format("\nThe world model's chains, {} × {} sweeps after the burn-in:\n", ll.chains, ll.draws_per_chain));
          say(g, format_summary_table({ll, agree.world_log_joint}));
          if (chains_disagree(ll))
            say(g, fmt::format("warning: the chains disagree on the log likelihood (R_hat {:.2f} >= {:.2f}): this update's samples "
                               "are not all from the posterior yet; a longer burn-in helps (infer {{ burnin = N; }}, "
                               "docs/results/posterior.md)\n",
                               ll.rhat, kAgreeingRhat));
        }
      }
      return kExitOk;
    }
    std::vector<std::filesystem::path> dirs(o->dirs.begin(), o->dirs.end());
    report::ReportOptions options;
    options.latex = o->latex;
    options.plots = !o->no_plots;
    options.curves = o->curves == "per_step" ? report::CurveMeasure::per_step : report::CurveMeasure::episode_return;
    const report::ReportOutput r = report::write_report(dirs, out, options);
    for (const auto& w : r.warnings) std::cerr << "ppi: warning: " << w << "\n";
    if (g.json) {
      nlohmann::json files = nlohmann::json::array();
      for (const auto& f : r.files) files.push_back(f.string());
      emit_json({{"files", files}, {"not_finished", r.table.notes}, {"warnings", r.warnings}});
    } else if (!g.quiet) {
      std::cout << r.table.markdown();
      std::cout << fmt::format("\nWrote {} files into {}.\n", r.files.size(), out.string());
    }
    return r.warnings.empty() ? kExitOk : kExitRuntime;
  };
}

}  // namespace ppi::cli
