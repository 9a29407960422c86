// PBVI backup as matrix products over the whole belief set.
//
// Set-up (once per belief set, independent of Γ). For each action a, BT_a = B·T[a] (sparse
// rows); for each observation o the unnormalised successors P_ao = BT_a ∘ O[a](·,o)ᵀ, keeping
// only rows with nonzero mass (for informative observations most rows vanish). Each P_ao is a
// "row block": its rows (belief ids) and entries, stored either as CSR (sparse rows) or, when
// the entries fill most of the rows × (union of columns) rectangle, as a dense column-major
// block over that column set, so its product with Γ runs as a GEMM.
//
// One backup. With Γᵀ (K×S, column s = the K alpha values at state s):
//   scores_ao = Γᵀ·P_aoᵀ (K × rows): GEMM for dense blocks, row-wise sparse axpys of Γᵀ columns
//   for sparse blocks; per row keep max_k and the first argmax k*(a,o,b).
//   value(b,a) = b·R̄_a + γ Σ_o max_k scores_ao[k,b]; a*(b) = first argmax over a.
// Only then are the new vectors assembled, one per distinct tuple (a*, k*(a*,o,b) for all o):
//   v(s') = Σ_o O[a*](s',o)·Γ(s', k*_o),   α = R̄(·,a*) + γ·T[a*]·v
// which equals R̄_a* + γ Σ_o T[a*] diag(O[a*](·,o)) Γ_{k*_o} with one sparse mat-vec instead of
// |O| projections. Exact dedupe therefore costs one hash per belief.
#include "inference/planning/pbvi.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "runtime/diagnostic.hpp"

namespace ppi {
namespace {

using RowMajorSparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;

/// Rows of a sparse N×S matrix that share an (action, observation): P_ao, or B itself.
struct RowBlock {
  std::vector<int> rows;     ///< belief ids, increasing
  std::vector<int> row_ptr;  ///< CSR offsets (rows.size() + 1), sparse form only
  std::vector<int> cols;
  std::vector<double> vals;
  bool dense = false;
  bool all_cols = false;     ///< dense block spans every state in order (no gather needed)
  std::vector<int> ucols;    ///< dense form: the union of columns, increasing
  Eigen::MatrixXd Xt;        ///< dense form: |ucols| × rows, column r = row r restricted to ucols

  std::size_t nnz() const { return vals.size(); }

  void begin_row(int r) {
    rows.push_back(r);
    row_ptr.push_back(static_cast<int>(cols.size()));
  }
  void finish() { row_ptr.push_back(static_cast<int>(cols.size())); }

  /// Switches to the dense form when the entries fill at least `min_density` of the rows ×
  /// (union of columns) rectangle.
  void choose_form(int num_states, double min_density, std::vector<int>& pos) {
    if (rows.empty()) return;
    ucols = cols;
    std::sort(ucols.begin(), ucols.end());
    ucols.erase(std::unique(ucols.begin(), ucols.end()), ucols.end());
    const double area = static_cast<double>(rows.size()) * static_cast<double>(ucols.size());
    if (static_cast<double>(nnz()) < min_density * area) {
      ucols.clear();
      return;
    }
    dense = true;
    all_cols = static_cast<int>(ucols.size()) == num_states;
    for (std::size_t j = 0; j < ucols.size(); ++j) pos[static_cast<std::size_t>(ucols[j])] = static_cast<int>(j);
    Xt.setZero(static_cast<Eigen::Index>(ucols.size()), static_cast<Eigen::Index>(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (int j = row_ptr[r]; j < row_ptr[r + 1]; ++j)
        Xt(pos[static_cast<std::size_t>(cols[static_cast<std::size_t>(j)])], static_cast<Eigen::Index>(r)) =
            vals[static_cast<std::size_t>(j)];
    for (int c : ucols) pos[static_cast<std::size_t>(c)] = -1;
    std::vector<int>().swap(row_ptr);
    std::vector<int>().swap(cols);
    std::vector<double>().swap(vals);
  }
};

/// First index of the maximum of a contiguous vector (ties → lowest index, as the definition).
inline int first_argmax(const double* x, Eigen::Index n, double max_value) {
  for (Eigen::Index k = 0; k < n; ++k)
    if (x[k] == max_value) return static_cast<int>(k);
  return 0;  // unreachable for finite input
}

struct TupleHash {
  std::size_t operator()(const std::vector<int>& v) const noexcept {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (int x : v) {
      h ^= static_cast<std::uint32_t>(x);
      h *= 0x100000001b3ULL;
    }
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

struct VectorHash {
  std::size_t operator()(const std::vector<double>& v) const noexcept {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (double x : v) {
      std::uint64_t bits;
      const double y = x == 0 ? 0.0 : x;  // +0 and -0 hash alike (they compare equal)
      std::memcpy(&bits, &y, sizeof bits);
      h ^= bits;
      h *= 0x100000001b3ULL;
    }
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

constexpr double kDenseMinDensity = 0.3;  // below this the CSR axpy path wins (measured on the bench problems)
constexpr Eigen::Index kGemmChunk = 128;  // beliefs per GEMM call: keeps the K×chunk scores in L2

}  // namespace

// ---------------------------------------------------------------------------------------------

struct PbviBackup::Impl {
  const Pomdp& pomdp;
  int N = 0, S = 0, A = 0, Z = 0;
  double gamma = 0;
  std::vector<RowMajorSparse> O_rows;  // O[a] with row access (s' → its observations)
  Eigen::MatrixXd Rb;                  // N×A: b·R̄_a
  RowBlock beliefs;                    // B itself
  std::vector<RowBlock> blocks;        // P_ao, index a*Z + o

  // Per-backup scratch.
  Eigen::MatrixXd GT;       // K×S: Γᵀ
  Eigen::MatrixXd gather;   // K×|ucols|
  Eigen::MatrixXd scores;   // K×chunk
  Eigen::VectorXd acc;      // K
  Eigen::MatrixXd future;   // N×A: Σ_o max_k scores
  std::vector<int> best_k;  // (a*Z + o)*N + b

  Impl(const Pomdp& p, const BeliefSet& B) : pomdp(p) {
    N = static_cast<int>(B.size());
    S = p.num_states();
    A = p.num_actions();
    Z = p.num_observations();
    gamma = p.discount;
    if (N == 0) throw std::invalid_argument("PBVI needs a non-empty belief set");
    for (std::size_t i = 0; i < B.size(); ++i)
      if (B[i].size() != S)
        throw std::invalid_argument(fmt::format("belief {} has {} entries, the model {} states", i, B[i].size(), S));
    O_rows.reserve(p.O.size());
    for (const auto& o : p.O) O_rows.emplace_back(o);

    std::vector<int> pos(static_cast<std::size_t>(S), -1);
    Rb.resize(N, A);
    for (int b = 0; b < N; ++b) {
      beliefs.begin_row(b);
      for (int s = 0; s < S; ++s)
        if (B[static_cast<std::size_t>(b)][s] != 0) {
          beliefs.cols.push_back(s);
          beliefs.vals.push_back(B[static_cast<std::size_t>(b)][s]);
        }
      Rb.row(b) = B[static_cast<std::size_t>(b)].transpose() * p.R;
    }
    beliefs.finish();

    blocks.resize(static_cast<std::size_t>(A) * static_cast<std::size_t>(Z));
    Eigen::VectorXd pred = Eigen::VectorXd::Zero(S);
    std::vector<char> touched_flag(static_cast<std::size_t>(S), 0);
    std::vector<int> touched;
    for (int a = 0; a < A; ++a) {
      const RowMajorSparse& T = p.T[static_cast<std::size_t>(a)];
      const RowMajorSparse& Orow = O_rows[static_cast<std::size_t>(a)];
      RowBlock* bl = &blocks[static_cast<std::size_t>(a) * static_cast<std::size_t>(Z)];
      for (int b = 0; b < N; ++b) {
        // pred = b·T[a], over the touched states only.
        for (int j = beliefs.row_ptr[static_cast<std::size_t>(b)]; j < beliefs.row_ptr[static_cast<std::size_t>(b) + 1]; ++j) {
          const int s = beliefs.cols[static_cast<std::size_t>(j)];
          const double w = beliefs.vals[static_cast<std::size_t>(j)];
          for (RowMajorSparse::InnerIterator it(T, s); it; ++it) {
            const auto s2 = static_cast<std::size_t>(it.col());
            if (!touched_flag[s2]) {
              touched_flag[s2] = 1;
              touched.push_back(static_cast<int>(s2));
            }
            pred[static_cast<Eigen::Index>(s2)] += w * it.value();
          }
        }
        std::sort(touched.begin(), touched.end());
        for (int s2 : touched) {
          const double q = pred[s2];
          if (q > 0)
            for (RowMajorSparse::InnerIterator it(Orow, s2); it; ++it) {
              const double v = q * it.value();
              if (!(v > 0)) continue;
              RowBlock& blk = bl[it.col()];
              if (blk.rows.empty() || blk.rows.back() != b) blk.begin_row(b);
              blk.cols.push_back(s2);
              blk.vals.push_back(v);
            }
          pred[s2] = 0;
          touched_flag[static_cast<std::size_t>(s2)] = 0;
        }
        touched.clear();
      }
    }
    for (auto& blk : blocks) {
      if (blk.rows.empty()) continue;
      blk.finish();
      blk.choose_form(S, kDenseMinDensity, pos);
    }
    beliefs.choose_form(S, kDenseMinDensity, pos);
    future.resize(N, A);
  }

  /// For every row of `blk`: the maximum over k of (row · Γ_k) and its first argmax.
  template <class Sink>
  void row_max(const RowBlock& blk, Sink&& sink) {
    const Eigen::Index K = GT.rows();
    const auto R = static_cast<Eigen::Index>(blk.rows.size());
    if (R == 0) return;
    if (blk.dense) {
      const Eigen::MatrixXd* G = &GT;
      if (!blk.all_cols) {
        gather.resize(K, static_cast<Eigen::Index>(blk.ucols.size()));
        for (std::size_t j = 0; j < blk.ucols.size(); ++j) gather.col(static_cast<Eigen::Index>(j)) = GT.col(blk.ucols[j]);
        G = &gather;
      }
      for (Eigen::Index c0 = 0; c0 < R; c0 += kGemmChunk) {
        const Eigen::Index n = std::min(kGemmChunk, R - c0);
        scores.resize(K, n);
        scores.noalias() = *G * blk.Xt.middleCols(c0, n);
        for (Eigen::Index r = 0; r < n; ++r) {
          const double m = scores.col(r).maxCoeff();
          sink(blk.rows[static_cast<std::size_t>(c0 + r)], m, first_argmax(scores.col(r).data(), K, m));
        }
      }
      return;
    }
    acc.resize(K);
    for (Eigen::Index r = 0; r < R; ++r) {
      int j = blk.row_ptr[static_cast<std::size_t>(r)];
      const int end = blk.row_ptr[static_cast<std::size_t>(r) + 1];
      const int* c = blk.cols.data();
      const double* v = blk.vals.data();
      acc.noalias() = v[j] * GT.col(c[j]);
      ++j;
      for (; j + 3 < end; j += 4)
        acc.noalias() += v[j] * GT.col(c[j]) + v[j + 1] * GT.col(c[j + 1]) + v[j + 2] * GT.col(c[j + 2]) +
                         v[j + 3] * GT.col(c[j + 3]);
      for (; j < end; ++j) acc.noalias() += v[j] * GT.col(c[j]);
      const double m = acc.maxCoeff();
      sink(blk.rows[static_cast<std::size_t>(r)], m, first_argmax(acc.data(), K, m));
    }
  }

  void load(const AlphaVectors& gamma_in) {
    if (gamma_in.empty()) throw std::invalid_argument("PBVI backup of an empty alpha-vector set");
    if (gamma_in.num_states() != S)
      throw std::invalid_argument(fmt::format("alpha vectors have {} states, the model {}", gamma_in.num_states(), S));
    GT = gamma_in.vectors().transpose();
  }

  Eigen::VectorXd values(const AlphaVectors& gamma_in) {
    load(gamma_in);
    Eigen::VectorXd out(N);
    row_max(beliefs, [&](int b, double m, int) { out[b] = m; });
    return out;
  }

  AlphaVectors backup(const AlphaVectors& gamma_in, Eigen::VectorXd* values_out) {
    load(gamma_in);
    const Eigen::Index K = GT.rows();
    future.setZero();
    best_k.assign(static_cast<std::size_t>(A) * static_cast<std::size_t>(Z) * static_cast<std::size_t>(N), 0);
    for (int a = 0; a < A; ++a)
      for (int o = 0; o < Z; ++o) {
        const std::size_t ao = static_cast<std::size_t>(a) * static_cast<std::size_t>(Z) + static_cast<std::size_t>(o);
        int* kk = &best_k[ao * static_cast<std::size_t>(N)];
        row_max(blocks[ao], [&](int b, double m, int k) {
          future(b, a) += m;
          kk[b] = k;
        });
      }

    // a*(b), the value, and the distinct tuples (a*, k*(a*, ·, b)).
    std::unordered_map<std::vector<int>, int, TupleHash> tuple_ids;
    std::vector<std::vector<int>> tuples;
    if (values_out) values_out->resize(N);
    std::vector<int> key(static_cast<std::size_t>(Z) + 1);
    for (int b = 0; b < N; ++b) {
      int best_a = 0;
      double best_v = Rb(b, 0) + gamma * future(b, 0);
      for (int a = 1; a < A; ++a) {
        const double v = Rb(b, a) + gamma * future(b, a);
        if (v > best_v) {
          best_v = v;
          best_a = a;
        }
      }
      if (values_out) (*values_out)[b] = best_v;
      key[0] = best_a;
      for (int o = 0; o < Z; ++o)
        key[static_cast<std::size_t>(o) + 1] =
            best_k[(static_cast<std::size_t>(best_a) * static_cast<std::size_t>(Z) + static_cast<std::size_t>(o)) *
                       static_cast<std::size_t>(N) +
                   static_cast<std::size_t>(b)];
      if (tuple_ids.emplace(key, static_cast<int>(tuples.size())).second) tuples.push_back(key);
    }

    // Assemble one vector per tuple; drop exact duplicates of content.
    std::unordered_map<std::vector<double>, int, VectorHash> seen;
    std::vector<std::vector<double>> out_vecs;
    std::vector<int> out_actions;
    Eigen::VectorXd v(S), alpha(S);
    const Eigen::MatrixXd& G = gamma_in.vectors();
    (void)K;
    for (const auto& t : tuples) {
      const int a = t[0];
      const RowMajorSparse& Orow = O_rows[static_cast<std::size_t>(a)];
      for (int s2 = 0; s2 < S; ++s2) {
        double x = 0;
        for (RowMajorSparse::InnerIterator it(Orow, s2); it; ++it)
          x += it.value() * G(s2, t[static_cast<std::size_t>(it.col()) + 1]);
        v[s2] = x;
      }
      alpha.noalias() = pomdp.T[static_cast<std::size_t>(a)] * v;
      alpha = pomdp.R.col(a) + gamma * alpha;
      std::vector<double> content(alpha.data(), alpha.data() + S);
      if (seen.emplace(content, static_cast<int>(out_vecs.size())).second) {
        out_vecs.push_back(std::move(content));
        out_actions.push_back(a);
      }
    }
    Eigen::MatrixXd M(S, static_cast<Eigen::Index>(out_vecs.size()));
    for (std::size_t k = 0; k < out_vecs.size(); ++k)
      M.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::VectorXd>(out_vecs[k].data(), S);
    return AlphaVectors(std::move(M), std::move(out_actions));
  }
};

PbviBackup::PbviBackup(const Pomdp& pomdp, const BeliefSet& beliefs) : impl_(std::make_unique<Impl>(pomdp, beliefs)) {}
PbviBackup::~PbviBackup() = default;
PbviBackup::PbviBackup(PbviBackup&&) noexcept = default;
PbviBackup& PbviBackup::operator=(PbviBackup&&) noexcept = default;
AlphaVectors PbviBackup::operator()(const AlphaVectors& gamma, Eigen::VectorXd* values) {
  return impl_->backup(gamma, values);
}
Eigen::VectorXd PbviBackup::values(const AlphaVectors& gamma) { return impl_->values(gamma); }
std::size_t PbviBackup::num_beliefs() const { return static_cast<std::size_t>(impl_->N); }

// ---------------------------------------------------------------------------------------------

void validate(const PbviOptions& options) {
  if (options.beliefs < 1)
    throw UsageError(fmt::format("PBVI needs at least 1 belief, but beliefs = {}", options.beliefs));
  if (options.backups < 1)
    throw UsageError(fmt::format("PBVI needs at least 1 backup (the first is the immediate reward), but backups = {}",
                                 options.backups));
  if (!std::isfinite(options.tolerance) || options.tolerance < 0)
    throw UsageError(fmt::format("the PBVI tolerance must be a finite number ≥ 0 (0 runs every backup), but tolerance = {}",
                                 options.tolerance));
}

AlphaVectors pbvi_backup(const Pomdp& pomdp, const BeliefSet& beliefs, const AlphaVectors& gamma, Eigen::VectorXd* values) {
  PbviBackup op(pomdp, beliefs);
  return op(gamma, values);
}

namespace {
PbviResult run_pbvi(const Pomdp& pomdp, const BeliefSet& beliefs, const PbviOptions& options) {
  PbviResult result;
  result.beliefs_used = beliefs.size();
  AlphaVectors gamma = AlphaVectors::immediate_reward(pomdp);
  result.backups_done = 1;
  if (options.backups > 1) {
    PbviBackup op(pomdp, beliefs);
    Eigen::VectorXd old_values, new_values;
    if (options.tolerance > 0) old_values = op.values(gamma);
    while (result.backups_done < options.backups) {
      gamma = op(gamma);
      ++result.backups_done;
      if (options.tolerance > 0) {
        new_values = op.values(gamma);  // V(b) = max_k α_k·b over the whole new Γ
        const double change = (new_values - old_values).cwiseAbs().maxCoeff();
        if (change < options.tolerance) break;
        old_values.swap(new_values);
      }
    }
  }
  result.value_at_start = gamma.value(pomdp.start);
  result.policy = std::move(gamma);
  return result;
}
}  // namespace

PbviResult solve_pbvi(const Pomdp& pomdp, const BeliefSet& beliefs, const PbviOptions& options) {
  validate(options);
  const auto t0 = std::chrono::steady_clock::now();
  PbviResult r = run_pbvi(pomdp, beliefs, options);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

PbviResult solve_pbvi(const Pomdp& pomdp, const PbviOptions& options) {
  validate(options);
  const auto t0 = std::chrono::steady_clock::now();
  Rng rng = make_rng(options.seed);
  BeliefExpansionOptions ex;
  ex.max_beliefs = options.beliefs;
  const BeliefSet beliefs = expand_beliefs(pomdp, ex, rng);
  PbviResult r = run_pbvi(pomdp, beliefs, options);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace ppi
