#pragma once
#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// The image-search problem of Doshi-Velez et al. (NIPS 2010, §4: "identifying a unique pixel
/// in an 8x8 grid with three type of filters with varying cost and scales", 16321 states),
/// recovered from Finale Doshi-Velez's create_hard_image_problem.m / image_hard.mat
/// (shared/problems/domains.md §5): 16321 states / 10 actions / 5 observations, γ = 0.95.
///
/// State: the target pixel (tx, ty) ∈ 1..8², fixed for the episode; a window at zoom level
/// k ∈ 1..4 (side 8, 4, 2, 1) and position (wx, wy) ∈ 1..2^(k−1)²; the current filter
/// f ∈ 1..3; plus the terminal state `submitted`. Index (tx−1) + 8(ty−1) + 64(f−1) + 192·w,
/// w = the window's rank by level, then wx, then wy; names t<tx><ty>-k<k>w<wx><wy>-f<f>.
/// Quadrant of the target in the window: q1 low x low y, q2 high x, q3 high y, q4 both,
/// `outside` when it is not in the window; a single-pixel window containing it is q1.
/// Actions:
///   run-filter: state unchanged, reward −4^(4−k) (−64, −16, −4, −1); observes the quadrant
///     surely if f = k, else a uniform symbol — filter f works only at level f.
///   submit: to `submitted`; +500 if the window is the target pixel (k = 4), else −250.
///   filter1..filter3: select the filter. zoom1..zoom4: zoom into that quadrant (no-op at
///   k = 4). zoom-out: back to the parent window (no-op at k = 1). These pay 0.
/// Every action but run-filter observes a uniform symbol; `submitted` is absorbing, reward 0.
/// b0: target uniform, whole image (k = 1), filter 1. The expert sequence — run, zoom, filter2,
/// run, zoom, filter3, run, zoom, submit — earns 500 − 84 = 416. No choices were needed.
/// Episodes in the paper: at most 50 steps, end on +500.
Pomdp image_search();

}  // namespace ppi::domains
