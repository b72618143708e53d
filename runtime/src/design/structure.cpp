// Relative degree, zero dynamics and the structural analysis at the operating point
// (structure.hpp, docs/analyze.md).
#include "mbgen/design/structure.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace mbgen {

int RelativeDegree::total() const {
  int sum = 0;
  for (int r : degree) sum += r;
  return sum;
}

RelativeDegree relative_degrees(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                const Eigen::MatrixXd& H, double tolerance) {
  const int outputs = static_cast<int>(H.rows()), states = static_cast<int>(A.rows());
  RelativeDegree r;
  r.degree.assign(static_cast<std::size_t>(outputs), 0);
  r.decoupling = Eigen::MatrixXd::Zero(outputs, B.cols());
  Eigen::MatrixXd power = B;   // A^(k-1) B
  double scale = std::max(1.0, B.norm());
  for (int k = 1; k <= states; ++k) {
    const Eigen::MatrixXd markov = H * power;
    for (int i = 0; i < outputs; ++i) {
      int& degree = r.degree[static_cast<std::size_t>(i)];
      if (degree == 0 && markov.row(i).norm() > tolerance * scale) {
        degree = k;
        r.decoupling.row(i) = markov.row(i);
      }
    }
    power = A * power;
    scale *= 1.0 + A.norm();
  }
  r.singular_values = r.decoupling.jacobiSvd().singularValues();
  const bool every_output = std::find(r.degree.begin(), r.degree.end(), 0) == r.degree.end();
  const double largest = r.singular_values.size() > 0 ? r.singular_values(0) : 0.0;
  r.nonsingular = every_output && outputs == B.cols() && r.singular_values.size() == outputs &&
                  r.singular_values(outputs - 1) > tolerance * std::max(1.0, largest);
  return r;
}

int zero_dynamics_dimension(const RelativeDegree& r, int state_dimension) {
  return r.nonsingular ? state_dimension - r.total() : -1;
}

Eigen::MatrixXd angle_measurement(int n) {
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, 2 * n);
  H.leftCols(n).setIdentity();
  return H;
}

StructuralAnalysis analyze_linearization(const Linearization& at) {
  const int n = static_cast<int>(at.q.size());
  StructuralAnalysis s;
  s.at = at;
  s.H = angle_measurement(n);
  s.relative_degree = relative_degrees(at.A, at.B, s.H);
  s.inverse_mass_residual =
      (s.relative_degree.decoupling * at.M - Eigen::MatrixXd::Identity(n, n)).norm();
  s.zero_dynamics = zero_dynamics_dimension(s.relative_degree, 2 * n);
  s.eigenvalues = sorted_eigenvalues(at.A);
  s.controllability = hautus_test_at(at.A, at.B, s.eigenvalues);
  s.observability = observability_test(at.A, s.H, s.eigenvalues);
  return s;
}

}  // namespace mbgen
