#pragma once
/// Ipopt as an independent oracle for the QP tests (Ipopt's headers stay in the .cpp).
/// Ipopt is not thread-safe: call this from one thread only (GoogleTest runs tests sequentially).
#include <Eigen/Core>

#include "optimizer/qp_dense.hpp"

namespace aakd::test {

struct IpoptQpResult {
  bool solved = false;      ///< Ipopt reported Solve_Succeeded
  bool infeasible = false;  ///< Ipopt reported Infeasible_Problem_Detected (or a failed restoration)
  Eigen::VectorXd x;
  double objective = 0.0;
};

/// Solves the QP with Ipopt: exact dense Hessian and Jacobian, tol 1e-12, no bound relaxation.
IpoptQpResult solve_with_ipopt(const DenseQp& qp);

}  // namespace aakd::test
