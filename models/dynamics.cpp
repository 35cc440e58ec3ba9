// Explicit instantiations for double, so that users of the common scalar do not recompile the algorithms.
#include "models/dynamics.hpp"

namespace aakd {

template struct Data<double>;
template void forward_kinematics(const Model&, Data<double>&, const VecXd&);
template void forward_kinematics(const Model&, Data<double>&, const VecXd&, const VecXd&);
template const VecXd& rnea(const Model&, Data<double>&, const VecXd&, const VecXd&, const VecXd&);
template const MatXd& crba(const Model&, Data<double>&, const VecXd&);
template void crba_and_nonlinear_effects(const Model&, Data<double>&, const VecXd&, const VecXd&);
template const VecXd& aba(const Model&, Data<double>&, const VecXd&, const VecXd&, const VecXd&);
template void centroidal_momentum_matrix(const Model&, Data<double>&, const VecXd&);
template void centroidal_dynamics(const Model&, Data<double>&, const VecXd&, const VecXd&);

}  // namespace aakd
