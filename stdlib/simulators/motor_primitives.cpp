#include "stdlib/simulators/motor_primitives.hpp"

#include <dlib/clustering.h>
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace ppi::simulators {

PrimitiveClustering cluster_primitives(const std::vector<Eigen::VectorXd>& actions, int k) {
  if (k < 1 || actions.size() < static_cast<std::size_t>(k))
    throw std::invalid_argument(fmt::format("{} actions cannot be clustered into {} primitives", actions.size(), k));
  using Sample = dlib::matrix<double, 0, 1>;
  const Eigen::Index d = actions.front().size();
  std::vector<Sample> samples;
  for (const Eigen::VectorXd& a : actions) {
    if (a.size() != d) throw std::invalid_argument("the actions to cluster differ in size");
    Sample s(d);
    for (Eigen::Index j = 0; j < d; ++j) s(j) = a(j);
    samples.push_back(s);
  }
  std::vector<Sample> centres;
  dlib::pick_initial_centers(k, centres, samples, dlib::linear_kernel<Sample>());
  dlib::find_clusters_using_kmeans(samples, centres);
  PrimitiveClustering out;
  for (const Sample& c : centres) {
    Eigen::VectorXd p(d);
    for (Eigen::Index j = 0; j < d; ++j) p(j) = c(j);
    out.primitives.push_back(p);
  }
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const Eigen::VectorXd& a : actions) mean += a / static_cast<double>(actions.size());
  double error = 0, spread = 0;
  for (const Eigen::VectorXd& a : actions) {
    int best = 0;
    for (int c = 1; c < k; ++c)
      if ((a - out.primitives[static_cast<std::size_t>(c)]).squaredNorm() < (a - out.primitives[static_cast<std::size_t>(best)]).squaredNorm()) best = c;
    out.assignment.push_back(best);
    error += (a - out.primitives[static_cast<std::size_t>(best)]).squaredNorm();
    spread += (a - mean).squaredNorm();
  }
  out.rms_error = std::sqrt(error / static_cast<double>(actions.size()));
  out.rms_spread = std::sqrt(spread / static_cast<double>(actions.size()));
  return out;
}

}  // namespace ppi::simulators
