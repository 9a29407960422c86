#include "runtime/simulator.hpp"

namespace ppi {
namespace {
// Draws a column index from row `row` of a row-major sparse matrix whose rows sum to 1.
// (Iterate the matrix itself: an InnerIterator over a .row() block would start at row 0.)
int sample_row(Rng& rng, const TransitionMatrix& m, int row) {
  double u = uniform01(rng);
  int last = -1;
  for (TransitionMatrix::InnerIterator it(m, row); it; ++it) {
    if (it.value() <= 0) continue;
    last = static_cast<int>(it.index());
    u -= it.value();
    if (u < 0) return last;
  }
  return last;  // rounding: the row sums to 1 within 1e-9
}
}  // namespace

Simulator::Simulator(const Pomdp& pomdp, Rng& rng) : pomdp_(pomdp), rng_(rng) { reset(); }

void Simulator::reset() { state_ = sample_index(rng_, pomdp_.start, 1.0); }

StepResult Simulator::step(int action) {
  StepResult r;
  r.reward = pomdp_.R(state_, action);
  r.next_state = sample_row(rng_, pomdp_.T[action], state_);
  // O is column-major; a row of it is reached through the transpose's column.
  double u = uniform01(rng_);
  const auto& O = pomdp_.O[action];
  int obs = -1;
  for (int o = 0; o < O.cols() && u >= 0; ++o) {
    const double p = O.coeff(r.next_state, o);
    if (p > 0) {
      obs = o;
      u -= p;
    }
  }
  r.observation = obs;
  state_ = r.next_state;
  return r;
}

}  // namespace ppi
