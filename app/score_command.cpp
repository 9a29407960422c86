// `ppi score MODEL... --histories FILE`: how well world models predict held-out histories, the
// measure of a posterior a user trusts: the per-step log p(o | a) of the held-out
// observations given their actions, under each model, under the samples' mixture (the posterior
// predictive), under the true model, and under a one-state model fitted to the training data; the
// share of the gap between the one-state model and the truth that the samples recover. With
// --policies the same for controllers: the held-out log p(a | history) of the actions given the
// observations, against a one-node controller of the training actions.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <limits>

#include "app/command.hpp"
#include "inference/distributions.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/fsc.hpp"
#include "runtime/history.hpp"
#include "runtime/parallel.hpp"
#include "stdlib/problem_source.hpp"

namespace ppi::cli {
namespace {

namespace fs = std::filesystem;

struct NamedModel {
  std::string name;
  Pomdp pomdp;
};

/// Something scored history by history: a world model (log p(o | a)) or a controller (log p(a | o)).
struct Scored {
  std::string name;
  int size = 0;  ///< states or nodes
  int num_actions = 0, num_observations = 0;
  std::function<double(const History&)> log_likelihood;
};

Scored scored_model(std::string name, Pomdp pomdp) {
  auto m = std::make_shared<const Pomdp>(std::move(pomdp));
  return {std::move(name), m->num_states(), m->num_actions(), m->num_observations(),
          [m](const History& h) { return observation_log_likelihood(*m, h); }};
}

Scored scored_policy(std::string name, Fsc fsc) {
  auto f = std::make_shared<const Fsc>(std::move(fsc));
  return {std::move(name), f->num_nodes(), f->num_actions(), f->num_observations(),
          [f](const History& h) { return action_log_likelihood(*f, h); }};
}

Fsc read_controller(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(fmt::format("cannot open controller file '{}'", path));
  try {
    return Fsc::from_json(nlohmann::json::parse(in));
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(fmt::format("{}: not a controller (ppi-fsc JSON): {}", path, e.what()));
  } catch (const std::invalid_argument& e) {
    throw UsageError(fmt::format("{}: not a valid controller: {}", path, e.what()));
  }
}

/// Every controller a POLICY argument names: a ppi-fsc JSON file, or a directory (every .json
/// below it, in path order — `ppi posterior policy --out DIR` writes DIR/samples/*.json).
std::vector<Scored> collect_policies(const std::vector<std::string>& args, const Dataset& data, const std::string& data_name) {
  std::vector<Scored> out;
  const auto add = [&](const std::string& path) {
    Fsc f = read_controller(path);
    for (std::size_t h = 0; h < data.histories.size(); ++h)
      for (const Step& st : data.histories[h].steps)
        if (st.action >= f.num_actions() || st.observation >= f.num_observations())
          throw UsageError(fmt::format("{} (history {}) uses action {} and observation {}, but controller '{}' has {} actions and {} observations",
                                       data_name, h + 1, st.action, st.observation, path, f.num_actions(), f.num_observations()));
    out.push_back(scored_policy(path, std::move(f)));
  };
  for (const std::string& a : args) {
    if (fs::is_directory(a)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::recursive_directory_iterator(a))
        if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      const auto before = out.size();
      for (const fs::path& f : files)
        if (f.filename().string().rfind("policy_", 0) == 0) add(f.string());
      if (out.size() == before) throw UsageError(fmt::format("directory '{}' holds no controller (policy_*.json)", a));
    } else {
      add(a);
    }
  }
  return out;
}

/// The one-node controller of the training actions (counts with a Jeffreys (½) prior).
Fsc one_node_controller(const Dataset& train, int num_actions, int num_observations) {
  Eigen::MatrixXd psi = Eigen::MatrixXd::Constant(1, num_actions, 0.5);
  for (const History& h : train.histories)
    for (const Step& st : h.steps)
      if (st.action < num_actions) psi(0, st.action) += 1;
  return Fsc::from_action_independent(psi / psi.sum(), std::vector<Eigen::MatrixXd>(static_cast<std::size_t>(num_observations), Eigen::MatrixXd::Ones(1, 1)),
                                      Eigen::VectorXd::Ones(1));
}

Dataset read_histories(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(fmt::format("cannot open history file '{}'", path));
  Dataset d = Dataset::read_jsonl(in, path);
  if (d.num_steps() == 0) throw UsageError(fmt::format("'{}' holds no steps to score", path));
  return d;
}

/// Every model a MODEL argument names: a .POMDP file or builtin:NAME, or a directory (every
/// .POMDP below it, in path order — `ppi posterior model --out DIR` writes DIR/samples/*.POMDP).
std::vector<NamedModel> collect_models(const std::vector<std::string>& args) {
  std::vector<NamedModel> models;
  for (const std::string& a : args) {
    if (fs::is_directory(a)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::recursive_directory_iterator(a))
        if (e.is_regular_file() && e.path().extension() == ".POMDP") files.push_back(e.path());
      if (files.empty()) throw UsageError(fmt::format("directory '{}' holds no .POMDP model", a));
      std::sort(files.begin(), files.end());
      for (const fs::path& f : files) models.push_back({f.string(), load_problem(f.string())});
    } else {
      models.push_back({a, load_problem(a)});
    }
  }
  return models;
}

/// Refuses a model whose action or observation sets cannot hold the histories' symbols.
void check_fits(const NamedModel& m, const Dataset& data, const std::string& data_name) {
  for (std::size_t h = 0; h < data.histories.size(); ++h)
    for (const Step& st : data.histories[h].steps)
      if (st.action >= m.pomdp.num_actions() || st.observation >= m.pomdp.num_observations())
        throw UsageError(fmt::format("{} (history {}) uses action {} and observation {}, but model '{}' has {} actions and {} observations",
                                     data_name, h + 1, st.action, st.observation, m.name, m.pomdp.num_actions(),
                                     m.pomdp.num_observations()));
}

/// The one-state model of the training data: p(o | a) by counts with a Jeffreys (½) prior.
Pomdp one_state_model(const Dataset& train, int num_actions, int num_observations) {
  Pomdp p;
  p.state_names = {"all"};
  p.action_names = numbered_names("a", num_actions);
  p.observation_names = numbered_names("o", num_observations);
  p.start = Eigen::VectorXd::Ones(1);
  p.R = Eigen::MatrixXd::Zero(1, num_actions);
  std::vector<Eigen::MatrixXd> counts(static_cast<std::size_t>(num_actions), Eigen::MatrixXd::Constant(1, num_observations, 0.5));
  for (const History& h : train.histories)
    for (const Step& st : h.steps)
      if (st.action < num_actions && st.observation < num_observations) counts[static_cast<std::size_t>(st.action)](0, st.observation) += 1;
  for (Eigen::MatrixXd& c : counts) {
    p.T.push_back(sparse_rows(Eigen::MatrixXd::Ones(1, 1)));
    p.O.push_back(sparse_cols(c / c.sum()));
  }
  p.validate();
  return p;
}

/// The log-likelihood of every held-out history under one model or controller.
std::vector<double> per_history(const Scored& m, const Dataset& d) {
  std::vector<double> ll;
  ll.reserve(d.histories.size());
  for (const History& h : d.histories) ll.push_back(m.log_likelihood(h));
  return ll;
}

double per_step(const std::vector<double>& ll, int steps) {
  double s = 0;
  for (double x : ll) s += x;
  return s / steps;
}

std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.4f}", x) : std::string(x < 0 ? "-inf" : "nan"); }

}  // namespace

Action add_score_command(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::vector<std::string> models;
    std::string histories, train, reference;
    bool policies = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("models", o->models,
                 "World models: .POMDP files, builtin:NAME, or directories (every .POMDP below, e.g. a 'ppi posterior model --out' "
                 "directory); with --policies, controllers: ppi-fsc JSON files or directories (every policy_*.json below)")
      ->required();
  app.add_option("--histories", o->histories, "Held-out histories (JSON Lines, as 'ppi simulate' writes them)")->required();
  app.add_option("--train", o->train,
                 "The training histories: adds the one-state model (--policies: the one-node controller) fitted to them, the floor of the gap");
  app.add_option("--reference", o->reference,
                 "The true model (.POMDP or builtin:NAME; --policies: a controller file): adds its score, the ceiling of the gap");
  app.add_flag("--policies", o->policies,
               "Score controllers by the held-out log p(a | history) of the actions given the observations (e.g. 'ppi posterior policy' samples)");
  return [o, &g] {
    const Dataset held = read_histories(o->histories);
    const int steps = held.num_steps();
    std::vector<Scored> models;
    if (o->policies) {
      models = collect_policies(o->models, held, o->histories);
    } else {
      for (NamedModel& m : collect_models(o->models)) {
        check_fits(m, held, o->histories);
        models.push_back(scored_model(m.name, std::move(m.pomdp)));
      }
    }
    const int num_actions = models.front().num_actions, num_observations = models.front().num_observations;
    const char* what = o->policies ? "log p(a | o)" : "log p(o | a)";

    std::vector<std::vector<double>> ll(models.size());
    parallel_for(static_cast<int>(models.size()), g.threads, [&](int i) { ll[static_cast<std::size_t>(i)] = per_history(models[static_cast<std::size_t>(i)], held); });
    std::vector<double> scores;
    for (const auto& v : ll) scores.push_back(per_step(v, steps));
    // The mixture: log (1/n) Σ_i p_i(h) per history, the posterior predictive of equal-weight samples.
    double mixture = 0;
    for (std::size_t h = 0; h < held.histories.size(); ++h) {
      std::vector<double> x;
      for (const auto& v : ll) x.push_back(v[h]);
      mixture += dist::log_sum_exp(x) - std::log(static_cast<double>(x.size()));
    }
    mixture /= steps;
    std::vector<double> finite;
    for (double s : scores)
      if (std::isfinite(s)) finite.push_back(s);
    const double mean = finite.empty() ? -std::numeric_limits<double>::infinity() : per_step(finite, static_cast<int>(finite.size()));

    nlohmann::json j = {{"histories", o->histories}, {"episodes", held.histories.size()}, {"steps", steps},
                        {"scored", o->policies ? "actions" : "observations"}};
    std::optional<double> floor, ceiling;
    if (!o->train.empty()) {
      const Dataset train = read_histories(o->train);
      const Scored one = o->policies ? scored_policy("one node", one_node_controller(train, num_actions, num_observations))
                                     : scored_model("one state", one_state_model(train, num_actions, num_observations));
      floor = per_step(per_history(one, held), steps);
      j[o->policies ? "one_node" : "one_state"] = {{"train", o->train}, {"score", *floor}};
    }
    if (!o->reference.empty()) {
      Scored truth;
      if (o->policies) {
        truth = collect_policies({o->reference}, held, o->histories).front();
      } else {
        NamedModel t{o->reference, load_problem(o->reference)};
        check_fits(t, held, o->histories);
        truth = scored_model(o->reference, std::move(t.pomdp));
      }
      ceiling = per_step(per_history(truth, held), steps);
      j["reference"] = {{"model", o->reference}, {"score", *ceiling}};
    }
    const auto share = [&](double s) { return (s - *floor) / (*ceiling - *floor); };
    nlohmann::json per_model = nlohmann::json::array();
    for (std::size_t i = 0; i < models.size(); ++i)
      per_model.push_back({{"model", models[i].name}, {o->policies ? "nodes" : "states", models[i].size}, {"score", num(scores[i])}});
    j["models"] = {{"count", models.size()},
                   {"impossible", models.size() - finite.size()},
                   {"mean", mean},
                   {"mixture", mixture},
                   {"min", finite.empty() ? mean : *std::min_element(finite.begin(), finite.end())},
                   {"max", finite.empty() ? mean : *std::max_element(finite.begin(), finite.end())},
                   {"each", per_model}};
    if (floor && ceiling && *ceiling > *floor) j["gap_recovered"] = {{"mean", share(mean)}, {"mixture", share(mixture)}};

    if (g.json) {
      emit_json(j);
      return 0;
    }
    say(g, fmt::format("held-out {} per step: {} ({} episodes, {} steps)\n", what, o->histories, held.histories.size(), steps));
    if (ceiling) say(g, fmt::format("  {} {:<30} {}\n", o->policies ? "reference " : "true model", o->reference, num(*ceiling)));
    if (floor)
      say(g, o->policies ? fmt::format("  one-node controller of {:<18} {}\n", o->train, num(*floor))
                         : fmt::format("  one-state model of {:<22} {}\n", o->train, num(*floor)));
    const char* unit = o->policies ? "controllers" : "models";
    if (models.size() == 1) {
      say(g, fmt::format("  {} {:<35} {}\n", o->policies ? "controller" : "model", models[0].name, num(scores[0])));
    } else {
      say(g, fmt::format("  {} {}: mean {}  (min {}, max {})  mixture {}\n", models.size(), unit, num(mean),
                         num(j["models"]["min"].get<double>()), num(j["models"]["max"].get<double>()), num(mixture)));
    }
    if (models.size() != finite.size())
      say(g, fmt::format("  {} {}(s) give a held-out history probability 0 (left out of the mean)\n", models.size() - finite.size(),
                         o->policies ? "controller" : "model"));
    if (j.contains("gap_recovered"))
      say(g, fmt::format("  share of the gap recovered: {:.3f} (mean of the {}), {:.3f} (mixture)\n", share(mean), unit, share(mixture)));
    return 0;
  };
}

}  // namespace ppi::cli
