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
//   scores_ao = Γᵀ·P_aoᵀ (K × rows), per row the selected k*(a,o,b) (lowest index within the
//   tie tolerance of the max) and its exact score:
//     * sparse blocks: row-wise axpys of Γᵀ columns in double;
//     * dense blocks: a float GEMM on the mass-normalised rows screens the candidates (every k
//       whose float score is within 2e + τ of the float max, e = a rigorous bound on the float
//       error), then the candidates (usually 1–3) are scored exactly in double. The float GEMM
//       runs twice as fast as a double one at the same SIMD width, and the result is exactly
//       what an all-double computation with the same tie rule selects.
//   value(b,a) = b·R̄_a + γ Σ_o score_ao[k*,b]; a*(b) = lowest action within τ of the best.
// Only then are the new vectors assembled, one per distinct tuple (a*, k*(a*,o,b) for all o):
//   v(s') = Σ_o O[a*](s',o)·Γ(s', k*_o),   α = R̄(·,a*) + γ·T[a*]·v
// which equals R̄_a* + γ Σ_o T[a*] diag(O[a*](·,o)) Γ_{k*_o} with one sparse mat-vec instead of
// |O| projections g_{a,o}^k. Exact dedupe therefore costs one hash per belief.
#include "inference/planning/pbvi.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <limits>
#include <unordered_map>

#include "runtime/diagnostic.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PPI_PBVI_X86_KERNELS 1
#include <immintrin.h>
#endif

namespace ppi {
namespace {

// ---------------------------------------------------------------------------------------------
// The float screening GEMM. The build targets baseline x86-64 (SSE2), where Eigen's float GEMM
// is the kernel. On CPUs with AVX2 + FMA or AVX-512F (checked once at run time; no -march
// flags anywhere) a hand-written register-tiled kernel runs instead: AVX2 24×4 tiles (~2.4×
// Eigen-SSE2), AVX-512 48×8 tiles. All compute the same products up to float rounding, which
// the screening bound covers, so the selected vectors and every reported value do not depend on
// the kernel. PPI_PBVI_KERNEL=portable|avx2|avx512 in the environment forces one (for tests and
// benchmarks; an unsupported request falls back to the best supported one below it).

constexpr int kPadK = 48;  // Γ rows are padded to a multiple of this (both tile heights divide it)
constexpr int kPadN = 8;   // block columns (beliefs) are padded to a multiple of this

enum class Kernel { portable, avx2, avx512 };

Eigen::Index round_up(Eigen::Index x, Eigen::Index m) { return (x + m - 1) / m * m; }

#ifdef PPI_PBVI_X86_KERNELS
Kernel detect_kernel() {
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = avx2 && __builtin_cpu_supports("avx512f");  // max/above use AVX2
  Kernel best = avx512 ? Kernel::avx512 : avx2 ? Kernel::avx2 : Kernel::portable;
  if (const char* want = std::getenv("PPI_PBVI_KERNEL")) {
    const std::string w(want);
    if (w == "portable") best = Kernel::portable;
    else if (w == "avx2" && avx2) best = Kernel::avx2;
  }
  return best;
}
Kernel kernel() {
  static const Kernel k = detect_kernel();
  return k;
}

/// C (Kp×n, leading dimension Kp) = A (Kp×U, ld Kp) · B (U×n, ld ldb); Kp % 24 == 0, n % 4 == 0;
/// only the tiles holding rows k < K are computed (C's rows from round_up(K, 24) on are not
/// written). Also writes, for every column j and 24-row tile t, the lane-wise max of the tile's three
/// 8-float groups to TM[(j·(Kp/24) + t)·8 ..+8], counting only the rows k < K (padding rows
/// count as −∞), so that select_avx2 finds the max and scans only the tiles that can hold a
/// candidate.
__attribute__((target("avx2,fma"))) void sgemm_avx2(const float* A, Eigen::Index Kp, Eigen::Index U, const float* B,
                                                     Eigen::Index ldb, Eigen::Index n, float* C, float* TM, Eigen::Index K) {
  const Eigen::Index tiles = Kp / 24;
  const __m256 minus_inf = _mm256_set1_ps(-std::numeric_limits<float>::infinity());
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (Eigen::Index k0 = 0; k0 < K; k0 += 24) {  // tiles past K hold only padding rows: not needed
    // Lanes of this tile's three groups that hold a row k < K.
    const int left = static_cast<int>(std::clamp<Eigen::Index>(K - k0, 0, 24));
    const __m256 valid0 = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(left), iota));
    const __m256 valid1 = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(left - 8), iota));
    const __m256 valid2 = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(left - 16), iota));
    const bool partial = left < 24;
#define PPI_TILE_MAX(x0, x1, x2)                                                                          \
  (partial ? _mm256_max_ps(_mm256_max_ps(_mm256_blendv_ps(minus_inf, x0, valid0), _mm256_blendv_ps(minus_inf, x1, valid1)), \
                           _mm256_blendv_ps(minus_inf, x2, valid2))                                          \
           : _mm256_max_ps(_mm256_max_ps(x0, x1), x2))
    for (Eigen::Index j0 = 0; j0 < n; j0 += 4) {
      __m256 c00 = _mm256_setzero_ps(), c01 = c00, c02 = c00, c10 = c00, c11 = c00, c12 = c00;
      __m256 c20 = c00, c21 = c00, c22 = c00, c30 = c00, c31 = c00, c32 = c00;
      const float* a = A + k0;
      const float* b0 = B + j0 * ldb;
      const float* b1 = b0 + ldb;
      const float* b2 = b1 + ldb;
      const float* b3 = b2 + ldb;
      for (Eigen::Index u = 0; u < U; ++u, a += Kp) {
        const __m256 a0 = _mm256_loadu_ps(a), a1 = _mm256_loadu_ps(a + 8), a2 = _mm256_loadu_ps(a + 16);
        __m256 x = _mm256_broadcast_ss(b0 + u);
        c00 = _mm256_fmadd_ps(a0, x, c00);
        c01 = _mm256_fmadd_ps(a1, x, c01);
        c02 = _mm256_fmadd_ps(a2, x, c02);
        x = _mm256_broadcast_ss(b1 + u);
        c10 = _mm256_fmadd_ps(a0, x, c10);
        c11 = _mm256_fmadd_ps(a1, x, c11);
        c12 = _mm256_fmadd_ps(a2, x, c12);
        x = _mm256_broadcast_ss(b2 + u);
        c20 = _mm256_fmadd_ps(a0, x, c20);
        c21 = _mm256_fmadd_ps(a1, x, c21);
        c22 = _mm256_fmadd_ps(a2, x, c22);
        x = _mm256_broadcast_ss(b3 + u);
        c30 = _mm256_fmadd_ps(a0, x, c30);
        c31 = _mm256_fmadd_ps(a1, x, c31);
        c32 = _mm256_fmadd_ps(a2, x, c32);
      }
      float* c = C + j0 * Kp + k0;
      _mm256_storeu_ps(c, c00);
      _mm256_storeu_ps(c + 8, c01);
      _mm256_storeu_ps(c + 16, c02);
      c += Kp;
      _mm256_storeu_ps(c, c10);
      _mm256_storeu_ps(c + 8, c11);
      _mm256_storeu_ps(c + 16, c12);
      c += Kp;
      _mm256_storeu_ps(c, c20);
      _mm256_storeu_ps(c + 8, c21);
      _mm256_storeu_ps(c + 16, c22);
      c += Kp;
      _mm256_storeu_ps(c, c30);
      _mm256_storeu_ps(c + 8, c31);
      _mm256_storeu_ps(c + 16, c32);
      float* tm = TM + (j0 * tiles + k0 / 24) * 8;
      _mm256_storeu_ps(tm, PPI_TILE_MAX(c00, c01, c02));
      tm += tiles * 8;
      _mm256_storeu_ps(tm, PPI_TILE_MAX(c10, c11, c12));
      tm += tiles * 8;
      _mm256_storeu_ps(tm, PPI_TILE_MAX(c20, c21, c22));
      tm += tiles * 8;
      _mm256_storeu_ps(tm, PPI_TILE_MAX(c30, c31, c32));
    }
#undef PPI_TILE_MAX
  }
}

/// The same with AVX-512: 48×8 tiles (24 accumulators); Kp % 48 == 0, n % 8 == 0.
__attribute__((target("avx512f"))) void sgemm_avx512(const float* A, Eigen::Index Kp, Eigen::Index U, const float* B,
                                                      Eigen::Index ldb, Eigen::Index n, float* C) {
  for (Eigen::Index k0 = 0; k0 < Kp; k0 += 48)
    for (Eigen::Index j0 = 0; j0 < n; j0 += 8) {
      __m512 c[8][3];
      for (auto& row : c)
        for (auto& x : row) x = _mm512_setzero_ps();
      const float* a = A + k0;
      const float* b = B + j0 * ldb;
      for (Eigen::Index u = 0; u < U; ++u, a += Kp) {
        const __m512 a0 = _mm512_loadu_ps(a), a1 = _mm512_loadu_ps(a + 16), a2 = _mm512_loadu_ps(a + 32);
        for (int j = 0; j < 8; ++j) {
          const __m512 x = _mm512_set1_ps(b[j * ldb + u]);
          c[j][0] = _mm512_fmadd_ps(a0, x, c[j][0]);
          c[j][1] = _mm512_fmadd_ps(a1, x, c[j][1]);
          c[j][2] = _mm512_fmadd_ps(a2, x, c[j][2]);
        }
      }
      for (int j = 0; j < 8; ++j) {
        float* out = C + (j0 + j) * Kp + k0;
        _mm512_storeu_ps(out, c[j][0]);
        _mm512_storeu_ps(out + 16, c[j][1]);
        _mm512_storeu_ps(out + 32, c[j][2]);
      }
    }
}

/// max of x[0..K) (K ≥ 1).
__attribute__((target("avx2"))) float max_avx2(const float* x, Eigen::Index K) {
  Eigen::Index k = 0;
  float m = x[0];
  if (K >= 8) {
    __m256 v = _mm256_loadu_ps(x);
    for (k = 8; k + 8 <= K; k += 8) v = _mm256_max_ps(v, _mm256_loadu_ps(x + k));
    alignas(32) float t[8];
    _mm256_store_ps(t, v);
    m = t[0];
    for (float y : t) m = std::max(m, y);
  }
  for (; k < K; ++k) m = std::max(m, x[k]);
  return m;
}

/// Writes the k < K with x[k] ≥ thr to out (increasing) and returns how many.
__attribute__((target("avx2"))) int above_avx2(const float* x, Eigen::Index K, float thr, int* out) {
  int n = 0;
  Eigen::Index k = 0;
  const __m256 t = _mm256_set1_ps(thr);
  for (; k + 8 <= K; k += 8) {
    unsigned mask = static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(x + k), t, _CMP_GE_OQ)));
    while (mask) {
      out[n++] = static_cast<int>(k) + __builtin_ctz(mask);
      mask &= mask - 1;
    }
  }
  for (; k < K; ++k)
    if (x[k] >= thr) out[n++] = static_cast<int>(k);
  return n;
}

/// For one column of sgemm_avx2 (scores x[0..K), tile maxima tm): writes the k < K with
/// x[k] ≥ max_k x[k] − slack to out (increasing) and returns how many; the same list as
/// indices_above(x, K, max_of(x, K) − slack), found from the tile maxima and by visiting only
/// the tiles whose max reaches the threshold.
__attribute__((target("avx2"))) int select_avx2(const float* x, const float* tm, Eigen::Index K, float slack, int* out) {
  const Eigen::Index tiles = (K + 23) / 24;  // K ≥ 1
  __m256 v0 = _mm256_loadu_ps(tm), v1 = v0, v2 = v0, v3 = v0;
  Eigen::Index t = 1;
  for (; t + 4 <= tiles; t += 4) {
    v0 = _mm256_max_ps(v0, _mm256_loadu_ps(tm + 8 * t));
    v1 = _mm256_max_ps(v1, _mm256_loadu_ps(tm + 8 * t + 8));
    v2 = _mm256_max_ps(v2, _mm256_loadu_ps(tm + 8 * t + 16));
    v3 = _mm256_max_ps(v3, _mm256_loadu_ps(tm + 8 * t + 24));
  }
  for (; t < tiles; ++t) v0 = _mm256_max_ps(v0, _mm256_loadu_ps(tm + 8 * t));
  __m256 v = _mm256_max_ps(_mm256_max_ps(v0, v1), _mm256_max_ps(v2, v3));
  v = _mm256_max_ps(v, _mm256_permute2f128_ps(v, v, 1));
  v = _mm256_max_ps(v, _mm256_permute_ps(v, 0x4e));
  v = _mm256_max_ps(v, _mm256_permute_ps(v, 0xb1));
  const float thr = _mm256_cvtss_f32(v) - slack;
  const __m256 t8 = _mm256_set1_ps(thr);
  int n = 0;
  for (t = 0; t < tiles; ++t) {
    // Four tiles at a time: one test for the (usual) case that none of them reaches thr.
    if (t % 4 == 0 && t + 4 <= tiles) {
      const __m256 any = _mm256_or_ps(
          _mm256_or_ps(_mm256_cmp_ps(_mm256_loadu_ps(tm + 8 * t), t8, _CMP_GE_OQ),
                       _mm256_cmp_ps(_mm256_loadu_ps(tm + 8 * t + 8), t8, _CMP_GE_OQ)),
          _mm256_or_ps(_mm256_cmp_ps(_mm256_loadu_ps(tm + 8 * t + 16), t8, _CMP_GE_OQ),
                       _mm256_cmp_ps(_mm256_loadu_ps(tm + 8 * t + 24), t8, _CMP_GE_OQ)));
      if (_mm256_movemask_ps(any) == 0) {
        t += 3;
        continue;
      }
    }
    if (_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(tm + 8 * t), t8, _CMP_GE_OQ)) == 0) continue;
    for (int g = 0; g < 3; ++g) {
      const int base = static_cast<int>(24 * t) + 8 * g;
      if (base >= K) break;
      unsigned mask = static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(x + base), t8, _CMP_GE_OQ)));
      if (K - base < 8) mask &= (1u << (K - base)) - 1;  // padding rows
      while (mask) {
        out[n++] = base + __builtin_ctz(mask);
        mask &= mask - 1;
      }
    }
  }
  return n;
}
#else
Kernel kernel() { return Kernel::portable; }
#endif

/// C = A·B[:, col0 .. col0+n) (C is Kp×n), with the kernel chosen for this CPU. Returns true
/// when the kernel also wrote the tile maxima TM (8·Kp/24 floats per column, over the rows < K)
/// for select_avx2.
bool screen_gemm(const Eigen::MatrixXf& A, const Eigen::MatrixXf& B, Eigen::Index col0, Eigen::Index n, Eigen::MatrixXf& C,
                 Eigen::MatrixXf& TM, Eigen::Index K) {
  C.resize(A.rows(), n);
#ifdef PPI_PBVI_X86_KERNELS
  if (kernel() == Kernel::avx512) {
    sgemm_avx512(A.data(), A.rows(), A.cols(), B.data() + col0 * B.rows(), B.rows(), n, C.data());
    return false;
  }
  if (kernel() == Kernel::avx2) {
    TM.resize(A.rows() / 24 * 8, n);
    sgemm_avx2(A.data(), A.rows(), A.cols(), B.data() + col0 * B.rows(), B.rows(), n, C.data(), TM.data(), K);
    return true;
  }
#else
  (void)TM;
  (void)K;
#endif
  C.noalias() = A * B.middleCols(col0, n);
  return false;
}

float max_of(const float* x, Eigen::Index K) {
#ifdef PPI_PBVI_X86_KERNELS
  if (kernel() != Kernel::portable) return max_avx2(x, K);
#endif
  return Eigen::Map<const Eigen::VectorXf>(x, K).maxCoeff();
}

int indices_above(const float* x, Eigen::Index K, float thr, int* out) {
#ifdef PPI_PBVI_X86_KERNELS
  if (kernel() != Kernel::portable) return above_avx2(x, K, thr, out);
#endif
  int n = 0;
  for (Eigen::Index k = 0; k < K; ++k)
    if (x[k] >= thr) out[n++] = static_cast<int>(k);
  return n;
}

// ---------------------------------------------------------------------------------------------

using RowMajorSparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;

constexpr double kDenseMinDensity = 0.3;  // below this fill the CSR axpy path beats a GEMM on the block
constexpr Eigen::Index kGemmChunk = 128;  // beliefs per GEMM call: the K×chunk scores stay in L2
constexpr float kFloatTiny = 1e-30f;      // normalised entries below this are dropped from the float copy
constexpr double kFloatEps = 0x1p-24;     // unit roundoff of float

/// Sparse rows (CSR): B itself, or the predicted beliefs B·T[a] of one action.
struct Csr {
  std::vector<int> ptr{0}, col;
  std::vector<double> val;
  /// The same rows stored densely (N×S) when at least half full, for fast exact dot products.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dense;
  void make_dense_if_full(int num_rows, int num_cols) {
    if (2 * val.size() < static_cast<std::size_t>(num_rows) * static_cast<std::size_t>(num_cols)) return;
    dense.setZero(num_rows, num_cols);
    for (int r = 0; r < num_rows; ++r)
      for (int j = row_begin(r); j < row_end(r); ++j)
        dense(r, col[static_cast<std::size_t>(j)]) = val[static_cast<std::size_t>(j)];
  }
  int row_begin(int r) const { return ptr[static_cast<std::size_t>(r)]; }
  int row_end(int r) const { return ptr[static_cast<std::size_t>(r) + 1]; }
};

/// The rows of P_ao = (B·T[a]) ∘ O[a](·,o)ᵀ with nonzero mass (or of B itself, with o ≡ 1).
/// Built in two passes over the same entries (rows in increasing order): count() then, after
/// allocate(), add(); exactly-sized storage.
///   sparse form: the entries as CSR (row_ptr/cols/vals), scored in double by axpys;
///   dense form:  Xf, the rows divided by their mass, in float over the union of columns
///                (screening GEMM); exact scores are recomputed from the source CSR row
///                (src, row b) times ocol, so no double copy of the block is kept.
struct RowBlock {
  std::vector<int> rows;     ///< belief ids, increasing
  std::vector<double> mass;  ///< row sums (P(o|b,a) for P_ao; 1 for B)
  std::vector<int> row_ptr;  ///< sparse form
  std::vector<int> cols;
  std::vector<double> vals;
  bool dense = false;
  bool all_cols = false;     ///< dense block spans every state in order (no gather needed)
  std::vector<int> ucols;    ///< dense form: the union of columns, increasing
  std::vector<int> pos;      ///< dense form, during the build: state → index in ucols
  Eigen::MatrixXf Xf;        ///< dense form: |ucols| × rows (padded to kPadN columns)
  const Csr* src = nullptr;  ///< dense form: the rows before ∘ O (B·T[a], or B)
  std::vector<double> ocol;  ///< dense form: O[a](s, o) for every s (empty: all ones)

  // Pass 1: counts and masses.
  std::size_t nnz = 0;
  int last_row = -1;
  void count(int row, double v) {
    if (row != last_row) {
      last_row = row;
      mass.push_back(0.0);
    }
    mass.back() += v;
    ++nnz;
  }

  /// Chooses the form: dense when the entries fill at least `min_density` of the rows × (union
  /// of columns) rectangle. `used` flags the columns seen in pass 1 (size S).
  void allocate(const char* used, int num_states, double min_density) {
    last_row = -1;
    if (mass.empty()) return;
    std::vector<int> u;
    for (int c = 0; c < num_states; ++c)
      if (used[c]) u.push_back(c);
    rows.reserve(mass.size());
    const double area = static_cast<double>(mass.size()) * static_cast<double>(u.size());
    if (static_cast<double>(nnz) >= min_density * area) {
      dense = true;
      ucols = std::move(u);
      all_cols = static_cast<int>(ucols.size()) == num_states;
      pos.assign(static_cast<std::size_t>(num_states), -1);
      for (std::size_t j = 0; j < ucols.size(); ++j) pos[static_cast<std::size_t>(ucols[j])] = static_cast<int>(j);
      // zero columns pad the last micro-tile
      Xf.setZero(static_cast<Eigen::Index>(ucols.size()), round_up(static_cast<Eigen::Index>(mass.size()), kPadN));
    } else {
      row_ptr.reserve(mass.size() + 1);
      cols.reserve(nnz);
      vals.reserve(nnz);
    }
  }

  // Pass 2.
  void add(int row, int col, double v) {
    if (row != last_row) {
      last_row = row;
      rows.push_back(row);
      if (!dense) row_ptr.push_back(static_cast<int>(cols.size()));
    }
    if (dense) {
      const std::size_t r = rows.size() - 1;
      const auto q = static_cast<float>(v / mass[r]);
      Xf(pos[static_cast<std::size_t>(col)], static_cast<Eigen::Index>(r)) = q < kFloatTiny ? 0.0f : q;
    } else {
      cols.push_back(col);
      vals.push_back(v);
    }
  }

  void finish() {
    if (!dense && !rows.empty()) row_ptr.push_back(static_cast<int>(cols.size()));
    std::vector<int>().swap(pos);
  }

  /// Exact x·α for row r of a dense block (α = column of Γ, S entries).
  double exact_dot(std::size_t r, const double* alpha) const {
    const int b = rows[r];
    if (src->dense.size() > 0) {
      const Eigen::Index S = src->dense.cols();
      const Eigen::Map<const Eigen::ArrayXd> x(src->dense.row(b).data(), S), a(alpha, S);
      if (ocol.empty()) return (x * a).sum();
      return (x * Eigen::Map<const Eigen::ArrayXd>(ocol.data(), S) * a).sum();
    }
    double v0 = 0, v1 = 0;
    int j = src->row_begin(b);
    const int end = src->row_end(b);
    const int* c = src->col.data();
    const double* x = src->val.data();
    if (ocol.empty()) {
      for (; j + 1 < end; j += 2) {
        v0 += x[j] * alpha[c[j]];
        v1 += x[j + 1] * alpha[c[j + 1]];
      }
      if (j < end) v0 += x[j] * alpha[c[j]];
    } else {
      const double* oc = ocol.data();
      for (; j + 1 < end; j += 2) {
        v0 += x[j] * oc[c[j]] * alpha[c[j]];
        v1 += x[j + 1] * oc[c[j + 1]] * alpha[c[j + 1]];
      }
      if (j < end) v0 += x[j] * oc[c[j]] * alpha[c[j]];
    }
    return v0 + v1;
  }
};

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

}  // namespace

const char* pbvi_screening_kernel() {
  switch (kernel()) {
    case Kernel::avx512:
      return "avx512f";
    case Kernel::avx2:
      return "avx2+fma";
    case Kernel::portable:
      break;
  }
  return "eigen (portable)";
}

double pbvi_tie_tolerance(const AlphaVectors& gamma) {
  const double gmax = gamma.empty() ? 0.0 : gamma.vectors().cwiseAbs().maxCoeff();
  return kPbviTieRelative * std::max(1.0, gmax);
}

#ifdef PPI_PBVI_STATS
long g_stats_queries = 0, g_stats_candidates = 0;
#endif

// ---------------------------------------------------------------------------------------------

struct PbviBackup::Impl {
  const Pomdp& pomdp;
  int N = 0, S = 0, A = 0, Z = 0;
  double gamma = 0;
  std::vector<RowMajorSparse> O_rows;  // O[a] with row access (s' → its observations)
  Eigen::MatrixXd Rb;                  // N×A: b·R̄_a
  Csr bcsr;                            // B
  std::vector<Csr> pred;               // B·T[a] per action
  RowBlock beliefs;                    // B itself, as a row block (values())
  std::vector<RowBlock> blocks;        // P_ao, index a*Z + o

  // Per-backup state.
  const Eigen::MatrixXd* G = nullptr;  // S×K: Γ
  Eigen::MatrixXd GT;                  // K×S: Γᵀ (columns = the K values at one state)
  Eigen::MatrixXf GTf;                 // the same in float
  double gmax = 0, tie = 0;
  Eigen::MatrixXf gather_f;            // K×|ucols|
  Eigen::MatrixXf scores;              // K×chunk
  Eigen::MatrixXf tile_max;            // 8·Kp/24 × chunk (the AVX2 kernel's tile maxima)
  Eigen::VectorXd acc;                 // K
  std::vector<int> cand_k;
  std::vector<double> cand_v;
  Eigen::MatrixXd future;              // N×A: Σ_o (selected score)
  std::vector<int> best_k;             // (a*Z + o)*N + b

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

    Rb.resize(N, A);
    for (int b = 0; b < N; ++b) Rb.row(b) = B[static_cast<std::size_t>(b)].transpose() * p.R;

    // B as CSR, and its own row block (for values()).
    std::vector<char> used(static_cast<std::size_t>(S), 0);
    for (int b = 0; b < N; ++b) {
      for (int s = 0; s < S; ++s) {
        const double v = B[static_cast<std::size_t>(b)][s];
        if (v == 0) continue;
        bcsr.col.push_back(s);
        bcsr.val.push_back(v);
        beliefs.count(b, v);
        used[static_cast<std::size_t>(s)] = 1;
      }
      bcsr.ptr.push_back(static_cast<int>(bcsr.col.size()));
    }
    beliefs.allocate(used.data(), S, kDenseMinDensity);
    for (int b = 0; b < N; ++b)
      for (int j = bcsr.row_begin(b); j < bcsr.row_end(b); ++j)
        beliefs.add(b, bcsr.col[static_cast<std::size_t>(j)], bcsr.val[static_cast<std::size_t>(j)]);
    beliefs.finish();
    bcsr.make_dense_if_full(N, S);
    beliefs.src = &bcsr;

    // The predicted beliefs B·T[a] (CSR, columns increasing).
    pred.resize(static_cast<std::size_t>(A));
    Eigen::VectorXd acc_s = Eigen::VectorXd::Zero(S);
    std::vector<char> touched_flag(static_cast<std::size_t>(S), 0);
    std::vector<int> touched;
    for (int a = 0; a < A; ++a) {
      const RowMajorSparse& T = p.T[static_cast<std::size_t>(a)];
      Csr& P = pred[static_cast<std::size_t>(a)];
      for (int b = 0; b < N; ++b) {
        for (int j = bcsr.row_begin(b); j < bcsr.row_end(b); ++j) {
          const double w = bcsr.val[static_cast<std::size_t>(j)];
          for (RowMajorSparse::InnerIterator it(T, bcsr.col[static_cast<std::size_t>(j)]); it; ++it) {
            const auto s2 = static_cast<std::size_t>(it.col());
            if (!touched_flag[s2]) {
              touched_flag[s2] = 1;
              touched.push_back(static_cast<int>(s2));
            }
            acc_s[static_cast<Eigen::Index>(s2)] += w * it.value();
          }
        }
        std::sort(touched.begin(), touched.end());
        for (int s2 : touched) {
          if (acc_s[s2] > 0) {
            P.col.push_back(s2);
            P.val.push_back(acc_s[s2]);
          }
          acc_s[s2] = 0;
          touched_flag[static_cast<std::size_t>(s2)] = 0;
        }
        touched.clear();
        P.ptr.push_back(static_cast<int>(P.col.size()));
      }
      P.make_dense_if_full(N, S);
    }

    // P_ao for every (a, o): two passes over the entries pred(b, s') · O[a](s', o) > 0.
    const std::size_t AZ = static_cast<std::size_t>(A) * static_cast<std::size_t>(Z);
    blocks.resize(AZ);
    std::vector<char> used_ao(AZ * static_cast<std::size_t>(S), 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (int a = 0; a < A; ++a) {
        const RowMajorSparse& Orow = O_rows[static_cast<std::size_t>(a)];
        const Csr& P = pred[static_cast<std::size_t>(a)];
        RowBlock* bl = &blocks[static_cast<std::size_t>(a) * static_cast<std::size_t>(Z)];
        char* used_a =  // pass 0 only (freed before pass 1)
            pass == 0 ? used_ao.data() + static_cast<std::size_t>(a) * static_cast<std::size_t>(Z) * static_cast<std::size_t>(S)
                      : nullptr;
        for (int b = 0; b < N; ++b)
          for (int j = P.row_begin(b); j < P.row_end(b); ++j) {
            const int s2 = P.col[static_cast<std::size_t>(j)];
            const double q = P.val[static_cast<std::size_t>(j)];
            for (RowMajorSparse::InnerIterator it(Orow, s2); it; ++it) {
              const double v = q * it.value();
              if (!(v > 0)) continue;
              if (pass == 0) {
                bl[it.col()].count(b, v);
                used_a[static_cast<std::size_t>(it.col()) * static_cast<std::size_t>(S) + static_cast<std::size_t>(s2)] = 1;
              } else {
                bl[it.col()].add(b, s2, v);
              }
            }
          }
      }
      if (pass == 0) {
        for (std::size_t ao = 0; ao < AZ; ++ao) blocks[ao].allocate(&used_ao[ao * static_cast<std::size_t>(S)], S, kDenseMinDensity);
        std::vector<char>().swap(used_ao);
      }
    }
    for (int a = 0; a < A; ++a)
      for (int o = 0; o < Z; ++o) {
        RowBlock& blk = blocks[static_cast<std::size_t>(a) * static_cast<std::size_t>(Z) + static_cast<std::size_t>(o)];
        blk.finish();
        if (blk.dense) {
          blk.src = &pred[static_cast<std::size_t>(a)];
          const Eigen::VectorXd oc = p.O[static_cast<std::size_t>(a)].col(o);
          blk.ocol.assign(oc.data(), oc.data() + S);
        }
      }
    future.resize(N, A);
  }

  /// For every row x of `blk` (an unnormalised successor belief of mass m): the selected vector
  /// k* = the lowest k with x·α_k ≥ max_j x·α_j − tie·m, and its exact score x·α_{k*}.
  template <class Sink>
  void row_max(const RowBlock& blk, Sink&& sink) {
    const Eigen::Index K = GT.rows();
    const auto R = static_cast<Eigen::Index>(blk.rows.size());
    if (R == 0) return;
    if (blk.dense) {
      // Screen in float, decide in double. With q = x/m (Σq = 1) every float score is within
      // e = (U+4)·u_f·max|Γ| (+ the dropped tiny entries) of the exact q·α_k, so every k that
      // can be within the tie tolerance of the exact maximum has a float score ≥ max − 2e − tie.
      const auto U = static_cast<Eigen::Index>(blk.ucols.size());
      const Eigen::MatrixXf* Gf = &GTf;
      if (!blk.all_cols) {
        gather_f.resize(GTf.rows(), U);
        for (Eigen::Index j = 0; j < U; ++j) gather_f.col(j) = GTf.col(blk.ucols[static_cast<std::size_t>(j)]);
        Gf = &gather_f;
      }
      const double e = (static_cast<double>(U) + 4) * kFloatEps * 1.01 * gmax +
                       static_cast<double>(U) * static_cast<double>(kFloatTiny) * gmax;
      // 1.05: room for the float rounding of max − slack itself (≤ u_f·max|Γ|, ~1% of e).
      const auto slack = static_cast<float>((2 * e + tie) * 1.05);
      // Values beyond float range (absurd models) cannot be screened: score every vector.
      const bool screen = gmax < 1e30;
      cand_k.resize(static_cast<std::size_t>(K));
      if (!screen)
        for (Eigen::Index k = 0; k < K; ++k) cand_k[static_cast<std::size_t>(k)] = static_cast<int>(k);
      for (Eigen::Index c0 = 0; c0 < R; c0 += kGemmChunk) {
        const Eigen::Index n = std::min(kGemmChunk, R - c0);
        const bool tiled = screen && screen_gemm(*Gf, blk.Xf, c0, round_up(n, kPadN), scores, tile_max, K);
        for (Eigen::Index r = 0; r < n; ++r) {
          const float* sc = screen ? scores.col(r).data() : nullptr;
          int nc = static_cast<int>(K);
#ifdef PPI_PBVI_X86_KERNELS
          if (tiled) nc = select_avx2(sc, tile_max.col(r).data(), K, slack, cand_k.data());
          else
#endif
          if (screen) nc = indices_above(sc, K, max_of(sc, K) - slack, cand_k.data());
          cand_v.resize(static_cast<std::size_t>(nc));
          double best = -std::numeric_limits<double>::infinity();
          for (int i = 0; i < nc; ++i) {
            const double v = blk.exact_dot(static_cast<std::size_t>(c0 + r), G->col(cand_k[static_cast<std::size_t>(i)]).data());
            cand_v[static_cast<std::size_t>(i)] = v;
            best = std::max(best, v);
          }
#ifdef PPI_PBVI_STATS
          g_stats_queries++; g_stats_candidates += nc;
#endif
          const double cut = best - tie * blk.mass[static_cast<std::size_t>(c0 + r)];
          std::size_t i = 0;
          while (cand_v[i] < cut) ++i;
          sink(blk.rows[static_cast<std::size_t>(c0 + r)], cand_v[i], cand_k[i]);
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
      const double cut = acc.maxCoeff() - tie * blk.mass[static_cast<std::size_t>(r)];
      Eigen::Index k = 0;
      while (acc[k] < cut) ++k;
      sink(blk.rows[static_cast<std::size_t>(r)], acc[k], static_cast<int>(k));
    }
  }

  void load(const AlphaVectors& gamma_in) {
    if (gamma_in.empty()) throw std::invalid_argument("PBVI backup of an empty alpha-vector set");
    if (gamma_in.num_states() != S)
      throw std::invalid_argument(fmt::format("alpha vectors have {} states, the model {}", gamma_in.num_states(), S));
    G = &gamma_in.vectors();
    GT = G->transpose();
    gmax = G->cwiseAbs().maxCoeff();
    GTf.setZero(round_up(GT.rows(), kPadK), S);  // zero rows pad the last micro-tile
    if (gmax < 1e30) GTf.topRows(GT.rows()) = GT.cast<float>();
    tie = pbvi_tie_tolerance(gamma_in);
  }

  Eigen::VectorXd values(const AlphaVectors& gamma_in) {
    load(gamma_in);
    Eigen::VectorXd out(N);
    row_max(beliefs, [&](int b, double m, int) { out[b] = m; });
    return out;
  }

  AlphaVectors backup(const AlphaVectors& gamma_in, Eigen::VectorXd* values_out, std::vector<std::vector<int>>* successors) {
    load(gamma_in);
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

    // a*(b) (lowest action within the tie tolerance of the best), the value, and the distinct
    // tuples (a*, k*(a*, ·, b)).
    std::unordered_map<std::vector<int>, int, TupleHash> tuple_ids;
    std::vector<std::vector<int>> tuples;
    if (values_out) values_out->resize(N);
    std::vector<int> key(static_cast<std::size_t>(Z) + 1);
    Eigen::VectorXd va(A);
    for (int b = 0; b < N; ++b) {
      for (int a = 0; a < A; ++a) va[a] = Rb(b, a) + gamma * future(b, a);
      const double cut = va.maxCoeff() - tie;
      int best_a = 0;
      while (va[best_a] < cut) ++best_a;
      if (values_out) (*values_out)[b] = va[best_a];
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
    if (successors) successors->clear();
    std::vector<std::vector<double>> out_vecs;
    std::vector<int> out_actions;
    Eigen::VectorXd v(S), alpha(S);
    for (const auto& t : tuples) {
      const int a = t[0];
      const RowMajorSparse& Orow = O_rows[static_cast<std::size_t>(a)];
      for (int s2 = 0; s2 < S; ++s2) {
        double x = 0;
        for (RowMajorSparse::InnerIterator it(Orow, s2); it; ++it)
          x += it.value() * (*G)(s2, t[static_cast<std::size_t>(it.col()) + 1]);
        v[s2] = x;
      }
      alpha.noalias() = pomdp.T[static_cast<std::size_t>(a)] * v;
      alpha = pomdp.R.col(a) + gamma * alpha;
      std::vector<double> content(alpha.data(), alpha.data() + S);
      if (seen.emplace(content, static_cast<int>(out_vecs.size())).second) {
        out_vecs.push_back(std::move(content));
        out_actions.push_back(a);
        if (successors) successors->emplace_back(t.begin() + 1, t.end());
      }
    }
    Eigen::MatrixXd M(S, static_cast<Eigen::Index>(out_vecs.size()));
    for (std::size_t k = 0; k < out_vecs.size(); ++k)
      M.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::VectorXd>(out_vecs[k].data(), S);
    G = nullptr;
    return AlphaVectors(std::move(M), std::move(out_actions));
  }
};

PbviBackup::PbviBackup(const Pomdp& pomdp, const BeliefSet& beliefs) : impl_(std::make_unique<Impl>(pomdp, beliefs)) {}
PbviBackup::~PbviBackup() = default;
PbviBackup::PbviBackup(PbviBackup&&) noexcept = default;
PbviBackup& PbviBackup::operator=(PbviBackup&&) noexcept = default;
AlphaVectors PbviBackup::operator()(const AlphaVectors& gamma, Eigen::VectorXd* values, std::vector<std::vector<int>>* successors) {
  return impl_->backup(gamma, values, successors);
}
Eigen::VectorXd PbviBackup::values(const AlphaVectors& gamma) { return impl_->values(gamma); }
std::size_t PbviBackup::num_beliefs() const { return static_cast<std::size_t>(impl_->N); }

// ---------------------------------------------------------------------------------------------

const char* to_string(PbviInit init) { return init == PbviInit::blind ? "blind" : "reward"; }

const std::vector<std::string>& pbvi_init_names() {
  static const std::vector<std::string> names = {"reward", "blind"};
  return names;
}

PbviInit parse_pbvi_init(std::string_view name) {
  if (name == "reward") return PbviInit::reward;
  if (name == "blind") return PbviInit::blind;
  throw UsageError(fmt::format("unknown PBVI start '{}' (choose reward or blind)", name));
}

void validate(const PbviOptions& options) {
  if (options.beliefs < 1)
    throw UsageError(fmt::format("PBVI needs at least 1 belief, but beliefs = {}", options.beliefs));
  if (options.backups < 1)
    throw UsageError(fmt::format("PBVI needs at least 1 backup (the first is the immediate reward), but backups = {}",
                                 options.backups));
  if (!std::isfinite(options.tolerance) || options.tolerance < 0)
    throw UsageError(fmt::format("the PBVI tolerance must be a finite number ≥ 0 (0 runs every backup), but tolerance = {}",
                                 options.tolerance));
  if (!std::isfinite(options.prune) || options.prune < 0)
    throw UsageError(fmt::format("the PBVI prune tolerance must be a finite number ≥ 0 (0 keeps every vector), but prune = {}",
                                 options.prune));
}

AlphaVectors pbvi_backup(const Pomdp& pomdp, const BeliefSet& beliefs, const AlphaVectors& gamma, Eigen::VectorXd* values) {
  PbviBackup op(pomdp, beliefs);
  return op(gamma, values);
}

namespace {
PbviResult run_pbvi(const Pomdp& pomdp, const BeliefSet& beliefs, const PbviOptions& options) {
  PbviResult result;
  result.beliefs_used = beliefs.size();
  if (options.init == PbviInit::blind && !(pomdp.discount < 1.0))
    throw UsageError(fmt::format("PBVI's blind start needs a discount below 1 (the model's is {})", pomdp.discount));
  AlphaVectors gamma = options.init == PbviInit::blind ? AlphaVectors::blind_policy(pomdp) : AlphaVectors::immediate_reward(pomdp);
  if (options.record_plan) result.plan.add_layer(gamma.actions(), {});
  result.backups_done = 1;
  if (options.backups > 1) {
    PbviBackup op(pomdp, beliefs);
    Eigen::MatrixXd belief_matrix;  // S×N, for pruning
    if (options.prune > 0) {
      belief_matrix.resize(pomdp.num_states(), static_cast<Eigen::Index>(beliefs.size()));
      for (std::size_t j = 0; j < beliefs.size(); ++j) belief_matrix.col(static_cast<Eigen::Index>(j)) = beliefs[j];
    }
    Eigen::VectorXd old_values, new_values;
    if (options.tolerance > 0) old_values = op.values(gamma);
    std::vector<std::vector<int>> successors;
    while (result.backups_done < options.backups) {
      gamma = op(gamma, nullptr, options.record_plan ? &successors : nullptr);
      if (options.prune > 0) {
        const std::vector<int> kept =
            kept_at_beliefs(gamma, belief_matrix, options.prune * std::max(1.0, gamma.vectors().cwiseAbs().maxCoeff()));
        gamma = subset(gamma, kept);
        if (options.record_plan && kept.size() != successors.size()) {
          std::vector<std::vector<int>> still;
          for (int k : kept) still.push_back(std::move(successors[static_cast<std::size_t>(k)]));
          successors.swap(still);
        }
      }
      if (options.record_plan) result.plan.add_layer(gamma.actions(), std::move(successors));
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
  ex.method = options.expansion;
  const BeliefSet beliefs = expand_beliefs(pomdp, ex, rng);
  PbviResult r = run_pbvi(pomdp, beliefs, options);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace ppi
