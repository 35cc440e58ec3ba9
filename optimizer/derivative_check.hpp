#pragma once
/// Finite-difference check of every term's derivatives (Jacobian, gradient, Hessian) and of its declared sparsity.
///
/// Central differences with step h_j = relative_step · max(1, |x_j|). An entry passes when
///   |analytic − numeric| <= absolute_tolerance · max(1, |value_i|) + relative_tolerance · max(|analytic|, |numeric|)
/// where value_i is the differentiated function's row at x (g_i for a Jacobian, f for a gradient, the i-th
/// first-derivative of λᵀg or f for a Hessian). Why these defaults: with h ≈ ε^(1/3) ≈ 6e-6 the central difference
/// has round-off ≈ ε|value|/h ≈ 4e-11 |value| and truncation ≈ h²/6 |third derivative| ≈ 6e-12 |…| (times
/// max(1,|x_j|)²); the tolerances sit 4–5 orders above both, yet a wrong derivative (sign, factor, missing term)
/// is off by the order of the derivative itself and fails.
///
/// Sparsity: the analytic derivative lives only in the declared pattern; a numeric entry that is nonzero beyond the
/// tolerance outside the pattern is a failure of its own ("undeclared"): the declared pattern must be complete.
/// The Jacobian check perturbs every variable of the problem, so a term that reads a variable set it declared no
/// block for is caught too. Cost: two term evaluations per variable; use small problems (few knots) in tests.
#include <string>
#include <vector>

#include "optimizer/nlp_problem.hpp"

namespace aakd {

struct DerivativeCheckOptions {
  double relative_step = 6e-6;       ///< ≈ cbrt(machine epsilon), see above
  double absolute_tolerance = 1e-6;  ///< scaled by max(1, |value_i|)
  double relative_tolerance = 1e-5;
  bool check_hessians = true;        ///< also check terms that provide a Hessian
  unsigned multiplier_seed = 1;      ///< constraint Hessians are checked for λ uniform in [0.5, 1.5] from this seed
};

struct DerivativeEntry {
  int row = -1;             ///< term row (Jacobian), 0 (gradient), global variable (Hessian)
  int column = -1;          ///< global variable index
  double analytic = 0;
  double numeric = 0;
  double error_ratio = 0;   ///< |analytic − numeric| / tolerance of the entry: above 1 fails
  bool declared = true;     ///< entry is in the term's declared sparsity pattern
};

struct DerivativeReport {
  std::string term;         ///< "constraint 'name'" or "cost 'name'"
  std::string derivative;   ///< "jacobian", "gradient" or "hessian"
  int entries_checked = 0;
  int failures = 0;               ///< entries above tolerance (undeclared ones included)
  int undeclared_nonzeros = 0;    ///< of which outside the declared pattern
  DerivativeEntry worst;          ///< the entry with the largest error_ratio
  std::string worst_where;        ///< the worst entry in words: "row 4 (knot 1), x[2]"

  bool passed() const { return failures == 0; }
  std::string summary() const;
};

DerivativeReport check_jacobian(const Problem& problem, const ConstraintSet& constraint, const Eigen::VectorXd& x,
                                const DerivativeCheckOptions& options = {});
DerivativeReport check_gradient(const Problem& problem, const Cost& cost, const Eigen::VectorXd& x,
                                const DerivativeCheckOptions& options = {});
/// Σ λ_i ∇²g_i against central differences of the (analytic) Jᵀλ, over the variables of the term's Jacobian blocks.
DerivativeReport check_hessian(const Problem& problem, const ConstraintSet& constraint, const Eigen::VectorXd& x,
                               const DerivativeCheckOptions& options = {});
/// ∇²f against central differences of the (analytic) gradient.
DerivativeReport check_hessian(const Problem& problem, const Cost& cost, const Eigen::VectorXd& x,
                               const DerivativeCheckOptions& options = {});

/// Every term of the problem: Jacobians, gradients and (when provided and options.check_hessians) Hessians.
std::vector<DerivativeReport> check_derivatives(const Problem& problem, const Eigen::VectorXd& x,
                                                const DerivativeCheckOptions& options = {});

}  // namespace aakd
