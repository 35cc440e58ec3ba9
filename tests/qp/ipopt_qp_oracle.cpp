#include "tests/qp/ipopt_qp_oracle.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <cmath>
#include <utility>
#include <vector>

namespace aakd::test {
namespace {

using Ipopt::Index;
using Ipopt::Number;

/// Ipopt's "infinite" bound (its default nlp_upper_bound_inf is 1e19).
constexpr Number kIpoptInfinity = 2e19;

Number finite_or_ipopt_infinity(double v) {
  if (std::isinf(v)) return v > 0 ? kIpoptInfinity : -kIpoptInfinity;
  return v;
}

/// min ½xᵀHx + gᵀx s.t. [A_eq; C] x ∈ [[b_eq; l], [b_eq; u]], dense derivatives.
class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const DenseQp& qp, IpoptQpResult& out) : qp_(qp), out_(out) {
    // Constraint Jacobian pattern: the structural non-zeros only (MPC friction rows have 2 of 180).
    for (Eigen::Index i = 0; i < qp.A_eq.rows() + qp.C.rows(); ++i) {
      for (Eigen::Index j = 0; j < qp.H.cols(); ++j) {
        if (constraint_entry(i, j) != 0.0) {
          jacobian_entries_.emplace_back(static_cast<Index>(i), static_cast<Index>(j));
        }
      }
    }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_hess, IndexStyleEnum& style) override {
    n = static_cast<Index>(qp_.H.rows());
    m = static_cast<Index>(qp_.A_eq.rows() + qp_.C.rows());
    nnz_jac = static_cast<Index>(jacobian_entries_.size());
    nnz_hess = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -kIpoptInfinity;
      x_u[i] = kIpoptInfinity;
    }
    const Index m_eq = static_cast<Index>(qp_.A_eq.rows());
    for (Index i = 0; i < m; ++i) {
      g_l[i] = i < m_eq ? qp_.b_eq(i) : finite_or_ipopt_infinity(qp_.l(i - m_eq));
      g_u[i] = i < m_eq ? qp_.b_eq(i) : finite_or_ipopt_infinity(qp_.u(i - m_eq));
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i) x[i] = 0.0;
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    f = 0.5 * xv.dot(qp_.H * xv) + qp_.g.dot(xv);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd>(grad, n) = qp_.H * xv + qp_.g;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> xv(x, n);
    Eigen::Map<Eigen::VectorXd> gv(g, m);
    gv.head(qp_.A_eq.rows()) = qp_.A_eq * xv;
    gv.tail(qp_.C.rows()) = qp_.C * xv;
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    for (std::size_t k = 0; k < jacobian_entries_.size(); ++k) {
      const auto [i, j] = jacobian_entries_[k];
      if (values == nullptr) {
        rows[k] = i;
        cols[k] = j;
      } else {
        values[k] = constraint_entry(i, j);
      }
    }
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    Index k = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++k) {
        if (values == nullptr) {
          rows[k] = i;
          cols[k] = j;
        } else {
          values[k] = obj_factor * qp_.H(i, j);
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.solved = status == Ipopt::SUCCESS;
    out_.infeasible = status == Ipopt::LOCAL_INFEASIBILITY || status == Ipopt::RESTORATION_FAILURE;
    out_.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    out_.objective = obj_value;
  }

 private:
  [[nodiscard]] double constraint_entry(Eigen::Index i, Eigen::Index j) const {
    return i < qp_.A_eq.rows() ? qp_.A_eq(i, j) : qp_.C(i - qp_.A_eq.rows(), j);
  }

  const DenseQp& qp_;
  IpoptQpResult& out_;
  std::vector<std::pair<Index, Index>> jacobian_entries_;
};

}  // namespace

IpoptQpResult solve_with_ipopt(const DenseQp& qp) {
  IpoptQpResult result;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-12);
  // No early "acceptable" exit (default: 15 iterations in a row below 1e-6): a random MPC QP built with FMA took
  // it at a scaled error of 2e-8 on a slow stretch; allowed to go on, it reaches 4e-13 in 81 iterations.
  app->Options()->SetNumericValue("acceptable_tol", 1e-9);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  app->Options()->SetIntegerValue("max_iter", 500);
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return result;
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new QpTnlp(qp, result);
  app->OptimizeTNLP(tnlp);
  return result;
}

}  // namespace aakd::test
