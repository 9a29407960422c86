#include "runtime/fsc.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace ppi {
namespace {

using Json = nlohmann::json;

// Checks that `v` is a probability vector; returns "" or a description of the problem.
template <class Vec>
std::string distribution_problem(const Vec& v, double tol) {
  double sum = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double x = v[i];
    if (!std::isfinite(x)) return fmt::format("has a non-finite entry {} at index {}", x, i);
    if (x < 0) return fmt::format("has a negative entry {} at index {}", x, i);
    sum += x;
  }
  if (std::abs(sum - 1.0) > tol) return fmt::format("sums to {}, not 1", sum);
  return "";
}

void require_counts(int nodes, int actions, int observations) {
  if (nodes < 1 || actions < 1 || observations < 1)
    throw std::invalid_argument(fmt::format(
        "an FSC needs at least one node, action and observation (got {} nodes, {} actions, {} observations)", nodes,
        actions, observations));
}

int get_count(const Json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number_integer())
    throw std::invalid_argument(fmt::format("FSC JSON: missing integer \"{}\"", key));
  return j[key].get<int>();
}

const Json& get_array(const Json& j, const std::string& what, std::size_t size) {
  if (!j.is_array()) throw std::invalid_argument(fmt::format("FSC JSON: {} must be an array", what));
  if (j.size() != size)
    throw std::invalid_argument(fmt::format("FSC JSON: {} has {} entries, expected {}", what, j.size(), size));
  return j;
}

double get_number(const Json& j, const std::string& what) {
  if (!j.is_number()) throw std::invalid_argument(fmt::format("FSC JSON: {} must be a number", what));
  return j.get<double>();
}

Eigen::VectorXd get_vector(const Json& j, const std::string& what, int size) {
  const Json& a = get_array(j, what, static_cast<std::size_t>(size));
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = get_number(a[static_cast<std::size_t>(i)], fmt::format("{}[{}]", what, i));
  return v;
}

Json to_array(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

Fsc::Fsc(int nodes, int actions, int observations) : num_observations_(observations) {
  require_counts(nodes, actions, observations);
  psi_ = Eigen::MatrixXd::Constant(nodes, actions, 1.0 / actions);
  eta_.assign(static_cast<std::size_t>(actions) * observations, Eigen::MatrixXd::Constant(nodes, nodes, 1.0 / nodes));
  start_ = Eigen::VectorXd::Constant(nodes, 1.0 / nodes);
}

Fsc Fsc::from_action_independent(Eigen::MatrixXd psi, const std::vector<Eigen::MatrixXd>& eta_by_observation,
                                 Eigen::VectorXd start) {
  const int N = static_cast<int>(psi.rows()), A = static_cast<int>(psi.cols());
  const int Z = static_cast<int>(eta_by_observation.size());
  Fsc f(N, A, Z);
  for (int o = 0; o < Z; ++o) {
    const auto& m = eta_by_observation[static_cast<std::size_t>(o)];
    if (m.rows() != N || m.cols() != N)
      throw std::invalid_argument(
          fmt::format("FSC β for observation {} is {}x{}, expected {}x{}", o, m.rows(), m.cols(), N, N));
    f.set_eta_all_actions(o, m);
  }
  if (start.size() != N)
    throw std::invalid_argument(fmt::format("FSC start distribution has {} entries, expected {}", start.size(), N));
  f.psi_ = std::move(psi);
  f.start_ = std::move(start);
  f.validate();
  return f;
}

Fsc Fsc::deterministic(int actions, const std::vector<int>& action, const std::vector<std::vector<int>>& next,
                       int start_node) {
  const int N = static_cast<int>(action.size());
  if (N < 1 || next.size() != action.size())
    throw std::invalid_argument("a deterministic FSC needs one action and one successor list per node");
  const int Z = static_cast<int>(next[0].size());
  Fsc f(N, actions, Z);
  f.psi_.setZero();
  for (auto& m : f.eta_) m.setZero();
  for (int n = 0; n < N; ++n) {
    if (action[static_cast<std::size_t>(n)] < 0 || action[static_cast<std::size_t>(n)] >= actions)
      throw std::invalid_argument(
          fmt::format("FSC node {} takes action {}, outside [0, {})", n, action[static_cast<std::size_t>(n)], actions));
    f.psi_(n, action[static_cast<std::size_t>(n)]) = 1.0;
    const auto& nx = next[static_cast<std::size_t>(n)];
    if (static_cast<int>(nx.size()) != Z)
      throw std::invalid_argument(fmt::format("FSC node {} has {} successors, expected {}", n, nx.size(), Z));
    for (int o = 0; o < Z; ++o) {
      const int m = nx[static_cast<std::size_t>(o)];
      if (m < 0 || m >= N)
        throw std::invalid_argument(
            fmt::format("FSC node {} moves to node {} after observation {}, outside [0, {})", n, m, o, N));
      for (int a = 0; a < actions; ++a) f.eta(a, o)(n, m) = 1.0;
    }
  }
  if (start_node < 0 || start_node >= N)
    throw std::invalid_argument(fmt::format("FSC start node {} is outside [0, {})", start_node, N));
  f.start_.setZero();
  f.start_[start_node] = 1.0;
  return f;
}

void Fsc::set_eta_all_actions(int o, const Eigen::MatrixXd& m) {
  for (int a = 0; a < num_actions(); ++a) eta(a, o) = m;
}

bool Fsc::action_independent(double tol) const {
  for (int a = 1; a < num_actions(); ++a)
    for (int o = 0; o < num_observations_; ++o)
      if ((eta(a, o) - eta(0, o)).cwiseAbs().maxCoeff() > tol) return false;
  return true;
}

std::vector<Eigen::MatrixXd> Fsc::action_averaged_eta() const {
  const int N = num_nodes();
  std::vector<Eigen::MatrixXd> out(static_cast<std::size_t>(num_observations_), Eigen::MatrixXd::Zero(N, N));
  for (int o = 0; o < num_observations_; ++o)
    for (int a = 0; a < num_actions(); ++a) out[static_cast<std::size_t>(o)] += psi_.col(a).asDiagonal() * eta(a, o);
  return out;
}

Fsc Fsc::action_averaged() const {
  Fsc f = *this;
  const auto avg = action_averaged_eta();
  for (int o = 0; o < num_observations_; ++o) f.set_eta_all_actions(o, avg[static_cast<std::size_t>(o)]);
  return f;
}

int Fsc::add_node(const Eigen::VectorXd& psi_row, const Eigen::MatrixXd& eta_rows) {
  const int N = num_nodes(), A = num_actions(), Z = num_observations_;
  if (psi_row.size() != A)
    throw std::invalid_argument(fmt::format("new FSC node: π row has {} entries, expected {}", psi_row.size(), A));
  if (eta_rows.rows() != A * Z || eta_rows.cols() != N + 1)
    throw std::invalid_argument(
        fmt::format("new FSC node: β rows are {}x{}, expected {}x{}", eta_rows.rows(), eta_rows.cols(), A * Z, N + 1));
  psi_.conservativeResize(N + 1, Eigen::NoChange);
  psi_.row(N) = psi_row.transpose();
  for (int a = 0; a < A; ++a)
    for (int o = 0; o < Z; ++o) {
      Eigen::MatrixXd& m = eta(a, o);
      m.conservativeResize(N + 1, N + 1);
      m.col(N).head(N).setZero();
      m.row(N) = eta_rows.row(index(a, o));
    }
  start_.conservativeResize(N + 1);
  start_[N] = 0.0;
  return N;
}

void Fsc::validate(double tol) const {
  const int N = num_nodes(), A = num_actions(), Z = num_observations_;
  require_counts(N, A, Z);
  if (static_cast<int>(eta_.size()) != A * Z)
    throw std::invalid_argument(
        fmt::format("FSC has {} β matrices, expected {} (actions × observations)", eta_.size(), A * Z));
  if (start_.size() != N)
    throw std::invalid_argument(fmt::format("FSC start distribution has {} entries, expected {}", start_.size(), N));
  if (auto p = distribution_problem(start_, tol); !p.empty())
    throw std::invalid_argument("FSC start distribution " + p);
  for (int n = 0; n < N; ++n)
    if (auto p = distribution_problem(psi_.row(n), tol); !p.empty())
      throw std::invalid_argument(fmt::format("FSC π(·|n={}) (action distribution of node {}) {}", n, n, p));
  for (int a = 0; a < A; ++a)
    for (int o = 0; o < Z; ++o) {
      const auto& m = eta(a, o);
      if (m.rows() != N || m.cols() != N)
        throw std::invalid_argument(fmt::format("FSC β for action {}, observation {} is {}x{}, expected {}x{}", a, o,
                                                m.rows(), m.cols(), N, N));
      // Whole-matrix checks first (contiguous in memory); the row-by-row diagnosis only on a fault.
      if (m.allFinite() && (m.array() >= 0).all() && ((m.rowwise().sum().array() - 1.0).abs() <= tol).all()) continue;
      for (int n = 0; n < N; ++n)
        if (auto p = distribution_problem(m.row(n), tol); !p.empty())
          throw std::invalid_argument(fmt::format("FSC β(·|n={}, a={}, o={}) (node transition) {}", n, a, o, p));
    }
}

void Fsc::check_shape(int actions, int observations) const {
  if (num_actions() != actions || num_observations_ != observations)
    throw std::invalid_argument(fmt::format("FSC has {} actions and {} observations but the POMDP has {} and {}",
                                            num_actions(), num_observations_, actions, observations));
}

Json Fsc::to_json() const {
  const int N = num_nodes(), A = num_actions(), Z = num_observations_;
  Json j;
  j["format"] = "ppi-fsc";
  j["version"] = 1;
  j["nodes"] = N;
  j["actions"] = A;
  j["observations"] = Z;
  j["start"] = to_array(start_);
  Json pi = Json::array();
  for (int n = 0; n < N; ++n) pi.push_back(to_array(psi_.row(n).transpose()));
  j["pi"] = std::move(pi);
  const bool independent = action_independent(0.0);
  Json beta = Json::array();
  for (int n = 0; n < N; ++n) {
    Json per_node = Json::array();
    for (int a = 0; a < (independent ? 1 : A); ++a) {
      Json per_action = Json::array();
      for (int o = 0; o < Z; ++o) per_action.push_back(to_array(eta(a, o).row(n).transpose()));
      if (independent)
        per_node = std::move(per_action);
      else
        per_node.push_back(std::move(per_action));
    }
    beta.push_back(std::move(per_node));
  }
  j[independent ? "beta" : "beta_by_action"] = std::move(beta);
  return j;
}

Fsc Fsc::from_json(const Json& j) {
  if (!j.is_object()) throw std::invalid_argument("FSC JSON: the top level must be an object");
  if (j.contains("format") && j["format"] != "ppi-fsc")
    throw std::invalid_argument(fmt::format("FSC JSON: format is {}, expected \"ppi-fsc\"", j["format"].dump()));
  if (j.contains("version") && j["version"] != 1)
    throw std::invalid_argument(fmt::format("FSC JSON: unsupported version {}", j["version"].dump()));
  const int N = get_count(j, "nodes"), A = get_count(j, "actions"), Z = get_count(j, "observations");
  require_counts(N, A, Z);
  Fsc f(N, A, Z);
  if (!j.contains("start")) throw std::invalid_argument("FSC JSON: missing \"start\"");
  f.start_ = get_vector(j["start"], "start", N);
  if (!j.contains("pi")) throw std::invalid_argument("FSC JSON: missing \"pi\"");
  const Json& pi = get_array(j["pi"], "pi", static_cast<std::size_t>(N));
  for (int n = 0; n < N; ++n) f.psi_.row(n) = get_vector(pi[static_cast<std::size_t>(n)], fmt::format("pi[{}]", n), A);
  const bool has_beta = j.contains("beta"), has_by_action = j.contains("beta_by_action");
  if (has_beta == has_by_action)
    throw std::invalid_argument(
        "FSC JSON: give exactly one of \"beta\" ([n][o][n']) and \"beta_by_action\" ([n][a][o][n'])");
  if (has_beta) {
    const Json& beta = get_array(j["beta"], "beta", static_cast<std::size_t>(N));
    for (int n = 0; n < N; ++n) {
      const Json& per_node =
          get_array(beta[static_cast<std::size_t>(n)], fmt::format("beta[{}]", n), static_cast<std::size_t>(Z));
      for (int o = 0; o < Z; ++o) {
        const Eigen::VectorXd row =
            get_vector(per_node[static_cast<std::size_t>(o)], fmt::format("beta[{}][{}]", n, o), N);
        for (int a = 0; a < A; ++a) f.eta(a, o).row(n) = row.transpose();
      }
    }
  } else {
    const Json& beta = get_array(j["beta_by_action"], "beta_by_action", static_cast<std::size_t>(N));
    for (int n = 0; n < N; ++n) {
      const Json& per_node = get_array(beta[static_cast<std::size_t>(n)], fmt::format("beta_by_action[{}]", n),
                                       static_cast<std::size_t>(A));
      for (int a = 0; a < A; ++a) {
        const Json& per_action = get_array(per_node[static_cast<std::size_t>(a)],
                                           fmt::format("beta_by_action[{}][{}]", n, a), static_cast<std::size_t>(Z));
        for (int o = 0; o < Z; ++o)
          f.eta(a, o).row(n) =
              get_vector(per_action[static_cast<std::size_t>(o)], fmt::format("beta_by_action[{}][{}][{}]", n, a, o), N)
                  .transpose();
      }
    }
  }
  f.validate();
  return f;
}

std::string Fsc::to_json_text(int indent) const { return to_json().dump(indent) + "\n"; }

Fsc Fsc::read_json(std::string_view text, const std::string& name) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte counts from 1 and points at the character that broke the parse.
    const std::size_t at = e.byte > 0 ? std::min<std::size_t>(e.byte - 1, text.size()) : 0;
    int line = 1, col = 1;
    for (std::size_t i = 0; i < at; ++i) {
      if (text[i] == '\n')
        ++line, col = 1;
      else
        ++col;
    }
    throw InputError({name, line, col}, std::string("malformed FSC JSON: ") + e.what(), source_line_of(text, line));
  } catch (const Json::exception& e) {  // e.g. a number too large for a double (nlohmann gives no position)
    throw InputError({name, 1, 1}, std::string("malformed FSC JSON: ") + e.what(), source_line_of(text, 1));
  }
  try {
    return from_json(j);
  } catch (const std::invalid_argument& e) {
    throw UsageError(fmt::format("{}: error: {}", name, e.what()));
  } catch (const Json::exception& e) {  // a field of the wrong JSON type
    throw UsageError(fmt::format("{}: error: {}", name, e.what()));
  }
}

Fsc Fsc::read_json_file(const std::string& path) {
  const auto text = read_file(path);
  if (!text) throw UsageError(fmt::format("cannot open FSC file '{}'", path));
  return read_json(*text, path);
}

bool Fsc::operator==(const Fsc& other) const {
  return num_observations_ == other.num_observations_ && psi_ == other.psi_ && eta_ == other.eta_ &&
         start_ == other.start_;
}

// ---------------------------------------------------------------------------------------------

FscNodeFilter::FscNodeFilter(const Fsc& fsc) : fsc_(fsc), b_(fsc.start()) {}

void FscNodeFilter::reset() {
  b_ = fsc_.start();
  impossible_ = false;
}

double FscNodeFilter::condition_on_action(int a) {
  if (a < 0 || a >= fsc_.num_actions())
    throw std::invalid_argument(fmt::format("action {} is outside [0, {})", a, fsc_.num_actions()));
  constexpr double minus_inf = -std::numeric_limits<double>::infinity();
  if (impossible_) return minus_inf;
  b_ = b_.cwiseProduct(fsc_.psi().col(a));
  const double c = b_.sum();
  if (!(c > 0)) {
    impossible_ = true;
    return minus_inf;
  }
  b_ /= c;
  return std::log(c);
}

void FscNodeFilter::advance(int a, int o) {
  if (o < 0 || o >= fsc_.num_observations())
    throw std::invalid_argument(fmt::format("observation {} is outside [0, {})", o, fsc_.num_observations()));
  if (impossible_) return;
  b_ = (b_.transpose() * fsc_.eta(a, o)).transpose();
  b_ /= b_.sum();  // rows are stochastic: only removes rounding drift
}

double FscNodeFilter::step(int a, int o) {
  const double ll = condition_on_action(a);
  advance(a, o);
  return ll;
}

Eigen::VectorXd FscNodeFilter::action_distribution() const { return (b_.transpose() * fsc_.psi()).transpose(); }

double action_log_likelihood(const Fsc& fsc, const std::vector<int>& actions, const std::vector<int>& observations) {
  if (actions.size() != observations.size())
    throw std::invalid_argument(
        fmt::format("{} actions but {} observations in one history", actions.size(), observations.size()));
  FscNodeFilter filter(fsc);
  double ll = 0;
  for (std::size_t t = 0; t < actions.size(); ++t) {
    ll += filter.step(actions[t], observations[t]);
    if (filter.impossible()) return -std::numeric_limits<double>::infinity();
  }
  return ll;
}

double action_log_likelihood(const Fsc& fsc, const History& history) {
  FscNodeFilter filter(fsc);
  double ll = 0;
  for (const Step& s : history.steps) {
    ll += filter.step(s.action, s.observation);
    if (filter.impossible()) return -std::numeric_limits<double>::infinity();
  }
  return ll;
}

double action_log_likelihood(const Fsc& fsc, const Dataset& data) {
  double ll = 0;
  for (const History& h : data.histories) ll += action_log_likelihood(fsc, h);
  return ll;
}

// ---------------------------------------------------------------------------------------------

FscController::FscController(Fsc fsc) : fsc_(std::move(fsc)) { fsc_.validate(); }

void FscController::reset(Rng& rng) { node_ = sample_index(rng, fsc_.start(), 1.0); }

int FscController::act(Rng& rng) { return sample_index(rng, fsc_.psi().row(node_), 1.0); }

void FscController::observe(int action, int observation, Rng& rng) {
  node_ = sample_index(rng, fsc_.eta(action, observation).row(node_), 1.0);
}

}  // namespace ppi
