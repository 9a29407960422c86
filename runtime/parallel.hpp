#pragma once
// Deterministic parallel loops: body(i) for i = 0..n-1 on up to `threads` std::threads. Work is
// handed out in index order; each index must write only its own results and draw only from a
// stream derived from its own coordinates, so results never depend on the thread count.
#include <functional>

namespace ppi {

/// Runs body(i) for i = 0..n-1 on min(threads, n) threads (threads ≤ 1: in the calling thread, in
/// order). If any body throws, the others still finish and the exception of the lowest failing
/// index is rethrown. Throws std::invalid_argument for n < 0.
void parallel_for(int n, int threads, const std::function<void(int i)>& body);

}  // namespace ppi
