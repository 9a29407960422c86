#include "inference/forward_search.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "inference/distributions.hpp"
#include "runtime/belief.hpp"

namespace ppi {
namespace {

std::string model_name(std::size_t i) { return "forward_search: model " + std::to_string(i); }

void validate_inputs(const std::vector<SearchModel>& models, const std::vector<Eigen::VectorXd>& beliefs,
                     const Eigen::VectorXd& weights, const ForwardSearchOptions& options) {
  if (options.depth < 0)
    throw std::invalid_argument("forward_search: the depth must be >= 0 (got " + std::to_string(options.depth) + ")");
  if (options.branching < 1)
    throw std::invalid_argument("forward_search: the branching must be >= 1 (got " + std::to_string(options.branching) + ")");
  if (models.empty()) throw std::invalid_argument("forward_search: at least one model is needed");
  if (beliefs.size() != models.size())
    throw std::invalid_argument("forward_search: " + std::to_string(models.size()) + " models but " +
                                std::to_string(beliefs.size()) + " beliefs (one per model expected)");
  if (static_cast<std::size_t>(weights.size()) != models.size())
    throw std::invalid_argument("forward_search: " + std::to_string(models.size()) + " models but " +
                                std::to_string(weights.size()) + " weights (one per model expected)");
  double total = 0;
  for (Eigen::Index i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0)
      throw std::invalid_argument("forward_search: weight " + std::to_string(i) + " is " + std::to_string(weights[i]) +
                                  "; weights must be finite and >= 0");
    total += weights[i];
  }
  if (!(std::abs(total - 1.0) <= 1e-6))
    throw std::invalid_argument("forward_search: the weights sum to " + std::to_string(total) + ", not 1 (normalise them first)");
  const Pomdp* first = nullptr;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const SearchModel& m = models[i];
    if (m.model == nullptr || m.values == nullptr)
      throw std::invalid_argument(model_name(i) + " has a null model or value function");
    const Pomdp& p = *m.model;
    const int S = p.num_states();
    if (m.values->empty()) throw std::invalid_argument(model_name(i) + " has an empty alpha-vector set");
    if (m.values->num_states() != S)
      throw std::invalid_argument(model_name(i) + " has " + std::to_string(S) + " states but its alpha vectors have " +
                                  std::to_string(m.values->num_states()));
    if (static_cast<int>(p.T.size()) != p.num_actions() || static_cast<int>(p.O.size()) != p.num_actions() ||
        p.R.rows() != S || p.R.cols() != p.num_actions())
      throw std::invalid_argument(model_name(i) + " is not a consistent POMDP (T, O or R has the wrong size)");
    const Eigen::VectorXd& b = beliefs[i];
    if (b.size() != S)
      throw std::invalid_argument(model_name(i) + " has " + std::to_string(S) + " states but its belief has " +
                                  std::to_string(b.size()) + " entries");
    if (!b.allFinite() || (b.array() < 0).any() || !(std::abs(b.sum() - 1.0) <= 1e-6))
      throw std::invalid_argument(model_name(i) + ": the belief is not a probability vector (finite, >= 0, summing to 1)");
    if (first == nullptr) {
      first = &p;
      continue;
    }
    if (p.num_actions() != first->num_actions() || p.num_observations() != first->num_observations())
      throw std::invalid_argument(model_name(i) + " has " + std::to_string(p.num_actions()) + " actions and " +
                                  std::to_string(p.num_observations()) + " observations; model 0 has " +
                                  std::to_string(first->num_actions()) + " and " +
                                  std::to_string(first->num_observations()) + " (all models must share them)");
    if (std::abs(p.discount - first->discount) > 1e-12)
      throw std::invalid_argument(model_name(i) + " has discount " + std::to_string(p.discount) + " but model 0 has " +
                                  std::to_string(first->discount) + " (the search needs one common discount)");
  }
}

class Search {
 public:
  Search(const std::vector<SearchModel>& models, int branching, Rng& rng)
      : models_(models), branching_(branching), rng_(rng) {
    const Pomdp& p = *models_.front().model;
    A_ = p.num_actions();
    O_ = p.num_observations();
    discount_ = p.discount;
  }

  /// score(·, a, d) for every action a.
  Eigen::VectorXd scores(const std::vector<Eigen::VectorXd>& b, const std::vector<double>& w, int d) {
    const std::size_t M = models_.size();
    Eigen::VectorXd out = Eigen::VectorXd::Zero(A_);
    if (d == 0) {
      for (std::size_t i = 0; i < M; ++i)
        if (w[i] > 0) out += w[i] * models_[i].values->q_values(*models_[i].model, b[i]);
      return out;
    }
    std::vector<Eigen::VectorXd> pred(M);
    Eigen::MatrixXd p(static_cast<Eigen::Index>(M), O_);  // p(i, o) = P_i(o | b_i, a)
    std::vector<double> pbar(static_cast<std::size_t>(O_)), mass(static_cast<std::size_t>(O_));
    std::vector<int> drawn;
    std::vector<Eigen::VectorXd> b2(M);
    std::vector<double> w2(M);
    for (int a = 0; a < A_; ++a) {
      double rbar = 0;
      p.setZero();
      for (std::size_t i = 0; i < M; ++i) {
        if (!(w[i] > 0)) continue;
        const Pomdp& m = *models_[i].model;
        rbar += w[i] * b[i].dot(m.R.col(a));
        pred[i] = predict(m, b[i], a);
        const ObservationMatrix& O = m.O[static_cast<std::size_t>(a)];
        for (int o = 0; o < O_; ++o) {
          double po = 0;
          for (ObservationMatrix::InnerIterator it(O, o); it; ++it) po += pred[i][it.row()] * it.value();
          p(static_cast<Eigen::Index>(i), o) = po;
        }
      }
      int positive = 0;
      for (int o = 0; o < O_; ++o) {
        double s = 0;
        for (std::size_t i = 0; i < M; ++i)
          if (w[i] > 0) s += w[i] * p(static_cast<Eigen::Index>(i), o);
        pbar[static_cast<std::size_t>(o)] = s;
        if (s > 0) ++positive;
      }
      // K distinct observations from p̄ without replacement (all of them when at most K are possible).
      drawn.clear();
      if (positive <= branching_) {
        for (int o = 0; o < O_; ++o)
          if (pbar[static_cast<std::size_t>(o)] > 0) drawn.push_back(o);
      } else {
        mass = pbar;
        for (int k = 0; k < branching_; ++k) {
          double total = 0;
          for (double v : mass) total += v;
          const int o = dist::categorical(rng_, mass, O_, total);
          drawn.push_back(o);
          mass[static_cast<std::size_t>(o)] = 0;
        }
      }
      double norm = 0;
      for (int o : drawn) norm += pbar[static_cast<std::size_t>(o)];
      double future = 0;
      for (int o : drawn) {
        const double po = pbar[static_cast<std::size_t>(o)];
        for (std::size_t i = 0; i < M; ++i) {
          const double pio = w[i] > 0 ? p(static_cast<Eigen::Index>(i), o) : 0.0;
          if (!(pio > 0)) {  // impossible under model i: it drops out of this branch
            w2[i] = 0;
            b2[i] = b[i];
            continue;
          }
          w2[i] = w[i] * pio / po;
          const ObservationMatrix& O = models_[i].model->O[static_cast<std::size_t>(a)];
          b2[i] = Eigen::VectorXd::Zero(pred[i].size());
          for (ObservationMatrix::InnerIterator it(O, o); it; ++it) b2[i][it.row()] = pred[i][it.row()] * it.value() / pio;
        }
        future += (po / norm) * scores(b2, w2, d - 1).maxCoeff();
      }
      out[a] = rbar + discount_ * future;
    }
    return out;
  }

 private:
  const std::vector<SearchModel>& models_;
  int branching_;
  Rng& rng_;
  int A_ = 0, O_ = 0;
  double discount_ = 0;
};

}  // namespace

Eigen::VectorXd forward_search_scores(const std::vector<SearchModel>& models, const std::vector<Eigen::VectorXd>& beliefs,
                                      const Eigen::VectorXd& weights, const ForwardSearchOptions& options, Rng& rng) {
  validate_inputs(models, beliefs, weights, options);
  Search search(models, options.branching, rng);
  const std::vector<double> w(weights.data(), weights.data() + weights.size());
  if (options.depth == 0) return search.scores(beliefs, w, 0);  // deterministic: no repetition needed
  Eigen::VectorXd total = Eigen::VectorXd::Zero(models.front().model->num_actions());
  for (int rep = 0; rep < options.branching; ++rep) total += search.scores(beliefs, w, options.depth);
  return total / options.branching;
}

int forward_search_action(const std::vector<SearchModel>& models, const std::vector<Eigen::VectorXd>& beliefs,
                          const Eigen::VectorXd& weights, const ForwardSearchOptions& options, Rng& rng) {
  const Eigen::VectorXd s = forward_search_scores(models, beliefs, weights, options, rng);
  int best = 0;
  for (int a = 1; a < s.size(); ++a)
    if (s[a] > s[best]) best = a;
  return best;
}

}  // namespace ppi
