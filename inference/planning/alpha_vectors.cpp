#include "inference/planning/alpha_vectors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>

#include "runtime/belief.hpp"
#include "runtime/diagnostic.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PPI_LOOKAHEAD_AVX2 1
#include <immintrin.h>
#endif

namespace ppi {
namespace {

// y += a·x, element by element: a product, then a sum, each rounded once, as Eigen's baseline
// SSE2 code does it. The AVX2 version (picked at run time; no FMA, which would round once
// instead of twice) gives the same bits four at a time.
void axpy_portable(double* y, const double* x, double a, Eigen::Index n) {
  Eigen::Map<Eigen::VectorXd>(y, n).noalias() += a * Eigen::Map<const Eigen::VectorXd>(x, n);
}
#ifdef PPI_LOOKAHEAD_AVX2
__attribute__((target("avx2"))) void axpy_avx2(double* y, const double* x, double a, Eigen::Index n) {
  const __m256d va = _mm256_set1_pd(a);
  Eigen::Index i = 0;
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(y + i, _mm256_add_pd(_mm256_loadu_pd(y + i), _mm256_mul_pd(va, _mm256_loadu_pd(x + i))));
  for (; i < n; ++i) y[i] += a * x[i];
}
#endif
using Axpy = void (*)(double*, const double*, double, Eigen::Index);
Axpy pick_axpy() {
#ifdef PPI_LOOKAHEAD_AVX2
  if (__builtin_cpu_supports("avx2")) return axpy_avx2;
#endif
  return axpy_portable;
}
const Axpy axpy = pick_axpy();

}  // namespace

AlphaVectors::AlphaVectors(Eigen::MatrixXd vectors, std::vector<int> actions)
    : vectors_(std::move(vectors)), actions_(std::move(actions)) {
  transposed_ = vectors_.transpose();
  if (static_cast<std::size_t>(vectors_.cols()) != actions_.size())
    throw std::invalid_argument(fmt::format("alpha vectors: {} vectors but {} actions", vectors_.cols(), actions_.size()));
  for (int a : actions_)
    if (a < 0) throw std::invalid_argument(fmt::format("alpha vectors: negative action {}", a));
  if (!vectors_.allFinite()) throw std::invalid_argument("alpha vectors: an entry is not finite");
}

AlphaVectors AlphaVectors::immediate_reward(const Pomdp& pomdp) {
  std::vector<int> actions(static_cast<std::size_t>(pomdp.num_actions()));
  for (int a = 0; a < pomdp.num_actions(); ++a) actions[static_cast<std::size_t>(a)] = a;
  return AlphaVectors(pomdp.R, std::move(actions));
}

AlphaVectors AlphaVectors::blind_policy(const Pomdp& pomdp) {
  const double g = pomdp.discount;
  if (!(g < 1.0)) throw std::invalid_argument("blind-policy values need a discount below 1");
  const int S = pomdp.num_states(), A = pomdp.num_actions();
  Eigen::MatrixXd V(S, A);
  std::vector<int> actions(static_cast<std::size_t>(A));
  for (int a = 0; a < A; ++a) {
    actions[static_cast<std::size_t>(a)] = a;
    const auto& T = pomdp.T[static_cast<std::size_t>(a)];
    Eigen::VectorXd v = pomdp.R.col(a), next(S);
    const double scale = 1.0 + pomdp.R.col(a).cwiseAbs().maxCoeff() / (1.0 - g);
    double change = 0;
    for (int it = 0; it < 1000000; ++it) {
      next.noalias() = T * v;
      next = pomdp.R.col(a) + g * next;
      change = (next - v).cwiseAbs().maxCoeff();
      v.swap(next);
      if (change <= 1e-12 * scale) break;
    }
    // ‖v − V^a‖∞ ≤ γ/(1−γ)·‖v_k − v_{k−1}‖∞: lowering by it keeps every entry below V^a.
    V.col(a) = v.array() - g / (1.0 - g) * change;
  }
  return AlphaVectors(std::move(V), std::move(actions));
}

AlphaVectors prune_at_beliefs(const AlphaVectors& gamma, const std::vector<Eigen::VectorXd>& beliefs, double tolerance) {
  Eigen::MatrixXd B(gamma.num_states(), static_cast<Eigen::Index>(beliefs.size()));
  for (std::size_t j = 0; j < beliefs.size(); ++j) {
    if (beliefs[j].size() != gamma.num_states())
      throw std::invalid_argument(fmt::format("prune_at_beliefs: belief {} has {} entries, the alpha vectors {} states", j,
                                              beliefs[j].size(), gamma.num_states()));
    B.col(static_cast<Eigen::Index>(j)) = beliefs[j];
  }
  return prune_at_beliefs(gamma, B, tolerance);
}

std::vector<int> kept_at_beliefs(const AlphaVectors& gamma, const Eigen::MatrixXd& beliefs, double tolerance) {
  if (!std::isfinite(tolerance) || tolerance < 0)
    throw std::invalid_argument(fmt::format("prune_at_beliefs: the tolerance must be finite and ≥ 0, not {}", tolerance));
  if (beliefs.rows() != gamma.num_states())
    throw std::invalid_argument(fmt::format("prune_at_beliefs: beliefs have {} states, the alpha vectors {}", beliefs.rows(),
                                            gamma.num_states()));
  const int K = gamma.size();
  const auto N = beliefs.cols();
  std::vector<int> kept;
  if (K <= 1 || N == 0) {
    for (int k = 0; k < K; ++k) kept.push_back(k);
    return kept;
  }
  // α_k covers b when VT(b, k) = α_k·b ≥ cut(b) = max_j α_j·b − tolerance.
  const Eigen::MatrixXd VT = beliefs.transpose() * gamma.vectors();  // N×K
  const Eigen::ArrayXd cut = VT.rowwise().maxCoeff().array() - tolerance;
  std::vector<Eigen::Index> count(static_cast<std::size_t>(K));
  std::vector<int> order(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    count[static_cast<std::size_t>(k)] = (VT.col(k).array() >= cut).count();
    order[static_cast<std::size_t>(k)] = k;
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return count[static_cast<std::size_t>(x)] > count[static_cast<std::size_t>(y)]; });
  std::vector<Eigen::Index> uncovered(static_cast<std::size_t>(N));
  for (Eigen::Index b = 0; b < N; ++b) uncovered[static_cast<std::size_t>(b)] = b;
  std::vector<char> keep(static_cast<std::size_t>(K), 0);
  for (int k : order) {
    if (uncovered.empty()) break;
    const double* v = VT.col(k).data();
    const auto left = std::remove_if(uncovered.begin(), uncovered.end(), [&](Eigen::Index b) { return v[b] >= cut[b]; });
    if (left == uncovered.end()) continue;
    keep[static_cast<std::size_t>(k)] = 1;
    uncovered.erase(left, uncovered.end());
  }
  for (int k = 0; k < K; ++k)
    if (keep[static_cast<std::size_t>(k)]) kept.push_back(k);
  return kept;
}

AlphaVectors subset(const AlphaVectors& gamma, const std::vector<int>& kept) {
  if (static_cast<int>(kept.size()) == gamma.size()) return gamma;
  Eigen::MatrixXd M(gamma.num_states(), static_cast<Eigen::Index>(kept.size()));
  std::vector<int> actions;
  actions.reserve(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    M.col(static_cast<Eigen::Index>(i)) = gamma.vector(kept[i]);
    actions.push_back(gamma.action(kept[i]));
  }
  return AlphaVectors(std::move(M), std::move(actions));
}

AlphaVectors prune_at_beliefs(const AlphaVectors& gamma, const Eigen::MatrixXd& beliefs, double tolerance) {
  return subset(gamma, kept_at_beliefs(gamma, beliefs, tolerance));
}

int AlphaVectors::best_index(const Eigen::VectorXd& b) const {
  if (empty()) throw std::logic_error("best_index on an empty alpha-vector set");
  if (b.size() != vectors_.rows())
    throw std::invalid_argument(fmt::format("belief has {} states, alpha vectors {}", b.size(), vectors_.rows()));
  const Eigen::VectorXd v = vectors_.transpose() * b;
  int best = 0;
  for (int k = 1; k < v.size(); ++k)
    if (v[k] > v[best]) best = k;
  return best;
}

double AlphaVectors::value(const Eigen::VectorXd& b) const { return vectors_.col(best_index(b)).dot(b); }

double AlphaVectors::q_value(const Pomdp& pomdp, const Eigen::VectorXd& b, int a) const {
  if (empty()) throw std::logic_error("q_value on an empty alpha-vector set");
  if (pomdp.num_states() != num_states() || b.size() != num_states())
    throw std::invalid_argument(fmt::format("q_value: model has {} states, belief {}, alpha vectors {}", pomdp.num_states(),
                                            b.size(), num_states()));
  Eigen::VectorXd pred, scores(size());
  return lookahead(pomdp, b, a, pred, scores);
}

double AlphaVectors::lookahead(const Pomdp& pomdp, const Eigen::VectorXd& b, int a, Eigen::VectorXd& pred,
                               Eigen::VectorXd& scores) const {
  pred.noalias() = (b.transpose() * pomdp.T[static_cast<std::size_t>(a)]).transpose();
  const ObservationMatrix& O = pomdp.O[static_cast<std::size_t>(a)];
  double future = 0;
  for (int o = 0; o < O.cols(); ++o) {
    scores.setZero();
    double mass = 0;
    // Columns of Γᵀ are contiguous: each state's K alpha values are one axpy.
    for (ObservationMatrix::InnerIterator it(O, o); it; ++it) {
      const double u = pred[it.row()] * it.value();
      if (u > 0) {
        axpy(scores.data(), transposed_.col(it.row()).data(), u, scores.size());
        mass += u;
      }
    }
    if (mass > 0) future += scores.maxCoeff();  // = P(o|b,a) · max_k α_k·b_{a,o}
  }
  return b.dot(pomdp.R.col(a)) + pomdp.discount * future;
}

Eigen::VectorXd AlphaVectors::q_values(const Pomdp& pomdp, const Eigen::VectorXd& b) const {
  if (empty()) throw std::logic_error("q_value on an empty alpha-vector set");
  if (pomdp.num_states() != num_states() || b.size() != num_states())
    throw std::invalid_argument(fmt::format("q_value: model has {} states, belief {}, alpha vectors {}", pomdp.num_states(),
                                            b.size(), num_states()));
  Eigen::VectorXd q(pomdp.num_actions()), pred, scores(size());
  for (int a = 0; a < pomdp.num_actions(); ++a) q[a] = lookahead(pomdp, b, a, pred, scores);
  return q;
}

nlohmann::json AlphaVectors::to_json(const std::vector<std::string>& action_names) const {
  if (!vectors_.allFinite()) throw std::invalid_argument("alpha vectors: cannot write a non-finite entry as JSON");
  nlohmann::json doc;
  doc["format"] = "ppi-alpha-vectors";
  doc["version"] = 1;
  doc["num_states"] = num_states();
  doc["actions"] = actions_;
  if (!action_names.empty()) {
    nlohmann::json names = nlohmann::json::array();
    for (int a : actions_)
      names.push_back(a < static_cast<int>(action_names.size()) ? action_names[static_cast<std::size_t>(a)] : "");
    doc["action_names"] = std::move(names);
  }
  nlohmann::json vecs = nlohmann::json::array();
  for (int k = 0; k < size(); ++k) {
    nlohmann::json v = nlohmann::json::array();
    for (int s = 0; s < num_states(); ++s) v.push_back(vectors_(s, k));
    vecs.push_back(std::move(v));
  }
  doc["vectors"] = std::move(vecs);
  return doc;
}

AlphaVectors AlphaVectors::from_json(const nlohmann::json& doc, const std::string& name) {
  auto fail = [&](const std::string& why) { return UsageError(fmt::format("{}: not an alpha-vector policy: {}", name, why)); };
  if (!doc.is_object()) throw fail("the document is not a JSON object");
  if (doc.value("format", std::string()) != "ppi-alpha-vectors") throw fail("\"format\" must be \"ppi-alpha-vectors\"");
  if (!doc.contains("version") || !doc["version"].is_number_integer() || doc["version"].get<int>() != 1)
    throw fail("\"version\" must be 1");
  if (!doc.contains("num_states") || !doc["num_states"].is_number_integer() || doc["num_states"].get<long long>() < 0)
    throw fail("\"num_states\" must be a non-negative integer");
  const auto S = doc["num_states"].get<long long>();
  const auto& acts = doc.contains("actions") ? doc["actions"] : nlohmann::json();
  const auto& vecs = doc.contains("vectors") ? doc["vectors"] : nlohmann::json();
  if (!acts.is_array()) throw fail("\"actions\" must be an array");
  if (!vecs.is_array()) throw fail("\"vectors\" must be an array");
  if (acts.size() != vecs.size())
    throw fail(fmt::format("{} actions but {} vectors", acts.size(), vecs.size()));
  const auto K = static_cast<Eigen::Index>(vecs.size());
  Eigen::MatrixXd m(S, K);
  std::vector<int> actions(static_cast<std::size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto& a = acts[static_cast<std::size_t>(k)];
    if (!a.is_number_integer() || a.get<long long>() < 0 || a.get<long long>() > 1'000'000'000)
      throw fail(fmt::format("actions[{}] must be a non-negative integer", k));
    actions[static_cast<std::size_t>(k)] = a.get<int>();
    const auto& v = vecs[static_cast<std::size_t>(k)];
    if (!v.is_array() || static_cast<long long>(v.size()) != S)
      throw fail(fmt::format("vectors[{}] must be an array of {} numbers", k, S));
    for (long long s = 0; s < S; ++s) {
      const auto& x = v[static_cast<std::size_t>(s)];
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw fail(fmt::format("vectors[{}][{}] must be a finite number", k, s));
      m(s, k) = x.get<double>();
    }
  }
  return AlphaVectors(std::move(m), std::move(actions));
}

void AlphaVectors::write_json(std::ostream& out, const std::vector<std::string>& action_names) const {
  out << to_json(action_names).dump() << '\n';
}

AlphaVectors AlphaVectors::read_json(std::istream& in, const std::string& name) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(fmt::format("{}: malformed JSON (byte {}): {}", name, e.byte, e.what()));
  }
  return from_json(doc, name);
}

// ---------------------------------------------------------------------------------------------

AlphaVectorController::AlphaVectorController(const Pomdp& model, AlphaVectors policy, Rule rule)
    : model_(model), policy_(std::move(policy)), rule_(rule), belief_(model.start) {
  if (policy_.empty()) throw std::invalid_argument("AlphaVectorController needs a non-empty alpha-vector set");
  if (policy_.num_states() != model.num_states())
    throw std::invalid_argument(fmt::format("AlphaVectorController: policy has {} states, model {}", policy_.num_states(),
                                            model.num_states()));
  for (int a : policy_.actions())
    if (a >= model.num_actions())
      throw std::invalid_argument(fmt::format("AlphaVectorController: policy uses action {} but the model has {}", a,
                                              model.num_actions()));
}

void AlphaVectorController::reset(Rng&) { belief_ = model_.start; }

int AlphaVectorController::act(Rng&) {
  if (rule_ == Rule::alpha_argmax) return policy_.best_action(belief_);
  const Eigen::VectorXd q = policy_.q_values(model_, belief_);
  int best = 0;
  for (int a = 1; a < q.size(); ++a)
    if (q[a] > q[best]) best = a;
  return best;
}

void AlphaVectorController::observe(int action, int observation, Rng&) {
  if (!advance_belief(model_, belief_, action, observation)) ++recoveries_;
}

bool advance_belief(const Pomdp& model, Eigen::VectorXd& belief, int action, int observation) {
  const Eigen::VectorXd pred = predict(model, belief, action);
  const Eigen::VectorXd obs = model.O[static_cast<std::size_t>(action)].col(observation);
  Eigen::VectorXd next = pred.cwiseProduct(obs);
  double z = next.sum();
  if (z > 0) {
    belief = next / z;
    return true;
  }
  z = obs.sum();
  if (z > 0)
    belief = obs / z;  // recovery 1: uniform prior conditioned on the observation
  else
    belief = pred / pred.sum();  // recovery 2: the model says o never follows a; keep the prediction
  return false;
}

}  // namespace ppi
