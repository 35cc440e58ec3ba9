#include "optimizer/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <optional>

#include "optimizer/nlp_detail.hpp"

namespace aakd {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using Clock = std::chrono::steady_clock;

/// Ipopt treats bounds beyond ±1e19 (its nlp_*_bound_inf defaults) as absent; ±kUnbounded maps past that.
constexpr double kIpoptInfinity = 2e19;
/// Ipopt's file log at print level 5 shows one line per iteration plus the final statistics.
constexpr int kLogFilePrintLevel = 5;
/// MUMPS's working space over its own estimate, percent (Ipopt's default 1000). At 10× the estimate the planner
/// spent 16–29 % of its time in MUMPS's memset and the page faults behind it, at every factorisation (front flip
/// 16.8 → 13.7 s, 340 k → 22 k minor faults; back flip 30.6 → 21.6 s; the same iterates). Where 2× falls short,
/// MUMPS reports it and Ipopt's interface enlarges the space and factorises again.
constexpr int kMumpsWorkspacePercent = 100;

/// One mutex for every solve in the process: Ipopt 3.11 + MUMPS (sequential) keep global state and are not
/// thread-safe (build-notes.md). This is the only shared mutable state of the optimizer library, on purpose.
std::mutex& ipopt_mutex() {
  static std::mutex mutex;
  return mutex;
}

double elapsed_s(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// The TNLP adapter: forwards Ipopt's callbacks to the Problem and records what the result needs.
class ProblemTnlp final : public Ipopt::TNLP {
 public:
  ProblemTnlp(Problem& problem, const IpoptOptions& options, const ProgressCallback& progress, Clock::time_point start)
      : problem_(problem), options_(options), progress_(progress), start_(start) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = problem_.num_variables();
    m = problem_.num_constraints();
    nnz_jac_g = static_cast<Index>(problem_.jacobian_rows().size());
    nnz_h_lag = options_.hessian == HessianMode::kExact ? static_cast<Index>(problem_.hessian_rows().size()) : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    return guarded([&] {
      Eigen::Map<Eigen::VectorXd> xl(x_l, n), xu(x_u, n), gl(g_l, m), gu(g_u, m);
      problem_.variable_bounds(xl, xu);
      problem_.constraint_bounds(gl, gu);
      for (auto* v : {&xl, &xu, &gl, &gu}) *v = v->cwiseMax(-kIpoptInfinity).cwiseMin(kIpoptInfinity);
    });
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    // Multipliers only for a warm start (Ipopt asks for them only when warm_start_init_point is on).
    const std::optional<WarmStart>& warm = options_.warm_start;
    if ((init_z || init_lambda) && !warm) return false;
    return guarded([&] {
      if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = problem_.initial_point();
      if (init_z) {
        nlp_detail::demand(warm->bound_multipliers_lower.size() == n && warm->bound_multipliers_upper.size() == n,
                           [] { return std::string("warm start: bound multipliers of another problem"); });
        Eigen::Map<Eigen::VectorXd>(z_L, n) = warm->bound_multipliers_lower;
        Eigen::Map<Eigen::VectorXd>(z_U, n) = warm->bound_multipliers_upper;
      }
      if (init_lambda) {
        nlp_detail::demand(warm->constraint_multipliers.size() == m,
                           [] { return std::string("warm start: constraint multipliers of another problem"); });
        Eigen::Map<Eigen::VectorXd>(lambda, m) = warm->constraint_multipliers;
      }
    });
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    return guarded([&] { obj_value = problem_.objective(x); });
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    return guarded([&] { problem_.objective_gradient(x, Eigen::Map<Eigen::VectorXd>(grad_f, n)); });
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    return guarded([&] { problem_.constraint_values(x, Eigen::Map<Eigen::VectorXd>(g, m)); });
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele_jac, Index* i_row, Index* j_col,
                  Number* values) override {
    return guarded([&] {
      if (values == nullptr) {
        std::copy(problem_.jacobian_rows().begin(), problem_.jacobian_rows().end(), i_row);
        std::copy(problem_.jacobian_cols().begin(), problem_.jacobian_cols().end(), j_col);
      } else {
        problem_.jacobian_values(x, Eigen::Map<Eigen::VectorXd>(values, nele_jac));
      }
    });
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index nele_hess,
              Index* i_row, Index* j_col, Number* values) override {
    return guarded([&] {
      if (values == nullptr) {
        std::copy(problem_.hessian_rows().begin(), problem_.hessian_rows().end(), i_row);
        std::copy(problem_.hessian_cols().begin(), problem_.hessian_cols().end(), j_col);
      } else {
        problem_.hessian_values(x, obj_factor, lambda, Eigen::Map<Eigen::VectorXd>(values, nele_hess));
      }
    });
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L, const Number* z_U, Index m,
                         const Number*, const Number* lambda, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    final_x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    final_multipliers_.bound_multipliers_lower = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    final_multipliers_.bound_multipliers_upper = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    final_multipliers_.constraint_multipliers = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj_value, Number inf_pr, Number inf_du,
                             Number mu, Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    last_iteration_ = iter;
    if (term_exception_) return false;  // a term threw: stop now, rethrow after the solve
    const double elapsed = elapsed_s(start_);
    if (progress_) {
      const IterationProgress row{iter, obj_value, inf_pr, inf_du, mu, elapsed,
                                  mode == Ipopt::RestorationPhaseMode};
      bool keep_going = false;
      if (!guarded([&] { keep_going = progress_(row); })) return false;
      if (!keep_going) return false;
    }
    if (elapsed > options_.max_wall_time_s) {
      time_limit_hit_ = true;
      return false;
    }
    return true;
  }

  const std::optional<Eigen::VectorXd>& final_x() const { return final_x_; }
  const WarmStart& final_multipliers() const { return final_multipliers_; }
  int last_iteration() const { return last_iteration_; }
  bool time_limit_hit() const { return time_limit_hit_; }
  std::exception_ptr term_exception() const { return term_exception_; }

 private:
  /// Ipopt must not see C++ exceptions from our terms: keep the first, report failure to Ipopt.
  template <typename F>
  bool guarded(F&& f) {
    try {
      f();
      return true;
    } catch (...) {
      if (!term_exception_) term_exception_ = std::current_exception();
      return false;
    }
  }

  Problem& problem_;
  const IpoptOptions& options_;
  const ProgressCallback& progress_;
  Clock::time_point start_;
  std::optional<Eigen::VectorXd> final_x_;
  WarmStart final_multipliers_;
  int last_iteration_ = 0;
  bool time_limit_hit_ = false;
  std::exception_ptr term_exception_;
};

struct StatusText {
  SolveStatus status;
  const char* name;
  const char* message;
};

/// Ipopt's return codes with the wording of its EXIT messages.
StatusText describe(Ipopt::ApplicationReturnStatus code) {
  using S = SolveStatus;
  switch (code) {
    case Ipopt::Solve_Succeeded:
      return {S::kSolved, "Solve_Succeeded", "Optimal Solution Found."};
    case Ipopt::Solved_To_Acceptable_Level:
      return {S::kSolvedToAcceptableLevel, "Solved_To_Acceptable_Level", "Solved To Acceptable Level."};
    case Ipopt::Infeasible_Problem_Detected:
      return {S::kInfeasible, "Infeasible_Problem_Detected",
              "Converged to a point of local infeasibility. Problem may be infeasible."};
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return {S::kStepTooSmall, "Search_Direction_Becomes_Too_Small", "Search Direction is becoming Too Small."};
    case Ipopt::Diverging_Iterates:
      return {S::kDiverging, "Diverging_Iterates", "Iterates diverging; problem might be unbounded."};
    case Ipopt::User_Requested_Stop:
      return {S::kCancelled, "User_Requested_Stop", "Stopping optimization at current point as requested by user."};
    case Ipopt::Feasible_Point_Found:
      return {S::kSolvedToAcceptableLevel, "Feasible_Point_Found", "Feasible point for square problem found."};
    case Ipopt::Maximum_Iterations_Exceeded:
      return {S::kIterationLimit, "Maximum_Iterations_Exceeded", "Maximum Number of Iterations Exceeded."};
    case Ipopt::Restoration_Failed:
      return {S::kRestorationFailed, "Restoration_Failed", "Restoration Failed!"};
    case Ipopt::Error_In_Step_Computation:
      return {S::kNumericalError, "Error_In_Step_Computation", "Error in step computation (regularization becomes too large?)!"};
    case Ipopt::Maximum_CpuTime_Exceeded:
      return {S::kTimeLimit, "Maximum_CpuTime_Exceeded", "Maximum CPU time exceeded."};
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return {S::kInvalidProblem, "Not_Enough_Degrees_Of_Freedom", "Problem has too few degrees of freedom."};
    case Ipopt::Invalid_Problem_Definition:
      return {S::kInvalidProblem, "Invalid_Problem_Definition", "Problem has inconsistent variable bounds or constraint sides."};
    case Ipopt::Invalid_Option:
      return {S::kInvalidProblem, "Invalid_Option", "Invalid option encountered."};
    case Ipopt::Invalid_Number_Detected:
      return {S::kNumericalError, "Invalid_Number_Detected",
              "Invalid number in NLP function or derivative detected."};
    case Ipopt::Unrecoverable_Exception:
      return {S::kInternalError, "Unrecoverable_Exception", "Some uncaught Ipopt exception encountered."};
    case Ipopt::NonIpopt_Exception_Thrown:
      return {S::kInternalError, "NonIpopt_Exception_Thrown", "Unknown Exception caught in Ipopt."};
    case Ipopt::Insufficient_Memory:
      return {S::kInternalError, "Insufficient_Memory", "Not enough memory."};
    case Ipopt::Internal_Error:
      return {S::kInternalError, "Internal_Error", "INTERNAL ERROR: Unknown SolverReturn value - Notify IPOPT Authors."};
  }
  return {S::kInternalError, "Unknown", "Ipopt returned an unknown status code."};
}

void set_options(Ipopt::OptionsList& list, const IpoptOptions& options) {
  list.SetStringValue("option_file_name", "");  // never read ./ipopt.opt: results must not depend on the cwd
  list.SetStringValue("sb", "yes");             // no banner: library code never prints to stdout
  list.SetIntegerValue("print_level", 0);
  list.SetIntegerValue("mumps_mem_percent", kMumpsWorkspacePercent);
  list.SetStringValue("hessian_approximation",
                      options.hessian == HessianMode::kExact ? "exact" : "limited-memory");
  list.SetIntegerValue("limited_memory_max_history", options.limited_memory_history);
  list.SetStringValue("mu_strategy", options.barrier == BarrierStrategy::kAdaptive ? "adaptive" : "monotone");
  list.SetIntegerValue("max_iter", options.max_iterations);
  list.SetNumericValue("tol", options.tolerance);
  list.SetNumericValue("constr_viol_tol", options.constraint_violation_tolerance);
  if (options.stall_iterations > 0) {
    // Only feasibility, complementarity and the objective's progress decide; dual infeasibility (which a
    // limited-memory Hessian drives down slowly) and the overall error do not.
    constexpr double kIgnored = 1e20;
    list.SetIntegerValue("acceptable_iter", options.stall_iterations);
    list.SetNumericValue("acceptable_tol", kIgnored);
    list.SetNumericValue("acceptable_dual_inf_tol", kIgnored);
    list.SetNumericValue("acceptable_constr_viol_tol", options.stall_constraint_violation);
    list.SetNumericValue("acceptable_compl_inf_tol", options.stall_constraint_violation);
    list.SetNumericValue("acceptable_obj_change_tol", options.stall_objective_change);
  }
  if (!options.log_file.empty()) {
    list.SetStringValue("output_file", options.log_file);
    list.SetIntegerValue("file_print_level", kLogFilePrintLevel);
  }
  if (options.warm_start) {
    // Keep the start where it is: Ipopt's default pushes (1e-2) would move a converged point off its active set.
    constexpr double kWarmStartPush = 1e-9;
    list.SetStringValue("warm_start_init_point", "yes");
    for (const char* name : {"warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
                             "warm_start_slack_bound_frac", "warm_start_mult_bound_push"}) {
      list.SetNumericValue(name, kWarmStartPush);
    }
    list.SetNumericValue("mu_init", options.warm_start->barrier_parameter);
  }
}

}  // namespace

std::string_view to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kSolvedToAcceptableLevel: return "solved to acceptable level";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kIterationLimit: return "iteration limit";
    case SolveStatus::kTimeLimit: return "time limit";
    case SolveStatus::kCancelled: return "cancelled";
    case SolveStatus::kStepTooSmall: return "step too small";
    case SolveStatus::kDiverging: return "diverging";
    case SolveStatus::kRestorationFailed: return "restoration failed";
    case SolveStatus::kNumericalError: return "numerical error";
    case SolveStatus::kInvalidProblem: return "invalid problem";
    case SolveStatus::kInternalError: return "internal error";
  }
  return "unknown";
}

const Eigen::VectorXd& SolveResult::variable_values(std::string_view name) const {
  for (const auto& [set, values] : variables)
    if (set == name) return values;
  nlp_detail::fail("solve result has no variable set named '" + std::string(name) + "'");
}

std::string SolveResult::summary() const {
  std::string text = std::string(to_string(status)) + " (Ipopt " + ipopt_status + ": " + message + ") after " +
                     std::to_string(iterations) + " iterations, " + nlp_detail::number(wall_time_s) +
                     " s, objective " + nlp_detail::number(objective);
  if (!worst.constraint_set.empty()) {
    text += "; worst constraint '" + worst.constraint_set + "' row " + std::to_string(worst.row);
    if (worst.knot != kNoKnot) text += " (knot " + std::to_string(worst.knot) + ")";
    text += " violated by " + nlp_detail::number(worst.violation);
  }
  return text;
}

SolveResult solve_with_ipopt(Problem& problem, const IpoptOptions& options, const ProgressCallback& progress) {
  nlp_detail::demand(options.hessian != HessianMode::kExact || problem.provides_hessian(), [&] {
    return "exact Hessian requested, but " + problem.first_term_without_hessian() +
           " provides none; use HessianMode::kLimitedMemory";
  });

  const std::lock_guard<std::mutex> lock(ipopt_mutex());
  const Clock::time_point start = Clock::now();

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  set_options(*app->Options(), options);
  Ipopt::SmartPtr<ProblemTnlp> tnlp = new ProblemTnlp(problem, options, progress, start);

  Ipopt::ApplicationReturnStatus code = app->Initialize();
  if (code == Ipopt::Solve_Succeeded) code = app->OptimizeTNLP(tnlp);

  if (tnlp->term_exception()) std::rethrow_exception(tnlp->term_exception());

  SolveResult result;
  const StatusText text = describe(code);
  result.status = text.status;
  result.ipopt_status = text.name;
  result.message = text.message;
  if (code == Ipopt::User_Requested_Stop && tnlp->time_limit_hit()) {
    result.status = SolveStatus::kTimeLimit;
    result.message = "Wall-time limit of " + nlp_detail::number(options.max_wall_time_s) + " s exceeded.";
  }
  // Statistics() is null when Ipopt failed before iterating (build-notes.md); fall back to our own count.
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = app->Statistics();
  result.iterations = Ipopt::IsValid(statistics) ? statistics->IterationCount() : tnlp->last_iteration();

  result.x = tnlp->final_x() ? *tnlp->final_x() : problem.initial_point();
  result.multipliers = tnlp->final_multipliers();
  result.objective = problem.objective(result.x.data());
  Eigen::VectorXd g(problem.num_constraints());
  problem.constraint_values(result.x.data(), g);
  result.worst = problem.worst_violation(g);
  result.primal_infeasibility = result.worst.violation;
  for (const auto& set : problem.variable_sets()) {
    const VariableId id = problem.variable_id(set.name);
    result.variables.emplace_back(set.name, result.x.segment(problem.variable_offset(id), id.size));
  }
  result.wall_time_s = elapsed_s(start);
  return result;
}

}  // namespace aakd
