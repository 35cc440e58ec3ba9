#pragma once
/// The Ipopt adapter: solves a Problem (nlp_problem.hpp) with Ipopt 3.11 + MUMPS. Ipopt's headers stay in the .cpp.
///
/// Thread safety: Ipopt 3.11 with the sequential MUMPS of Debian 12 is not thread-safe (two concurrent solves crash,
/// or MUMPS aborts the process with exit code 0; build-notes.md). solve_with_ipopt() therefore holds one
/// process-wide mutex for the whole solve: calls from several threads are safe and run one after the other. Run
/// several processes for parallel solves.
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "optimizer/nlp_problem.hpp"

namespace aakd {

enum class HessianMode {
  kExact,          ///< every term's Hessian blocks (fails if a term provides none)
  kLimitedMemory,  ///< Ipopt's L-BFGS approximation; works for any problem
};

enum class BarrierStrategy {
  kMonotone,  ///< Fiacco–McCormick (Ipopt's default)
  kAdaptive,  ///< adaptive μ update: often fewer iterations on well-scaled problems
};

/// A primal-dual starting point from an earlier solve of a problem with the same variables and rows (the problem's
/// initial point is the primal part): its multipliers, as SolveResult returns them.
struct WarmStart {
  Eigen::VectorXd bound_multipliers_lower;  ///< z_L, dim n
  Eigen::VectorXd bound_multipliers_upper;  ///< z_U, dim n
  Eigen::VectorXd constraint_multipliers;   ///< λ, dim m
  double barrier_parameter = 1e-6;          ///< μ to restart from (Ipopt's mu_init; 0.1 is a cold start)
};

/// Ipopt settings, all set in code: ./ipopt.opt is never read. Defaults are Ipopt's own.
struct IpoptOptions {
  HessianMode hessian = HessianMode::kExact;
  BarrierStrategy barrier = BarrierStrategy::kMonotone;
  int max_iterations = 3000;
  double tolerance = 1e-8;                         ///< Ipopt "tol": scaled NLP error at convergence
  double constraint_violation_tolerance = 1e-4;    ///< Ipopt "constr_viol_tol", absolute, in constraint units
  double max_wall_time_s = kUnbounded;             ///< stops with kTimeLimit when exceeded (checked per iteration)
  int limited_memory_history = 6;                  ///< L-BFGS pairs kept (kLimitedMemory only)
  /// Stall exit (Ipopt's "acceptable" termination, status kSolvedToAcceptableLevel): stop when, for
  /// `stall_iterations` iterations in a row, the constraints hold to `stall_constraint_violation` and the objective
  /// changes by less than `stall_objective_change` (relative) per iteration — a feasible point the quasi-Newton
  /// tail only polishes. 0: Ipopt's own acceptable-point defaults.
  int stall_iterations = 0;
  double stall_objective_change = 1e-6;
  double stall_constraint_violation = 1e-5;
  std::string log_file;                            ///< Ipopt's iteration log (print level 5); empty: none
  /// Start from these multipliers too (Ipopt's warm_start_init_point, bound pushes 1e-9): a re-solve after a small
  /// change of the problem then needs a fraction of a cold start's iterations.
  std::optional<WarmStart> warm_start;
};

/// One row of progress, reported after every iteration (iteration 0 is the starting point).
struct IterationProgress {
  int iteration = 0;
  double objective = 0;
  double primal_infeasibility = 0;  ///< Ipopt's inf_pr (max constraint violation of the current iterate)
  double dual_infeasibility = 0;    ///< Ipopt's inf_du
  double barrier_parameter = 0;     ///< μ
  double elapsed_s = 0;             ///< wall time since the solve started
  bool restoration_phase = false;
};

/// Called once per iteration; return false to stop the solve (status kCancelled).
using ProgressCallback = std::function<bool(const IterationProgress&)>;

enum class SolveStatus {
  kSolved,
  kSolvedToAcceptableLevel,
  kInfeasible,          ///< converged to a point of local infeasibility
  kIterationLimit,
  kTimeLimit,
  kCancelled,           ///< the progress callback returned false
  kStepTooSmall,
  kDiverging,
  kRestorationFailed,
  kNumericalError,      ///< error in step computation, invalid number (NaN/Inf) in a term
  kInvalidProblem,      ///< too few degrees of freedom, invalid problem definition or option
  kInternalError,       ///< anything else Ipopt reports
};
std::string_view to_string(SolveStatus status);

struct SolveResult {
  SolveStatus status = SolveStatus::kInternalError;
  std::string ipopt_status;   ///< Ipopt's return code name, e.g. "Infeasible_Problem_Detected"
  std::string message;        ///< what that code means, in Ipopt's words
  int iterations = 0;
  double wall_time_s = 0;     ///< the solve itself, not the wait for the process-wide lock
  double objective = 0;       ///< at x
  double primal_infeasibility = 0;  ///< worst.violation (constraint rows; bounds are kept by the interior point)
  ConstraintViolation worst;        ///< the most violated row at x, with its set name and knot
  Eigen::VectorXd x;                ///< final point (the initial point when Ipopt returned none)
  WarmStart multipliers;            ///< at x (empty vectors when Ipopt returned none): to warm-start a re-solve
  std::vector<std::pair<std::string, Eigen::VectorXd>> variables;  ///< x split by variable set, in problem order

  bool succeeded() const {
    return status == SolveStatus::kSolved || status == SolveStatus::kSolvedToAcceptableLevel;
  }
  /// The final values of one variable set; throws InternalError for an unknown name.
  const Eigen::VectorXd& variable_values(std::string_view name) const;
  /// One line: status, iterations, objective, and the worst row ("… 'friction' row 3 (knot 12) violated by 0.2").
  std::string summary() const;
};

/// Solves `problem` from its variable sets' initial values. Exceptions thrown by terms are rethrown after Ipopt
/// returns. Throws InternalError when options.hessian is kExact and a term provides no Hessian.
SolveResult solve_with_ipopt(Problem& problem, const IpoptOptions& options = {},
                             const ProgressCallback& progress = {});

}  // namespace aakd
