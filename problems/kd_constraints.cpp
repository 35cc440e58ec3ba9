#include "problems/kd_constraints.hpp"

#include <algorithm>
#include <type_traits>

#include "models/dynamics.hpp"
#include "problems/jet_jacobian.hpp"
#include "problems/model_branches.hpp"

namespace aakd {

namespace {

constexpr int k3 = 3;

int nv(const KdContext& c) { return c.model->nv; }
int nc3(const KdContext& c) { return 3 * c.n_contacts(); }

/// Declares the lower triangle of the n × n diagonal block at (i0, i0) of a Hessian block.
void declare_lower(SparseBlock& block, int i0, int n) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) block.declare(i0 + i, i0 + j);
}
/// Adds the lower triangle of the symmetric H to the block at (i0, i0).
void add_lower(SparseBlock& block, int i0, const MatXd& H) {
  for (int i = 0; i < H.rows(); ++i)
    for (int j = 0; j <= i; ++j) block.at(i0 + i, i0 + j) += H(i, j);
}
/// Adds the dense M to the block at (row0, col0).
void add_dense(SparseBlock& block, int row0, int col0, const MatXd& M) {
  for (int i = 0; i < M.rows(); ++i)
    for (int j = 0; j < M.cols(); ++j) block.at(row0 + i, col0 + j) += M(i, j);
}

/// Dynamics workspaces, one per scalar type, built once per term: a Data<T> allocates O(nv²) (its mass matrix), which
/// dominated the derivative evaluations when built per call. Evaluations may reuse them from const methods: a term is
/// evaluated by one solve at a time (the Ipopt adapter serialises solves) and never re-entrantly.
class Workspaces {
 public:
  explicit Workspaces(const Model& model) : value_(model), jacobian_(model), hessian_(model) {}
  template <class T>
  Data<T>& get() const {
    if constexpr (std::is_same_v<T, double>) return value_;
    else if constexpr (std::is_same_v<T, ChunkJet>) return jacobian_;
    else return hessian_;
  }

 private:
  mutable Data<double> value_;
  mutable Data<ChunkJet> jacobian_;
  mutable Data<HessianJet> hessian_;
};

/// A branch of the model (model_branches.hpp) with its own workspaces.
struct Branch {
  explicit Branch(ModelBranch b) : branch(std::move(b)), workspaces(branch.model) {}
  ModelBranch branch;
  Workspaces workspaces;
};
std::vector<Branch> make_branches(const Model& model) {
  std::vector<Branch> out;
  for (ModelBranch& b : model_branches(model)) out.emplace_back(std::move(b));
  return out;
}

/// [x restricted to the branch] for each block of nv entries of x (a stack of tangent-layout vectors).
VecXd restrict_blocks(const ModelBranch& br, const VecXd& x, int nv) {
  const int blocks = static_cast<int>(x.size()) / nv, nb = br.model.nv;
  VecXd out(blocks * nb);
  for (int i = 0; i < blocks; ++i) out.segment(i * nb, nb) = br.restrict_tangent(VecXd(x.segment(i * nv, nv)));
  return out;
}
/// H += a branch's Hessian H_b over the same stack of blocks (nv entries each in H, the branch's nv in H_b).
void add_branch_hessian(MatXd& H, const ModelBranch& br, const MatXd& H_b, int nv) {
  const int nb = br.model.nv;
  const auto full = [&](int i) { return (i / nb) * nv + br.full_tangent_index(i % nb); };
  for (int j = 0; j < H_b.cols(); ++j)
    for (int i = 0; i < H_b.rows(); ++i) H(full(i), full(j)) += H_b(i, j);
}
/// ∂²(wᵀτ)/∂v² (dim nv × nv) of the joint torques τ = [M(q) v̇ + h(q, v)]ⱼ at fixed q and v̇: wᵀτ is quadratic in v
/// through the velocity products Q(u) = wᵀ[rnea(q, u, 0) without gravity]ⱼ alone, so by polarisation
/// H_ij = Q(e_i + e_j) − Q(e_i) − Q(e_j) and H_ii = 2 Q(e_i): exact, from nv(nv + 1)/2 plain RNEAs (far cheaper than
/// the second-order passes over two velocity chunks it replaces).
MatXd velocity_hessian(const Model& model, Data<double>& data, const VecXd& q, const VecXd& w) {
  const int n = model.nv;
  const VecXd zero = VecXd::Zero(n);
  const auto Q = [&](const VecXd& u) { return w.dot(rnea_no_gravity(model, data, q, u, zero).tail(model.n_joints)); };
  VecXd diagonal(n);
  for (int i = 0; i < n; ++i) diagonal[i] = Q(VecXd::Unit(n, i));
  MatXd H(n, n);
  for (int j = 0; j < n; ++j) {
    H(j, j) = 2 * diagonal[j];
    for (int i = j + 1; i < n; ++i) {
      H(i, j) = H(j, i) = Q(VecXd(VecXd::Unit(n, i) + VecXd::Unit(n, j))) - diagonal[i] - diagonal[j];
    }
  }
  return H;
}

/// The inputs of a branch's tangent vector that its sums depend on nonlinearly: the base rotation and the joints, not
/// the base position (every sum translates with it or ignores it).
std::vector<int> branch_nonlinear_inputs(const ModelBranch& br) {
  std::vector<int> in{0, 1, 2};
  for (int i = 6; i < br.model.nv; ++i) in.push_back(i);
  return in;
}

// ---------------------------------------------------------------------------------------------------------------
/// m r̈ = Σ f + m g and ḣ = Σ (c_i − r) × f_i at every knot (the linear rows divided by m: units of m/s²).
class CentroidalDynamics final : public KnotConstraint {
 public:
  explicit CentroidalDynamics(const KdContext& ctx)
      : KnotConstraint("centroidal_dynamics", ctx.plan->num_knots, 6), ctx_(ctx), mass_(ctx.model->total_mass()) {
    const int nc = ctx.n_contacts();
    for (int k = 0; k < num_knots(); ++k) {
      knot_rows(ctx.vars.com_acc, k).declare_diagonal(0, 3 * k, 3);
      knot_rows(ctx.vars.hdot, k).declare_diagonal(3, 3 * k, 3);
      knot_rows(ctx.vars.com, k).declare_dense(3, 3 * k, 3, 3);
      auto f = knot_rows(ctx.vars.contact_f, k);
      auto c = knot_rows(ctx.vars.contact_p, k);
      for (int i = 0; i < nc; ++i) {
        f.declare_diagonal(0, 3 * (nc * k + i), 3);
        f.declare_dense(3, 3 * (nc * k + i), 3, 3);
        c.declare_dense(3, 3 * (nc * k + i), 3, 3);
        // The moment rows are bilinear: ∂²/∂f∂c and ∂²/∂f∂r.
        declare_hessian(ctx.vars.contact_f, ctx.vars.contact_p).declare_dense(3 * (nc * k + i), 3 * (nc * k + i), 3, 3);
        declare_hessian(ctx.vars.contact_f, ctx.vars.com).declare_dense(3 * (nc * k + i), 3 * k, 3, 3);
      }
    }
  }

 protected:
  void knot_values(int k, const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    const int nc = ctx_.n_contacts();
    const Vec3d r = x[ctx_.vars.com].segment<3>(3 * k);
    Vec3d force = Vec3d::Zero(), moment = Vec3d::Zero();
    for (int i = 0; i < nc; ++i) {
      const Vec3d f = x[ctx_.vars.contact_f].segment<3>(3 * (nc * k + i));
      const Vec3d c = x[ctx_.vars.contact_p].segment<3>(3 * (nc * k + i));
      force += f;
      moment += (c - r).cross(f);
    }
    g.head<3>() = x[ctx_.vars.com_acc].segment<3>(3 * k) - force / mass_ - ctx_.model->gravity;
    g.tail<3>() = x[ctx_.vars.hdot].segment<3>(3 * k) - moment;
  }
  void knot_jacobian(int k, const VariableValues& x, KnotJacobian& J) const override {
    const int nc = ctx_.n_contacts();
    const Vec3d r = x[ctx_.vars.com].segment<3>(3 * k);
    KnotRows acc = J(ctx_.vars.com_acc), hd = J(ctx_.vars.hdot), com = J(ctx_.vars.com);
    KnotRows f_rows = J(ctx_.vars.contact_f), c_rows = J(ctx_.vars.contact_p);
    for (int a = 0; a < 3; ++a) {
      acc.at(a, 3 * k + a) = 1;
      hd.at(3 + a, 3 * k + a) = 1;
    }
    Mat3d d_com = Mat3d::Zero();
    for (int i = 0; i < nc; ++i) {
      const int col = 3 * (nc * k + i);
      const Vec3d f = x[ctx_.vars.contact_f].segment<3>(col);
      const Vec3d c = x[ctx_.vars.contact_p].segment<3>(col);
      for (int a = 0; a < 3; ++a) f_rows.at(a, col + a) = -1.0 / mass_;
      f_rows.set_block(3, col, Mat3d(-skew<double>(c - r)));
      c_rows.set_block(3, col, skew<double>(f));
      d_com -= skew<double>(f);
    }
    com.set_block(3, 3 * k, d_com);
  }
  void knot_hessian(int k, const VariableValues&, Eigen::Ref<const VecXd> lambda, BlockSet& H) const override {
    // μᵀ(c − r) × f = fᵀ(μ × (c − r)): ∂²/∂f∂c = [μ]×, ∂²/∂f∂r = −[μ]×; the rows carry −(c − r) × f.
    const Mat3d mu_cross = skew<double>(Vec3d(lambda.tail<3>()));
    const int nc = ctx_.n_contacts();
    SparseBlock& fc = H(ctx_.vars.contact_f, ctx_.vars.contact_p);
    SparseBlock& fr = H(ctx_.vars.contact_f, ctx_.vars.com);
    for (int i = 0; i < nc; ++i) {
      add_dense(fc, 3 * (nc * k + i), 3 * (nc * k + i), -mu_cross);
      add_dense(fr, 3 * (nc * k + i), 3 * k, mu_cross);
    }
  }

 private:
  KdContext ctx_;
  double mass_;
};

// ---------------------------------------------------------------------------------------------------------------
/// The angular momentum about the centre of the feet at touchdown, along an axis: L_c = a · (h + m (r − c̄) × ṙ) at
/// the last knot, c̄ the mean of the contact points. The impact's impulses act at the feet, so L_c is what the body
/// keeps about them once they stop: it pivots over its feet with it. A flip that lands on the plan's terminal
/// orientation alone carries its whole flight momentum about the feet (front flip: +8.8 N·m·s) and tips over them.
/// Bilinear in (r − c̄) and ṙ.
class TouchdownPivot final : public ConstraintSet {
 public:
  TouchdownPivot(const KdContext& ctx, const Vec3d& axis_W, double lower_Nms, double upper_Nms)
      : ConstraintSet("touchdown_pivot", 1),
        ctx_(ctx),
        axis_(axis_W),
        lower_(lower_Nms),
        upper_(upper_Nms),
        last_(ctx.plan->num_knots - 1),
        mass_(ctx.model->total_mass()) {
    const int nc = ctx.n_contacts();
    declare_jacobian(ctx.vars.h).declare_dense(0, 3 * last_, 1, 3);
    declare_jacobian(ctx.vars.com).declare_dense(0, 3 * last_, 1, 3);
    declare_jacobian(ctx.vars.com_vel).declare_dense(0, 3 * last_, 1, 3);
    declare_jacobian(ctx.vars.contact_p).declare_dense(0, 3 * nc * last_, 1, 3 * nc);
    declare_hessian(ctx.vars.com_vel, ctx.vars.com).declare_dense(3 * last_, 3 * last_, 3, 3);
    declare_hessian(ctx.vars.contact_p, ctx.vars.com_vel).declare_dense(3 * nc * last_, 3 * last_, 3 * nc, 3);
  }
  int knot_of_row(int) const override { return last_; }
  void bounds(Eigen::Ref<VecXd> lower, Eigen::Ref<VecXd> upper) const override {
    lower[0] = lower_;
    upper[0] = upper_;
  }
  void values(const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    const Vec3d arm = com(x) - feet_centre(x);
    g[0] = axis_.dot(x[ctx_.vars.h].segment<3>(3 * last_) + mass_ * arm.cross(com_vel(x)));
  }
  void jacobian(const VariableValues& x, BlockSet& J) const override {
    // a · (u × v) = u · (v × a) = v · (a × u), u = r − c̄.
    const int nc = ctx_.n_contacts();
    const Vec3d d_arm = mass_ * com_vel(x).cross(axis_);
    J(ctx_.vars.h).set_block(0, 3 * last_, axis_.transpose());
    J(ctx_.vars.com).set_block(0, 3 * last_, d_arm.transpose());
    J(ctx_.vars.com_vel).set_block(0, 3 * last_, Vec3d(mass_ * axis_.cross(com(x) - feet_centre(x))).transpose());
    for (int i = 0; i < nc; ++i) J(ctx_.vars.contact_p).set_block(0, 3 * (nc * last_ + i), -d_arm.transpose() / nc);
  }
  void hessian(const VariableValues&, Eigen::Ref<const VecXd> lambda, BlockSet& H) const override {
    // ∂²/∂v∂u of a · (u × v) = [a]× (rows v, columns u).
    const int nc = ctx_.n_contacts();
    const Mat3d vu = lambda[0] * mass_ * skew<double>(axis_);
    add_dense(H(ctx_.vars.com_vel, ctx_.vars.com), 3 * last_, 3 * last_, vu);
    for (int i = 0; i < nc; ++i) {
      add_dense(H(ctx_.vars.contact_p, ctx_.vars.com_vel), 3 * (nc * last_ + i), 3 * last_,
                Mat3d(vu.transpose() / -nc));
    }
  }

 private:
  Vec3d com(const VariableValues& x) const { return x[ctx_.vars.com].segment<3>(3 * last_); }
  Vec3d com_vel(const VariableValues& x) const { return x[ctx_.vars.com_vel].segment<3>(3 * last_); }
  Vec3d feet_centre(const VariableValues& x) const {
    const int nc = ctx_.n_contacts();
    return x[ctx_.vars.contact_p].segment(3 * nc * last_, 3 * nc).reshaped(3, nc).rowwise().mean();
  }
  KdContext ctx_;
  Vec3d axis_;
  double lower_, upper_;
  int last_;
  double mass_;
};

/// The feet's horizontal speed at touchdown, |c_i,T − c_i,T−1| / dt ≤ v per axis (world x, y), per contact point:
/// a foot that strikes the ground sweeping is stopped by friction in one tick, and the robot trips over it. Linear.
class TouchdownFootSpeed final : public ConstraintSet {
 public:
  TouchdownFootSpeed(const KdContext& ctx, double max_speed_mps)
      : ConstraintSet("touchdown_foot_speed", 2 * ctx.n_contacts()),
        ctx_(ctx),
        max_step_m_(max_speed_mps * ctx.plan->dt),
        last_(ctx.plan->num_knots - 1) {
    provide_zero_hessian();
    SparseBlock& b = declare_jacobian(ctx.vars.contact_p);
    for (int i = 0; i < ctx.n_contacts(); ++i) {
      b.declare_diagonal(2 * i, column(last_, i), 2);
      b.declare_diagonal(2 * i, column(last_ - 1, i), 2);
    }
  }
  int knot_of_row(int) const override { return last_; }
  void bounds(Eigen::Ref<VecXd> lower, Eigen::Ref<VecXd> upper) const override {
    lower.setConstant(-max_step_m_);
    upper.setConstant(max_step_m_);
  }
  void values(const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    const auto c = x[ctx_.vars.contact_p];
    for (int i = 0; i < ctx_.n_contacts(); ++i) {
      g.segment<2>(2 * i) = c.segment<2>(column(last_, i)) - c.segment<2>(column(last_ - 1, i));
    }
  }
  void jacobian(const VariableValues&, BlockSet& J) const override {
    SparseBlock& b = J(ctx_.vars.contact_p);
    for (int i = 0; i < ctx_.n_contacts(); ++i) {
      for (int a = 0; a < 2; ++a) {
        b.at(2 * i + a, column(last_, i) + a) = 1;
        b.at(2 * i + a, column(last_ - 1, i) + a) = -1;
      }
    }
  }

 private:
  int column(int k, int i) const { return 3 * (ctx_.n_contacts() * k + i); }
  KdContext ctx_;
  double max_step_m_;
  int last_;
};

// ---------------------------------------------------------------------------------------------------------------
/// r = CoM(q), c_i = FK_i(q), h = A_CAM(q) v: the centroidal variables agree with the configuration.
class KinematicAgreement final : public KnotConstraint {
 public:
  explicit KinematicAgreement(const KdContext& ctx)
      : KnotConstraint("kinematic_agreement", ctx.plan->num_knots, 3 + 3 * ctx.n_contacts() + 3),
        ctx_(ctx),
        workspaces_(*ctx.model),
        branches_(make_branches(*ctx.model)),
        branch_contacts_(branches_.size()) {
    for (int slot = 0; slot < ctx.n_contacts(); ++slot) {
      const int body = ctx.model->contacts[ctx.plan->contacts[slot]].body;
      for (std::size_t b = 0; b < branches_.size(); ++b) {
        // A contact on the base goes with the first branch (every branch holds the base).
        if (branches_[b].branch.body_of(body) > 0 || (body == 0 && b == 0)) branch_contacts_[b].push_back(slot);
      }
    }
    const int rows = rows_per_knot();
    const int h_row = rows - 3;
    for (int k = 0; k < num_knots(); ++k) {
      knot_rows(ctx.vars.q, k).declare_dense(0, nv(ctx) * k, rows, nv(ctx));
      knot_rows(ctx.vars.v, k).declare_dense(h_row, nv(ctx) * k, 3, nv(ctx));
      knot_rows(ctx.vars.com, k).declare_diagonal(0, 3 * k, 3);
      knot_rows(ctx.vars.contact_p, k).declare_diagonal(3, nc3(ctx) * k, nc3(ctx));
      knot_rows(ctx.vars.h, k).declare_diagonal(h_row, 3 * k, 3);
      declare_lower(declare_hessian(ctx.vars.q, ctx.vars.q), nv(ctx) * k, nv(ctx));
      declare_hessian(ctx.vars.v, ctx.vars.q).declare_dense(nv(ctx) * k, nv(ctx) * k, nv(ctx), nv(ctx));
    }
  }

 protected:
  /// [CoM, contact positions, A_CAM v] at chart coordinates x_q.
  template <class T>
  VecX<T> kinematics(int k, const VecX<T>& x_q, const VecXd& v) const {
    const Model& m = *ctx_.model;
    const VecX<T> q = chart_configuration<T>(m, ctx_.plan->q_ref[k], x_q);
    Data<T>& data = workspaces_.get<T>();
    centroidal_momentum_matrix(m, data, q);
    VecX<T> out(rows_per_knot());
    out.template head<3>() = data.com;
    for (int i = 0; i < ctx_.n_contacts(); ++i) {
      const ContactPoint& c = m.contacts[ctx_.plan->contacts[i]];
      out.template segment<3>(3 + 3 * i) = point_position(data, c.body, Vec3<T>(c.p_B.cast<T>()));
    }
    out.template tail<3>() = data.A_G.template topRows<3>() * v.cast<T>();
    return out;
  }

  void knot_values(int k, const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    const VecXd x_q = x[ctx_.vars.q].segment(nv(ctx_) * k, nv(ctx_));
    const VecXd v = x[ctx_.vars.v].segment(nv(ctx_) * k, nv(ctx_));
    const VecXd kin = kinematics<double>(k, x_q, v);
    g.head<3>() = x[ctx_.vars.com].segment<3>(3 * k) - kin.head<3>();
    g.segment(3, nc3(ctx_)) = x[ctx_.vars.contact_p].segment(nc3(ctx_) * k, nc3(ctx_)) - kin.segment(3, nc3(ctx_));
    g.tail<3>() = x[ctx_.vars.h].segment<3>(3 * k) - kin.tail<3>();
  }

  void knot_jacobian(int k, const VariableValues& x, KnotJacobian& J) const override {
    const Model& m = *ctx_.model;
    const VecXd x_q = x[ctx_.vars.q].segment(nv(ctx_) * k, nv(ctx_));
    const VecXd v = x[ctx_.vars.v].segment(nv(ctx_) * k, nv(ctx_));
    VecXd value;
    MatXd d_q;
    jet_jacobian([&]<class T>(const VecX<T>& xq) { return kinematics<T>(k, xq, v); }, x_q, value, d_q);
    J(ctx_.vars.q).set_block(0, nv(ctx_) * k, MatXd(-d_q));
    // ∂(A_CAM v)/∂v = A_CAM(q).
    Data<double>& data = workspaces_.get<double>();
    centroidal_momentum_matrix(m, data, chart_configuration<double>(m, ctx_.plan->q_ref[k], x_q));
    const int h_row = rows_per_knot() - 3;
    J(ctx_.vars.v).set_block(h_row, nv(ctx_) * k, MatXd(-data.A_G.topRows<3>()));
    KnotRows com = J(ctx_.vars.com), cp = J(ctx_.vars.contact_p), h = J(ctx_.vars.h);
    for (int a = 0; a < 3; ++a) {
      com.at(a, 3 * k + a) = 1;
      h.at(h_row + a, 3 * k + a) = 1;
    }
    for (int a = 0; a < nc3(ctx_); ++a) cp.at(3 + a, nc3(ctx_) * k + a) = 1;
  }

  /// Branch b's share of the kinematics at its chart coordinates x_b (dim b's nv) and velocity v_b: [Σ m_i c_i over
  /// its bodies (3), the positions of its foot contacts (3 each), its angular momentum about the world origin (3),
  /// its linear momentum (3)], world frame. Summed over the branches these give the CoM, the contact points and
  /// h_G = k_O − c × p.
  template <class T>
  VecX<T> branch_kinematics(int k, std::size_t index, const VecX<T>& x_b, const VecXd& v_b) const {
    const ModelBranch& br = branches_[index].branch;
    const std::vector<int>& slots = branch_contacts_[index];
    const Model& m = br.model;
    const VecX<T> q = chart_configuration<T>(m, br.restrict_configuration(ctx_.plan->q_ref[k]), x_b);
    Data<T>& data = branches_[index].workspaces.get<T>();
    forward_kinematics(m, data, q, VecX<T>(v_b.cast<T>()));
    Vec3<T> first_moment = Vec3<T>::Zero(), k_O = Vec3<T>::Zero(), p = Vec3<T>::Zero();
    for (int i = 0; i < m.n_bodies; ++i) {
      const Inertia<T>& I = data.I_body[i];
      const Transform<T>& X = data.X_world[i];
      first_moment += I.mass * X.r + X.E.transpose() * I.h;
      const Vec6<T> h_W = X.apply_transpose(Vec6<T>(I * data.v[i]));
      k_O += ang(h_W);
      p += lin(h_W);
      if (i == 0) continue;
      // The rotor: rotational inertia only (models/model.hpp), placed in the parent (rotor_X_world = X_rotor X_parent).
      const Vec6<T> h_rotor = data.I_rotor[i] * data.v_rotor[i];
      k_O += ang(data.X_world[m.parent[i]].apply_transpose(data.X_rotor[i].apply_transpose(h_rotor)));
    }
    VecX<T> out(9 + 3 * static_cast<int>(slots.size()));
    out.template head<3>() = first_moment;
    int row = 3;
    for (int slot : slots) {
      const ContactPoint& c = ctx_.model->contacts[ctx_.plan->contacts[slot]];
      out.template segment<3>(row) = point_position(data, br.body_of(c.body), Vec3<T>(c.p_B.cast<T>()));
      row += 3;
    }
    out.template segment<3>(row) = k_O;
    out.template segment<3>(row + 3) = p;
    return out;
  }

  void knot_hessian(int k, const VariableValues& x, Eigen::Ref<const VecXd> lambda, BlockSet& H) const override {
    const Model& m = *ctx_.model;
    const int n = nv(ctx_);
    const VecXd x_q = x[ctx_.vars.q].segment(n * k, n);
    const VecXd v = x[ctx_.vars.v].segment(n * k, n);
    // g = (centroidal variables) − kinematics(q, v): Σλ∇²g = Σμ∇²kinematics with μ = −λ; it is linear in v.
    const VecXd mu = -lambda;
    const Vec3d mu_c = mu.head<3>(), mu_h = mu.tail<3>();
    // First order, all bodies at once: A_CAM(q)ᵀ λ_h (its q-Jacobian is the (v, q) block), and the CoM c and the
    // linear momentum p = m ċ with their q-Jacobians U and W (the coupling below).
    const Vec3d lambda_h = lambda.tail<3>();
    VecXd value;
    MatXd d_q;
    jet_jacobian(
        [&]<class T>(const VecX<T>& xq) {
          Data<T>& data = workspaces_.get<T>();
          centroidal_momentum_matrix(m, data, chart_configuration<T>(m, ctx_.plan->q_ref[k], xq));
          VecX<T> out(n + 6);
          out << data.A_G.template topRows<3>().transpose() * lambda_h.cast<T>(), data.com,
              data.A_G.template bottomRows<3>() * v.cast<T>();
          return out;
        },
        x_q, value, d_q);
    // ∂²(−λ_hᵀ A_CAM(q) v)/∂v∂q = −∂(A_CAM(q)ᵀ λ_h)/∂q.
    add_dense(H(ctx_.vars.v, ctx_.vars.q), n * k, n * k, MatXd(-d_q.topRows(n)));
    // Second order, branch by branch (model_branches.hpp): the CoM, the contact points and k_O are sums over bodies;
    // h_G = k_O − c × p couples the branches through c and p, whose second derivatives are branch sums too. The base
    // position enters every row linearly (h_G not at all): no second derivatives.
    const Vec3d c = value.segment<3>(n), p = value.segment<3>(n + 3);
    const Vec3d w_moment = (mu_c - p.cross(mu_h)) / m.total_mass(), w_momentum = -mu_h.cross(c);
    MatXd H_qq = MatXd::Zero(n, n);
    for (std::size_t b = 0; b < branches_.size(); ++b) {
      const ModelBranch& br = branches_[b].branch;
      const std::vector<int>& slots = branch_contacts_[b];
      VecXd w(9 + 3 * static_cast<int>(slots.size()));
      w.head<3>() = w_moment;
      for (std::size_t i = 0; i < slots.size(); ++i) w.segment<3>(3 + 3 * static_cast<int>(i)) = mu.segment<3>(3 + 3 * slots[i]);
      w.tail<6>() << mu_h, w_momentum;
      const VecXd v_b = br.restrict_tangent(v);
      const MatXd H_b = jet_weighted_hessian(
          [&]<class T>(const VecX<T>& x_b) { return branch_kinematics<T>(k, b, x_b, v_b); }, br.restrict_tangent(x_q),
          w, HessianInputs{branch_nonlinear_inputs(br), {}});
      add_branch_hessian(H_qq, br, H_b, n);
    }
    // The cross-branch part of −μ_hᵀ(c × p): −μ_hᵀ(∂_i c × ∂_j p + ∂_j c × ∂_i p) = Uᵢᵀ[μ_h]× Wⱼ + Uⱼᵀ[μ_h]× Wᵢ over
    // the inputs above (the base position's share cancels against k_O's, which the branch passes leave out).
    MatXd U = d_q.middleRows(n, 3), W = d_q.middleRows(n + 3, 3);
    U.middleCols<3>(3).setZero();
    W.middleCols<3>(3).setZero();
    const MatXd cross = U.transpose() * skew<double>(mu_h) * W;
    H_qq += cross + cross.transpose();
    add_lower(H(ctx_.vars.q, ctx_.vars.q), n * k, H_qq);
  }

 private:
  KdContext ctx_;
  Workspaces workspaces_;
  mutable std::vector<Branch> branches_;
  std::vector<std::vector<int>> branch_contacts_;  // per branch: the foot contact slots on it
};

// ---------------------------------------------------------------------------------------------------------------
/// Backward Euler from knot k−1 to knot k (k = 1 … K−1): r, ṙ, h linear; the base by R_k = R_{k−1} exp(dt ω_k) and
/// p_k = p_{k−1} + dt R_k v_B,k; joints q_k = q_{k−1} + dt q̇_k.
class Integration final : public KnotConstraint {
 public:
  explicit Integration(const KdContext& ctx)
      : KnotConstraint("integration", ctx.plan->num_knots - 1, 15 + ctx.model->n_joints), ctx_(ctx) {
    const int n = ctx.model->n_joints;
    for (int j = 0; j < num_knots(); ++j) {
      const int k = j + 1;
      auto com = knot_rows(ctx.vars.com, j);
      com.declare_diagonal(0, 3 * k, 3);
      com.declare_diagonal(0, 3 * (k - 1), 3);
      auto vel = knot_rows(ctx.vars.com_vel, j);
      vel.declare_diagonal(0, 3 * k, 3);
      vel.declare_diagonal(3, 3 * k, 3);
      vel.declare_diagonal(3, 3 * (k - 1), 3);
      knot_rows(ctx.vars.com_acc, j).declare_diagonal(3, 3 * k, 3);
      auto h = knot_rows(ctx.vars.h, j);
      h.declare_diagonal(6, 3 * k, 3);
      h.declare_diagonal(6, 3 * (k - 1), 3);
      knot_rows(ctx.vars.hdot, j).declare_diagonal(6, 3 * k, 3);
      auto q = knot_rows(ctx.vars.q, j);
      q.declare_dense(9, nv(ctx) * (k - 1), 6, 3);  // δθ_{k−1}
      q.declare_dense(9, nv(ctx) * k, 6, 3);        // δθ_k
      q.declare_diagonal(12, nv(ctx) * k + 3, 3);
      q.declare_diagonal(12, nv(ctx) * (k - 1) + 3, 3);
      q.declare_diagonal(15, nv(ctx) * k + 6, n);
      q.declare_diagonal(15, nv(ctx) * (k - 1) + 6, n);
      auto v = knot_rows(ctx.vars.v, j);
      v.declare_diagonal(9, nv(ctx) * k, 3);
      v.declare_dense(12, nv(ctx) * k + 3, 3, 3);
      v.declare_diagonal(15, nv(ctx) * k + 6, n);
      // The base rows are nonlinear in [δθ_{k−1}, δθ_k] and bilinear in (δθ_k, v_B,k).
      SparseBlock& qq = declare_hessian(ctx.vars.q, ctx.vars.q);
      declare_lower(qq, nv(ctx) * (k - 1), 3);
      declare_lower(qq, nv(ctx) * k, 3);
      qq.declare_dense(nv(ctx) * k, nv(ctx) * (k - 1), 3, 3);
      SparseBlock& vq = declare_hessian(ctx.vars.v, ctx.vars.q);
      vq.declare_dense(nv(ctx) * k + 3, nv(ctx) * (k - 1), 3, 3);
      vq.declare_dense(nv(ctx) * k + 3, nv(ctx) * k, 3, 3);
    }
  }

 protected:
  /// [log(R_{k−1}ᵀ R_k); R_k v_B,k] of local inputs [δθ_{k−1}, δθ_k, v_B,k].
  template <class T>
  VecX<T> base_motion(int k, const VecX<T>& local) const {
    const Mat3<T> R0 = chart_rotation<T>(ctx_.plan->q_ref[k - 1], Vec3<T>(local.template head<3>()));
    const Mat3<T> R1 = chart_rotation<T>(ctx_.plan->q_ref[k], Vec3<T>(local.template segment<3>(3)));
    VecX<T> out(6);
    out.template head<3>() = so3_log<T>(Mat3<T>(R0.transpose() * R1));
    out.template tail<3>() = R1 * Vec3<T>(local.template tail<3>());
    return out;
  }
  VecXd local_inputs(int k, const VariableValues& x) const {
    VecXd local(9);
    local.head<3>() = x[ctx_.vars.q].segment<3>(nv(ctx_) * (k - 1));
    local.segment<3>(3) = x[ctx_.vars.q].segment<3>(nv(ctx_) * k);
    local.tail<3>() = x[ctx_.vars.v].segment<3>(nv(ctx_) * k + 3);
    return local;
  }

  void knot_values(int j, const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    const int k = j + 1, n = ctx_.model->n_joints;
    const double dt = ctx_.plan->dt;
    auto seg3 = [&](VariableId id, int knot) { return Vec3d(x[id].segment<3>(3 * knot)); };
    g.segment<3>(0) = seg3(ctx_.vars.com, k) - seg3(ctx_.vars.com, k - 1) - dt * seg3(ctx_.vars.com_vel, k);
    g.segment<3>(3) = seg3(ctx_.vars.com_vel, k) - seg3(ctx_.vars.com_vel, k - 1) - dt * seg3(ctx_.vars.com_acc, k);
    g.segment<3>(6) = seg3(ctx_.vars.h, k) - seg3(ctx_.vars.h, k - 1) - dt * seg3(ctx_.vars.hdot, k);
    const VecXd base = base_motion<double>(k, local_inputs(k, x));
    const auto qk = x[ctx_.vars.q].segment(nv(ctx_) * k, nv(ctx_));
    const auto qk1 = x[ctx_.vars.q].segment(nv(ctx_) * (k - 1), nv(ctx_));
    const auto vk = x[ctx_.vars.v].segment(nv(ctx_) * k, nv(ctx_));
    g.segment<3>(9) = base.head<3>() - dt * vk.head<3>();
    g.segment<3>(12) = qk.segment<3>(3) - qk1.segment<3>(3) - dt * base.tail<3>();
    g.segment(15, n) = qk.tail(n) - qk1.tail(n) - dt * vk.tail(n);
  }

  void knot_jacobian(int j, const VariableValues& x, KnotJacobian& J) const override {
    const int k = j + 1, n = ctx_.model->n_joints;
    const double dt = ctx_.plan->dt;
    KnotRows com = J(ctx_.vars.com), vel = J(ctx_.vars.com_vel), acc = J(ctx_.vars.com_acc);
    KnotRows h = J(ctx_.vars.h), hd = J(ctx_.vars.hdot), q = J(ctx_.vars.q), v = J(ctx_.vars.v);
    for (int a = 0; a < 3; ++a) {
      com.at(a, 3 * k + a) = 1;
      com.at(a, 3 * (k - 1) + a) = -1;
      vel.at(a, 3 * k + a) = -dt;
      vel.at(3 + a, 3 * k + a) = 1;
      vel.at(3 + a, 3 * (k - 1) + a) = -1;
      acc.at(3 + a, 3 * k + a) = -dt;
      h.at(6 + a, 3 * k + a) = 1;
      h.at(6 + a, 3 * (k - 1) + a) = -1;
      hd.at(6 + a, 3 * k + a) = -dt;
      v.at(9 + a, nv(ctx_) * k + a) = -dt;
      q.at(12 + a, nv(ctx_) * k + 3 + a) = 1;
      q.at(12 + a, nv(ctx_) * (k - 1) + 3 + a) = -1;
    }
    VecXd value;
    MatXd d;
    jet_jacobian([&]<class T>(const VecX<T>& local) { return base_motion<T>(k, local); }, local_inputs(k, x), value,
                 d);
    q.set_block(9, nv(ctx_) * (k - 1), MatXd(d.topLeftCorner(3, 3)));
    q.set_block(9, nv(ctx_) * k, MatXd(d.block(0, 3, 3, 3)));
    q.set_block(12, nv(ctx_) * (k - 1), MatXd(-dt * d.block(3, 0, 3, 3)));
    q.set_block(12, nv(ctx_) * k, MatXd(-dt * d.block(3, 3, 3, 3)));
    v.set_block(12, nv(ctx_) * k + 3, MatXd(-dt * d.block(3, 6, 3, 3)));
    for (int a = 0; a < n; ++a) {
      q.at(15 + a, nv(ctx_) * k + 6 + a) = 1;
      q.at(15 + a, nv(ctx_) * (k - 1) + 6 + a) = -1;
      v.at(15 + a, nv(ctx_) * k + 6 + a) = -dt;
    }
  }

  void knot_hessian(int j, const VariableValues& x, Eigen::Ref<const VecXd> lambda, BlockSet& H) const override {
    const int k = j + 1, n = nv(ctx_);
    // Rows 9–11 carry log(R_{k−1}ᵀ R_k), rows 12–14 carry −dt R_k v_B,k.
    VecXd w(6);
    w << lambda.segment<3>(9), -ctx_.plan->dt * lambda.segment<3>(12);
    const HessianInputs inputs{{0, 1, 2, 3, 4, 5}, {6, 7, 8}};
    const MatXd H_local = jet_weighted_hessian([&]<class T>(const VecX<T>& local) { return base_motion<T>(k, local); },
                                               local_inputs(k, x), w, inputs);
    // Local inputs [δθ_{k−1}, δθ_k, v_B,k]; the v_B block is zero (the rows are linear in v).
    SparseBlock& qq = H(ctx_.vars.q, ctx_.vars.q);
    add_lower(qq, n * (k - 1), MatXd(H_local.topLeftCorner(3, 3)));
    add_lower(qq, n * k, MatXd(H_local.block(3, 3, 3, 3)));
    add_dense(qq, n * k, n * (k - 1), MatXd(H_local.block(3, 0, 3, 3)));
    SparseBlock& vq = H(ctx_.vars.v, ctx_.vars.q);
    add_dense(vq, n * k + 3, n * (k - 1), MatXd(H_local.block(6, 0, 3, 3)));
    add_dense(vq, n * k + 3, n * k, MatXd(H_local.block(6, 3, 3, 3)));
  }

 private:
  KdContext ctx_;
};

// ---------------------------------------------------------------------------------------------------------------
/// Rows attached to (knot, contact) pairs of the schedule; shared bookkeeping of the two contact constraints.
class ContactPairConstraint : public ConstraintSet {
 public:
  ContactPairConstraint(std::string name, std::vector<std::pair<int, int>> pairs, int rows_per_pair)
      : ConstraintSet(std::move(name), static_cast<int>(pairs.size()) * rows_per_pair),
        pairs_(std::move(pairs)),
        rows_per_pair_(rows_per_pair) {
    provide_zero_hessian();
  }
  int knot_of_row(int row) const override { return pairs_[static_cast<std::size_t>(row / rows_per_pair_)].first; }

 protected:
  std::vector<std::pair<int, int>> pairs_;  // (knot, contact slot)
  int rows_per_pair_;
};

/// Stance contacts do not slide: c_i,k = c_i,k−1 while contact i is in stance at both knots.
class StationaryContacts final : public ContactPairConstraint {
 public:
  StationaryContacts(const KdContext& ctx, std::vector<std::pair<int, int>> pairs)
      : ContactPairConstraint("stationary_contacts", std::move(pairs), 3), ctx_(ctx) {
    SparseBlock& b = declare_jacobian(ctx.vars.contact_p);
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto [k, i] = pairs_[p];
      b.declare_diagonal(3 * static_cast<int>(p), nc3(ctx) * k + 3 * i, 3);
      b.declare_diagonal(3 * static_cast<int>(p), nc3(ctx) * (k - 1) + 3 * i, 3);
    }
  }
  void bounds(Eigen::Ref<VecXd> lower, Eigen::Ref<VecXd> upper) const override {
    lower.setZero();
    upper.setZero();
  }
  void values(const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto [k, i] = pairs_[p];
      g.segment<3>(3 * static_cast<long>(p)) = x[ctx_.vars.contact_p].segment<3>(nc3(ctx_) * k + 3 * i) -
                                              x[ctx_.vars.contact_p].segment<3>(nc3(ctx_) * (k - 1) + 3 * i);
    }
  }
  void jacobian(const VariableValues&, BlockSet& J) const override {
    SparseBlock& b = J(ctx_.vars.contact_p);
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto [k, i] = pairs_[p];
      for (int a = 0; a < 3; ++a) {
        b.at(3 * static_cast<int>(p) + a, nc3(ctx_) * k + 3 * i + a) = 1;
        b.at(3 * static_cast<int>(p) + a, nc3(ctx_) * (k - 1) + 3 * i + a) = -1;
      }
    }
  }

 private:
  KdContext ctx_;
};

/// Linearised friction cone: |f_x| ≤ μ f_z and |f_y| ≤ μ f_z (world axes: stance surfaces are horizontal).
class FrictionPyramid final : public ContactPairConstraint {
 public:
  FrictionPyramid(const KdContext& ctx, std::vector<std::pair<int, int>> pairs, double mu)
      : ContactPairConstraint("friction_pyramid", std::move(pairs), 4), ctx_(ctx), mu_(mu) {
    SparseBlock& b = declare_jacobian(ctx.vars.contact_f);
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto [k, i] = pairs_[p];
      b.declare_dense(4 * static_cast<int>(p), nc3(ctx) * k + 3 * i, 4, 3);
    }
  }
  void bounds(Eigen::Ref<VecXd> lower, Eigen::Ref<VecXd> upper) const override {
    lower.setConstant(-kUnbounded);
    upper.setZero();
  }
  void values(const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto [k, i] = pairs_[p];
      const Vec3d f = x[ctx_.vars.contact_f].segment<3>(nc3(ctx_) * k + 3 * i);
      g.segment<4>(4 * static_cast<long>(p)) << f.x() - mu_ * f.z(), -f.x() - mu_ * f.z(), f.y() - mu_ * f.z(),
          -f.y() - mu_ * f.z();
    }
  }
  void jacobian(const VariableValues&, BlockSet& J) const override {
    SparseBlock& b = J(ctx_.vars.contact_f);
    Eigen::Matrix<double, 4, 3> rows;
    rows << 1, 0, -mu_, -1, 0, -mu_, 0, 1, -mu_, 0, -1, -mu_;
    for (std::size_t p = 0; p < pairs_.size(); ++p) {
      const auto [k, i] = pairs_[p];
      b.set_block(4 * static_cast<int>(p), nc3(ctx_) * k + 3 * i, rows);
    }
  }

 private:
  KdContext ctx_;
  double mu_;
};

/// Each foot's centre of pressure stays off its edges: every point of a foot in stance carries at least a share α of
/// the foot's normal load, f_z,i − α Σ_foot f_z ≥ 0 (α < 1 / points). A plan with a foot's whole load on its heel
/// (or toe) balances the foot on a line, and the robot's foot rolls off it at the first error: the simulated front
/// flip rocked from heel to toe and lifted its toes 5 mm through the push-off (docs/motion-spec.md). Linear.
class FootPressureMargin final : public ConstraintSet {
 public:
  struct Row {
    int knot;
    int point;               ///< the contact slot that carries the share
    std::vector<int> foot;   ///< the foot's contact slots (point among them)
  };
  FootPressureMargin(const KdContext& ctx, std::vector<Row> rows, double share)
      : ConstraintSet("foot_pressure_margin", static_cast<int>(rows.size())),
        ctx_(ctx),
        rows_(std::move(rows)),
        share_(share) {
    provide_zero_hessian();
    SparseBlock& b = declare_jacobian(ctx.vars.contact_f);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      for (int i : rows_[r].foot) b.declare(static_cast<int>(r), z_index(rows_[r].knot, i));
    }
  }
  int knot_of_row(int row) const override { return rows_[static_cast<std::size_t>(row)].knot; }
  void bounds(Eigen::Ref<VecXd> lower, Eigen::Ref<VecXd> upper) const override {
    lower.setZero();
    upper.setConstant(kUnbounded);
  }
  void values(const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    const auto f = x[ctx_.vars.contact_f];
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      double load = 0;
      for (int i : row.foot) load += f[z_index(row.knot, i)];
      g[static_cast<long>(r)] = f[z_index(row.knot, row.point)] - share_ * load;
    }
  }
  void jacobian(const VariableValues&, BlockSet& J) const override {
    SparseBlock& b = J(ctx_.vars.contact_f);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      for (int i : row.foot) b.at(static_cast<int>(r), z_index(row.knot, i)) = (i == row.point ? 1.0 : 0.0) - share_;
    }
  }

 private:
  int z_index(int k, int slot) const { return nc3(ctx_) * k + 3 * slot + 2; }
  KdContext ctx_;
  std::vector<Row> rows_;
  double share_;
};

// ---------------------------------------------------------------------------------------------------------------
/// Adds one leg's linearised torques −J_lᵀ f (full joint indices) into tau, with `data` holding the placements of
/// the linearisation point (the linearised joints at their expansion point, the others as they are) of a model
/// whose body body_index(b) is full-model body b; angle(j) is full-model joint j's angle as optimised.
template <class T, class BodyIndex, class JointAngle>
void add_leg_torques(const KdContext& ctx, const LegChain& leg, int k, const Data<T>& data, BodyIndex body_index,
                     JointAngle angle, const VecX<T>& forces, VecX<T>& tau) {
  const Model& m = *ctx.model;
  const VecXd& q_lin = ctx.linearisation->q[k];  // the expansion point of the linearised joints
  const std::size_t nl = leg.joints.size();
  std::vector<Vec3<T>> axis(nl), origin(nl);
  for (std::size_t l = 0; l < nl; ++l) {
    const int b = Model::body_of_joint(leg.joints[l]);
    axis[l] = data.X_world[body_index(b)].E.transpose() * m.axis[b].template cast<T>();
    origin[l] = data.X_world[body_index(b)].r;
  }
  for (int slot : leg.contact_slots) {
    const ContactPoint& c = m.contacts[ctx.plan->contacts[slot]];
    const Vec3<T> p = point_position(data, body_index(c.body), Vec3<T>(c.p_B.cast<T>()));
    const Vec3<T> f = forces.template segment<3>(3 * slot);
    for (std::size_t l = 0; l < nl; ++l) {
      Vec3<T> J = axis[l].cross(Vec3<T>(p - origin[l]));
      const Vec3<T> J0 = J;
      // First-order terms in the linearised joints: ∂J_l/∂q_m = a_l × (a_m × (p − o_m)) when l is at or above m,
      // a_m × J_l below it (the subchain after m rotates rigidly about a_m).
      for (std::size_t mm = 0; mm < nl; ++mm) {
        if (!leg.linearised[mm]) continue;
        const int jm = leg.joints[mm];
        const T delta = angle(jm) - T(q_lin[Model::q_index(jm)]);
        const Vec3<T> dJ = l <= mm ? Vec3<T>(axis[l].cross(Vec3<T>(axis[mm].cross(Vec3<T>(p - origin[mm])))))
                                   : Vec3<T>(axis[mm].cross(J0));
        J += dJ * delta;
      }
      tau[leg.joints[l]] -= J.dot(f);
    }
  }
}

/// Chart coordinates x (dim model.nv) with the leg's linearised joints at their expansion point; `local(j)` is the
/// index in x of full-model joint j.
template <class T, class LocalIndex>
VecX<T> at_expansion_point(const KdContext& ctx, const LegChain& leg, int k, VecX<T> x, LocalIndex local) {
  const VecXd& q_lin = ctx.linearisation->q[k];
  for (std::size_t l = 0; l < leg.joints.size(); ++l) {
    if (leg.linearised[l]) x[6 + local(leg.joints[l])] = T(q_lin[Model::q_index(leg.joints[l])]);
  }
  return x;
}


/// AAKD: the torque variables equal the approximate torque model, τ(x)_j / s_j − τ̃_p = 0 for each (knot, joint)
/// pair p with τ̃ in units of the joint's torque scale s_j, with τ the approximate joint torque
///   τ ≈ −Sⱼ Σ J_c,iᵀ f_i                                   (the paper: legs, stance knots; leg_torques)
///     + [M(q̄) v̇ + h(q̄, v̄)]ⱼ                              (with inertia: every joint, every knot)
/// where v̇ at knot k is (v_k − v_{k−1})/dt as the plan records it (knot 0 takes knot 1's), and M, h are evaluated at
/// the knot's linearisation point (q̄, v̄) (ctx.linearisation: the reference, or the last solution when refining),
/// as the contact Jacobians are linearised about it: rows stay linear in v. Flight knots (k > 0, no contact force)
/// with inertia take the exact inverse dynamics instead, τ = [M(q_k) v̇_k + h(q_k, v_k)]ⱼ (flight_torques): there the
/// torques are nothing but these terms, a linearisation at the last solution is all model error (it made the front
/// flip's refinement oscillate), and the exact rows need no contact Jacobian. One dense row per joint and knot:
/// the envelope (ActuatorLimits) then bounds τ̃ with two-nonzero rows instead of repeating this row's dense
/// dependence on q, f, v_k and v_{k−1} once per envelope line (5× fewer Jacobian nonzeros, a smaller KKT system).
class TorqueModel final : public ConstraintSet {
 public:
  /// The torques of knot `knot`'s force and acceleration at the configuration (and velocity) of knot
  /// `configuration`: the knot itself, or the knot before it for an interval-start row (TorquePair).
  struct Evaluation {
    int knot;
    int configuration;
    bool operator==(const Evaluation&) const = default;
  };
  struct Row {
    Evaluation at;
    int joint;
    double weight;  ///< 1 / s_j (1/N·m)
  };
  TorqueModel(const KdContext& ctx, const std::vector<LegChain>& legs, std::vector<Row> rows,
              std::vector<Evaluation> evaluations, std::vector<ReferenceInertia> inertia)
      : ConstraintSet("torque_model", static_cast<int>(rows.size())),
        ctx_(ctx),
        legs_(legs),
        rows_(std::move(rows)),
        evaluations_(std::move(evaluations)),
        inertia_(std::move(inertia)),
        workspaces_(*ctx.model),
        branches_(make_branches(*ctx.model)) {
    SparseBlock& q = declare_jacobian(ctx.vars.q);
    SparseBlock& f = declare_jacobian(ctx.vars.contact_f);
    SparseBlock& v = declare_jacobian(ctx.vars.v);
    declare_jacobian(ctx.vars.tau).declare_diagonal(0, 0, num_rows());
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const auto [k, c] = rows_[r].at;
      const int rr = static_cast<int>(r);
      if (in_stance(k)) {
        q.declare_dense(rr, nv(ctx) * c, 1, nv(ctx));
        f.declare_dense(rr, nc3(ctx) * k, 1, nc3(ctx));
      } else if (exact_at(k)) {
        q.declare_dense(rr, nv(ctx) * k, 1, nv(ctx));
      }
      if (with_inertia()) {
        const auto [now, before] = acceleration_knots(k);
        v.declare_dense(rr, nv(ctx) * now, 1, nv(ctx));
        v.declare_dense(rr, nv(ctx) * before, 1, nv(ctx));
      }
    }
    declare_hessians();
  }
  int knot_of_row(int row) const override { return rows_[static_cast<std::size_t>(row)].at.knot; }

  /// The leg torques are nonlinear in q and bilinear in (q, f) at stance knots; the rest of a row is linear.
  void declare_hessians() {
    provide_zero_hessian();
    for (const LegChain& leg : legs_) {
      int branch = -1;
      for (std::size_t b = 0; b < branches_.size(); ++b) {
        if (branches_[b].branch.body_of(Model::body_of_joint(leg.joints.front())) > 0) branch = static_cast<int>(b);
      }
      AAKD_DEMAND(branch >= 0, "a leg whose joints are not on a branch of the base");
      leg_branch_.push_back(branch);
    }
    const int n_v = nv(ctx_);
    for (const auto& [k, c] : evaluations_) {
      if (in_stance(k)) {
        declare_lower(declare_hessian(ctx_.vars.q, ctx_.vars.q), n_v * c, n_v);
        declare_hessian(ctx_.vars.contact_f, ctx_.vars.q).declare_dense(nc3(ctx_) * k, n_v * c, nc3(ctx_), n_v);
      } else if (exact_at(k)) {
        declare_lower(declare_hessian(ctx_.vars.q, ctx_.vars.q), n_v * k, n_v);
        declare_lower(declare_hessian(ctx_.vars.v, ctx_.vars.v), n_v * k, n_v);
        declare_hessian(ctx_.vars.v, ctx_.vars.q).declare_dense(n_v * k, n_v * k, n_v, n_v);
        declare_hessian(ctx_.vars.v, ctx_.vars.q).declare_dense(n_v * (k - 1), n_v * k, n_v, n_v);
      }
    }
  }

  void hessian(const VariableValues& x, Eigen::Ref<const VecXd> lambda, BlockSet& H) const override {
    const int n_q = nv(ctx_), n_f = nc3(ctx_);
    std::size_t r = 0;
    for (const Evaluation& e : evaluations_) {
      const auto [k, c] = e;
      // Σ_r λ_r τ_j(r) / s_j(r): the rows of one evaluation as one weighted sum of its joint torques.
      VecXd w = VecXd::Zero(ctx_.model->n_joints);
      for (; r < rows_.size() && rows_[r].at == e; ++r) {
        w[rows_[r].joint] += lambda[static_cast<long>(r)] * rows_[r].weight;
      }
      if (exact_at(k)) {
        // wᵀτ = wᵀS[M(q) v̇ + h(q, v_k)] with v̇ = (v_k − v_{k−1})/dt. Second order over [x_q, v_k] with v̇ held
        // (with v_{k−1} as an input it took half as many passes again); v̇'s only cross term is with q,
        // ∂(M(q) Sᵀw)/∂q / dt (M symmetric), one first-order Jacobian. The (v_k, v_{k−1}) and (v_{k−1}, v_{k−1})
        // blocks are zero. The second-order part branch by branch (model_branches.hpp): wᵀτ = Σ_b w_bᵀ τ_b, where
        // branch b's joint torques depend on the base's motion and its own joints only (10 passes over 4–6 bodies
        // instead of 21 over all 17).
        const VecXd z = flight_inputs(x, k);
        const VecXd vdot = (z.segment(n_q, n_q) - z.tail(n_q)) / ctx_.plan->dt;
        MatXd H_qv = MatXd::Zero(2 * n_q, 2 * n_q);
        for (Branch& b : branches_) {
          const ModelBranch& br = b.branch;
          const int nb = br.model.nv;
          const VecXd q_ref = br.restrict_configuration(ctx_.plan->q_ref[k]);
          const VecXd vdot_b = br.restrict_tangent(vdot);
          VecXd w_b(br.model.n_joints);
          for (int l = 0; l < br.model.n_joints; ++l) w_b[l] = w[br.joints[static_cast<std::size_t>(l)]];
          // The autodiff passes cover the (q, q) and (q, v) blocks: v is listed as "linear" so that pairs of two
          // velocity chunks are skipped, and the (v, v) block is then written whole from the polarisation below.
          const VecXd y = restrict_blocks(br, VecXd(z.head(2 * n_q)), n_q);
          HessianInputs inputs{branch_nonlinear_inputs(br), {}};
          for (int i = nb; i < 2 * nb; ++i) inputs.linear.push_back(i);
          MatXd H_b = jet_weighted_hessian(
              [&]<class T>(const VecX<T>& y_b) {
                const VecX<T> q = chart_configuration<T>(br.model, q_ref, VecX<T>(y_b.head(nb)));
                return VecX<T>(rnea(br.model, b.workspaces.get<T>(), q, VecX<T>(y_b.tail(nb)), VecX<T>(vdot_b.cast<T>()))
                                   .tail(br.model.n_joints));
              },
              y, w_b, inputs);
          H_b.bottomRightCorner(nb, nb) =
              velocity_hessian(br.model, b.workspaces.get<double>(),
                               chart_configuration<double>(br.model, q_ref, VecXd(y.head(nb))), w_b);
          add_branch_hessian(H_qv, br, H_b, n_q);
        }
        VecXd u = VecXd::Zero(n_q);
        u.tail(ctx_.model->n_joints) = w;
        VecXd Mu;
        MatXd d_Mu;
        jet_jacobian(
            [&]<class T>(const VecX<T>& xq) {
              const VecX<T> q = chart_configuration<T>(*ctx_.model, ctx_.plan->q_ref[k], xq);
              return VecX<T>(rnea_no_gravity(*ctx_.model, workspaces_.get<T>(), q, VecX<T>(VecX<T>::Zero(n_q)),
                                             VecX<T>(u.cast<T>())));
            },
            VecXd(z.head(n_q)), Mu, d_Mu);
        d_Mu /= ctx_.plan->dt;
        add_lower(H(ctx_.vars.q, ctx_.vars.q), n_q * k, MatXd(H_qv.topLeftCorner(n_q, n_q)));
        add_lower(H(ctx_.vars.v, ctx_.vars.v), n_q * k, MatXd(H_qv.bottomRightCorner(n_q, n_q)));
        add_dense(H(ctx_.vars.v, ctx_.vars.q), n_q * k, n_q * k, MatXd(H_qv.bottomLeftCorner(n_q, n_q) + d_Mu));
        add_dense(H(ctx_.vars.v, ctx_.vars.q), n_q * (k - 1), n_q * k, MatXd(-d_Mu));
        continue;
      }
      if (!in_stance(k)) continue;
      // Leg by leg: a leg's torques depend on the base rotation, its own joints and its own contacts' forces, so
      // each leg is one pair of passes over its branch's model (model_branches.hpp).
      const VecXd x_q = x[ctx_.vars.q].segment(n_q * c, n_q);
      const VecXd forces = x[ctx_.vars.contact_f].segment(n_f * k, n_f);
      MatXd H_in = MatXd::Zero(n_q + n_f, n_q + n_f);  // over [x_q, f]
      for (std::size_t l = 0; l < legs_.size(); ++l) {
        const LegChain& leg = legs_[l];
        Branch& b = branches_[static_cast<std::size_t>(leg_branch_[l])];
        const ModelBranch& br = b.branch;
        const int nb = br.model.nv, n_slots = static_cast<int>(leg.contact_slots.size());
        const auto local = [&](int j) { return br.body_of(Model::body_of_joint(j)) - 1; };
        const VecXd q_ref = br.restrict_configuration(ctx_.plan->q_ref[c]);
        VecXd in(nb + 3 * n_slots);
        in.head(nb) = br.restrict_tangent(x_q);
        HessianInputs inputs{{0, 1, 2}, {}};
        for (int j : leg.joints) inputs.nonlinear.push_back(6 + local(j));
        for (int s = 0; s < n_slots; ++s) {
          in.segment<3>(nb + 3 * s) = forces.segment<3>(3 * leg.contact_slots[static_cast<std::size_t>(s)]);
          for (int a = 0; a < 3; ++a) inputs.linear.push_back(nb + 3 * s + a);
        }
        const MatXd H_leg = jet_weighted_hessian(
            [&]<class T>(const VecX<T>& z) {
              const VecX<T> x_b = z.head(nb);
              Data<T>& data = b.workspaces.get<T>();
              forward_kinematics(br.model, data,
                                 chart_configuration<T>(br.model, q_ref, at_expansion_point<T>(ctx_, leg, c, x_b, local)));
              VecX<T> f = VecX<T>::Zero(n_f);
              for (int s = 0; s < n_slots; ++s) {
                f.template segment<3>(3 * leg.contact_slots[static_cast<std::size_t>(s)]) = z.template segment<3>(nb + 3 * s);
              }
              VecX<T> tau = VecX<T>::Zero(ctx_.model->n_joints);
              add_leg_torques<T>(ctx_, leg, c, data, [&](int body) { return br.body_of(body); },
                                 [&](int j) { return x_b[6 + local(j)]; }, f, tau);
              return tau;
            },
            in, w, inputs);
        const auto full = [&](int i) {
          if (i < nb) return br.full_tangent_index(i);
          const int s = (i - nb) / 3;
          return n_q + 3 * leg.contact_slots[static_cast<std::size_t>(s)] + (i - nb) % 3;
        };
        for (int j = 0; j < H_leg.cols(); ++j)
          for (int i = 0; i < H_leg.rows(); ++i) H_in(full(i), full(j)) += H_leg(i, j);
      }
      add_lower(H(ctx_.vars.q, ctx_.vars.q), n_q * c, MatXd(H_in.topLeftCorner(n_q, n_q)));
      add_dense(H(ctx_.vars.contact_f, ctx_.vars.q), n_f * k, n_q * c, MatXd(H_in.bottomLeftCorner(n_f, n_q)));
    }
  }

  void bounds(Eigen::Ref<VecXd> lower, Eigen::Ref<VecXd> upper) const override {
    lower.setZero();
    upper.setZero();
  }
  void values(const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    std::size_t r = 0;
    for (const Evaluation& e : evaluations_) {
      const VecXd tau = torques(x, e);
      for (; r < rows_.size() && rows_[r].at == e; ++r) {
        const Row& row = rows_[r];
        g[static_cast<long>(r)] = row.weight * tau[row.joint] - x[ctx_.vars.tau][static_cast<long>(r)];
      }
    }
  }
  void jacobian(const VariableValues& x, BlockSet& J) const override {
    SparseBlock& t = J(ctx_.vars.tau);
    for (int r = 0; r < num_rows(); ++r) t.at(r, r) = -1;
    SparseBlock& q = J(ctx_.vars.q);
    SparseBlock& f = J(ctx_.vars.contact_f);
    SparseBlock& v = J(ctx_.vars.v);
    const int n_q = nv(ctx_), n_f = nc3(ctx_);
    const double dt = ctx_.plan->dt;
    std::size_t r = 0;
    for (const Evaluation& e : evaluations_) {
      const auto [k, c] = e;
      MatXd d_q, d_f;
      if (exact_at(k)) {
        const MatXd d_z = flight_jacobian(k, flight_inputs(x, k));
        for (; r < rows_.size() && rows_[r].at == e; ++r) {
          const Row& row = rows_[r];
          const int rr = static_cast<int>(r);
          const double a = row.weight;
          const Eigen::RowVectorXd d_now = a * d_z.row(row.joint).segment(n_q, n_q);
          q.set_block(rr, n_q * k, MatXd(a * d_z.row(row.joint).head(n_q)));
          v.set_block(rr, n_q * k, MatXd(d_now));
          v.set_block(rr, n_q * (k - 1), MatXd(a * d_z.row(row.joint).tail(n_q)));
        }
        continue;
      }
      if (in_stance(k)) {
        const VecXd x_q = x[ctx_.vars.q].segment(n_q * c, n_q);
        const VecXd forces = x[ctx_.vars.contact_f].segment(n_f * k, n_f);
        VecXd tau;
        jet_jacobian(
            [&]<class T>(const VecX<T>& in) {
              return leg_torques<T>(ctx_, legs_, c, in, forces.cast<T>(), workspaces_.get<T>());
            },
            x_q, tau, d_q);
        // τ is linear in the forces: its force Jacobian is τ of unit forces.
        d_f.resize(tau.size(), n_f);
        for (int i = 0; i < n_f; ++i) {
          d_f.col(i) = leg_torques<double>(ctx_, legs_, c, x_q, VecXd(VecXd::Unit(n_f, i)), workspaces_.get<double>());
        }
      }
      for (; r < rows_.size() && rows_[r].at == e; ++r) {
        const Row& row = rows_[r];
        const int rr = static_cast<int>(r);
        const double a = row.weight;
        if (in_stance(k)) {
          q.set_block(rr, n_q * c, MatXd(a * d_q.row(row.joint)));
          f.set_block(rr, n_f * k, MatXd(a * d_f.row(row.joint)));
        }
        if (with_inertia()) {
          const auto [now, before] = acceleration_knots(k);
          const Eigen::RowVectorXd d_vdot = a / dt * inertia_[static_cast<std::size_t>(c)].mass_rows.row(row.joint);
          v.set_block(rr, n_q * now, MatXd(d_vdot));
          v.set_block(rr, n_q * before, MatXd(-d_vdot));
        }
      }
    }
  }

 private:
  bool with_inertia() const { return !inertia_.empty(); }
  bool in_stance(int k) const {
    const auto& s = ctx_.plan->stance[static_cast<std::size_t>(k)];
    return std::any_of(s.begin(), s.end(), [](char c) { return c != 0; });
  }
  /// Knots whose rows carry the exact inverse dynamics (flight_torques): flight with inertia. Knot 0 has no
  /// acceleration of its own (it borrows knot 1's), so it keeps the linear rows.
  bool exact_at(int k) const { return with_inertia() && k > 0 && !in_stance(k); }
  /// [x_q,k, v_k, v_{k−1}] (dim 3 nv): what an exact flight row reads.
  VecXd flight_inputs(const VariableValues& x, int k) const {
    const int n_v = nv(ctx_);
    VecXd z(3 * n_v);
    z << x[ctx_.vars.q].segment(n_v * k, n_v), x[ctx_.vars.v].segment(n_v * k, n_v),
        x[ctx_.vars.v].segment(n_v * (k - 1), n_v);
    return z;
  }
  template <class T>
  VecX<T> flight_rows(int k, const VecX<T>& z) const {
    const int n_v = nv(ctx_);
    return flight_torques<T>(*ctx_.model, ctx_.plan->q_ref[k], VecX<T>(z.head(n_v)), VecX<T>(z.segment(n_v, n_v)),
                             VecX<T>(z.tail(n_v)), ctx_.plan->dt, workspaces_.get<T>());
  }
  /// ∂τ/∂z (dim n × 3 nv) of the exact flight torques at knot k, z = flight_inputs: branch by branch, since a
  /// branch's joint torques depend on the base and its own joints only (the other entries are zero), and not on the
  /// base position.
  MatXd flight_jacobian(int k, const VecXd& z) const {
    const int n_q = nv(ctx_);
    MatXd d_z = MatXd::Zero(ctx_.model->n_joints, 3 * n_q);
    for (Branch& b : branches_) {
      const ModelBranch& br = b.branch;
      const int nb = br.model.nv;
      const VecXd y = restrict_blocks(br, z, n_q);  // [x_q, v_k, v_{k−1}] of the branch
      const VecXd q_ref = br.restrict_configuration(ctx_.plan->q_ref[k]);
      std::vector<int> inputs;
      for (int i = 0; i < 3 * nb; ++i) {
        if (i < 3 || i >= 6) inputs.push_back(i);
      }
      VecXd y_in(static_cast<int>(inputs.size()));
      for (std::size_t c = 0; c < inputs.size(); ++c) y_in[static_cast<int>(c)] = y[inputs[c]];
      VecXd tau;
      MatXd d;
      jet_jacobian(
          [&]<class T>(const VecX<T>& u) {
            VecX<T> all = y.cast<T>();
            for (std::size_t c = 0; c < inputs.size(); ++c) all[inputs[c]] = u[static_cast<int>(c)];
            return flight_torques<T>(br.model, q_ref, VecX<T>(all.head(nb)), VecX<T>(all.segment(nb, nb)),
                                     VecX<T>(all.tail(nb)), ctx_.plan->dt, b.workspaces.get<T>());
          },
          y_in, tau, d);
      for (int l = 0; l < br.model.n_joints; ++l) {
        for (std::size_t c = 0; c < inputs.size(); ++c) {
          const int i = inputs[c];
          d_z(br.joints[static_cast<std::size_t>(l)], (i / nb) * n_q + br.full_tangent_index(i % nb)) =
              d(l, static_cast<int>(c));
        }
      }
    }
    return d_z;
  }
  /// The knots whose velocities form v̇ at knot k: (k, k − 1), and (1, 0) at knot 0.
  static std::pair<int, int> acceleration_knots(int k) { return k == 0 ? std::pair{1, 0} : std::pair{k, k - 1}; }

  VecXd torques(const VariableValues& x, const Evaluation& e) const {
    const auto [k, c] = e;
    const int n_q = nv(ctx_), n_f = nc3(ctx_);
    if (exact_at(k)) return flight_rows<double>(k, flight_inputs(x, k));
    VecXd tau = VecXd::Zero(ctx_.model->n_joints);
    if (in_stance(k)) {
      tau = leg_torques<double>(ctx_, legs_, c, VecXd(x[ctx_.vars.q].segment(n_q * c, n_q)),
                                VecXd(x[ctx_.vars.contact_f].segment(n_f * k, n_f)), workspaces_.get<double>());
    }
    if (with_inertia()) {
      const auto [now, before] = acceleration_knots(k);
      const VecXd vdot = (x[ctx_.vars.v].segment(n_q * now, n_q) - x[ctx_.vars.v].segment(n_q * before, n_q)) /
                         ctx_.plan->dt;
      tau += inertia_[static_cast<std::size_t>(c)].torques(vdot);
    }
    return tau;
  }

  KdContext ctx_;
  std::vector<LegChain> legs_;
  std::vector<Row> rows_;   // sorted by knot
  std::vector<Evaluation> evaluations_;  // distinct evaluations in row order
  std::vector<ReferenceInertia> inertia_;  // per knot (all knots), or empty
  std::vector<int> leg_branch_;            // per leg: the index of its branch in branches_
  Workspaces workspaces_;
  mutable std::vector<Branch> branches_;   // the Hessian, branch by branch
};

/// AAKD: each joint's torque inside its linear torque-speed envelope, a τ + b q̇ ≤ c, on the torque variables
/// (τ = s_j τ̃, TorqueModel) and divided by s_j: a τ̃_p + (b / s_j) q̇ ≤ c / s_j. Linear, two nonzeros a row; an
/// envelope row without speed term (b = 0) is a bound on τ̃ (torque_variable_bounds) instead.
class ActuatorLimits final : public ConstraintSet {
 public:
  struct Row {
    int pair;   ///< index of the torque variable (torque_pairs)
    int knot;
    int speed_knot;  ///< the knot whose joint speed the envelope reads (TorquePair::configuration_knot)
    int joint;
    double a, b, c;  ///< the envelope row divided by s_j
  };
  ActuatorLimits(const KdContext& ctx, std::vector<Row> rows)
      : ConstraintSet("actuator_limits", static_cast<int>(rows.size())), ctx_(ctx), rows_(std::move(rows)) {
    provide_zero_hessian();
    SparseBlock& t = declare_jacobian(ctx.vars.tau);
    SparseBlock& v = declare_jacobian(ctx.vars.v);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      t.declare(static_cast<int>(r), rows_[r].pair);
      v.declare(static_cast<int>(r), speed_index(rows_[r]));
    }
  }
  int knot_of_row(int row) const override { return rows_[static_cast<std::size_t>(row)].knot; }
  void bounds(Eigen::Ref<VecXd> lower, Eigen::Ref<VecXd> upper) const override {
    lower.setConstant(-kUnbounded);
    for (std::size_t r = 0; r < rows_.size(); ++r) upper[static_cast<long>(r)] = rows_[r].c;
  }
  void values(const VariableValues& x, Eigen::Ref<VecXd> g) const override {
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const Row& row = rows_[r];
      g[static_cast<long>(r)] = row.a * x[ctx_.vars.tau][row.pair] + row.b * x[ctx_.vars.v][speed_index(row)];
    }
  }
  void jacobian(const VariableValues&, BlockSet& J) const override {
    SparseBlock& t = J(ctx_.vars.tau);
    SparseBlock& v = J(ctx_.vars.v);
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      t.at(static_cast<int>(r), rows_[r].pair) = rows_[r].a;
      v.at(static_cast<int>(r), speed_index(rows_[r])) = rows_[r].b;
    }
  }

 private:
  int speed_index(const Row& row) const { return nv(ctx_) * row.speed_knot + 6 + row.joint; }
  KdContext ctx_;
  std::vector<Row> rows_;
};

// ---------------------------------------------------------------------------------------------------------------
/// Σ_k ‖X_k − X_ref,k‖²_Q with a diagonal Q per variable group.
class TrackingCost final : public Cost {
 public:
  explicit TrackingCost(std::vector<std::tuple<VariableId, VecXd, VecXd>> groups)
      : Cost("reference_tracking"), groups_(std::move(groups)) {
    for (auto& [id, ref, w] : groups_) {
      declare_gradient(id);
      declare_hessian(id, id).declare_diagonal(0, 0, id.size);
    }
  }
  double value(const VariableValues& x) const override {
    double sum = 0;
    for (const auto& [id, ref, w] : groups_) sum += (w.array() * (x[id] - ref).array().square()).sum();
    return sum;
  }
  void gradient(const VariableValues& x, GradientBlocks& g) const override {
    for (const auto& [id, ref, w] : groups_) g(id) = 2 * w.cwiseProduct(x[id] - ref);
  }
  void hessian(const VariableValues&, double weight, BlockSet& H) const override {
    for (const auto& [id, ref, w] : groups_) {
      SparseBlock& b = H(id, id);
      for (int i = 0; i < id.size; ++i) b.at(i, i) = 2 * weight * w[i];
    }
  }

 private:
  std::vector<std::tuple<VariableId, VecXd, VecXd>> groups_;  // (set, reference, weights)
};

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
template <class T>
VecX<T> leg_torques(const KdContext& ctx, const std::vector<LegChain>& legs, int k, const VecX<T>& x_q,
                    const VecX<T>& forces, Data<T>& data) {
  const Model& m = *ctx.model;
  const auto same = [](int i) { return i; };
  VecX<T> x_bar = x_q;
  for (const LegChain& leg : legs) x_bar = at_expansion_point<T>(ctx, leg, k, x_bar, same);
  forward_kinematics(m, data, chart_configuration<T>(m, ctx.plan->q_ref[k], x_bar));
  VecX<T> tau = VecX<T>::Zero(m.n_joints);
  for (const LegChain& leg : legs) {
    add_leg_torques<T>(ctx, leg, k, data, same, [&](int j) { return x_q[6 + j]; }, forces, tau);
  }
  return tau;
}

template VecX<double> leg_torques(const KdContext&, const std::vector<LegChain>&, int, const VecX<double>&,
                                  const VecX<double>&, Data<double>&);
template VecX<ChunkJet> leg_torques(const KdContext&, const std::vector<LegChain>&, int, const VecX<ChunkJet>&,
                                  const VecX<ChunkJet>&, Data<ChunkJet>&);
template VecX<HessianJet> leg_torques(const KdContext&, const std::vector<LegChain>&, int, const VecX<HessianJet>&,
                                  const VecX<HessianJet>&, Data<HessianJet>&);

template <class T>
VecX<T> flight_torques(const Model& model, const VecXd& q_ref, const VecX<T>& x_q, const VecX<T>& v,
                       const VecX<T>& v_before, double dt, Data<T>& data) {
  const VecX<T> q = chart_configuration<T>(model, q_ref, x_q);
  const VecX<T> vdot = (v - v_before) / T(dt);
  return rnea(model, data, q, v, vdot).tail(model.n_joints);
}

template VecX<double> flight_torques(const Model&, const VecXd&, const VecX<double>&, const VecX<double>&,
                                     const VecX<double>&, double, Data<double>&);
template VecX<ChunkJet> flight_torques(const Model&, const VecXd&, const VecX<ChunkJet>&, const VecX<ChunkJet>&,
                                       const VecX<ChunkJet>&, double, Data<ChunkJet>&);
template VecX<HessianJet> flight_torques(const Model&, const VecXd&, const VecX<HessianJet>&,
                                         const VecX<HessianJet>&, const VecX<HessianJet>&, double, Data<HessianJet>&);

std::unique_ptr<ConstraintSet> make_centroidal_dynamics(const KdContext& ctx) {
  return std::make_unique<CentroidalDynamics>(ctx);
}
std::unique_ptr<ConstraintSet> make_kinematic_agreement(const KdContext& ctx) {
  return std::make_unique<KinematicAgreement>(ctx);
}
std::unique_ptr<ConstraintSet> make_integration(const KdContext& ctx) { return std::make_unique<Integration>(ctx); }

std::unique_ptr<ConstraintSet> make_touchdown_pivot(const KdContext& ctx, const Vec3d& axis_W, double lower_Nms,
                                                    double upper_Nms) {
  return std::make_unique<TouchdownPivot>(ctx, axis_W, lower_Nms, upper_Nms);
}
std::unique_ptr<ConstraintSet> make_touchdown_foot_speed(const KdContext& ctx, double max_speed_mps) {
  return std::make_unique<TouchdownFootSpeed>(ctx, max_speed_mps);
}

std::unique_ptr<ConstraintSet> make_stationary_contacts(const KdContext& ctx) {
  std::vector<std::pair<int, int>> pairs;
  for (int k = 1; k < ctx.plan->num_knots; ++k) {
    for (int i = 0; i < ctx.n_contacts(); ++i) {
      if (ctx.plan->stance[k][i] && ctx.plan->stance[k - 1][i]) pairs.emplace_back(k, i);
    }
  }
  return std::make_unique<StationaryContacts>(ctx, std::move(pairs));
}

std::unique_ptr<ConstraintSet> make_friction_pyramid(const KdContext& ctx, double mu) {
  std::vector<std::pair<int, int>> pairs;
  for (int k = 0; k < ctx.plan->num_knots; ++k) {
    for (int i = 0; i < ctx.n_contacts(); ++i) {
      if (ctx.plan->stance[k][i]) pairs.emplace_back(k, i);
    }
  }
  return std::make_unique<FrictionPyramid>(ctx, std::move(pairs), mu);
}

std::unique_ptr<ConstraintSet> make_foot_pressure_margin(const KdContext& ctx, const std::vector<LegChain>& legs,
                                                         double share) {
  std::vector<FootPressureMargin::Row> rows;
  for (int k = 0; k < ctx.plan->num_knots; ++k) {
    const auto& stance = ctx.plan->stance[static_cast<std::size_t>(k)];
    for (const LegChain& leg : legs) {
      const std::vector<int>& foot = leg.contact_slots;
      const bool planted = foot.size() > 1 && std::all_of(foot.begin(), foot.end(), [&](int i) { return stance[i]; });
      if (!planted) continue;
      for (int i : foot) rows.push_back({k, i, foot});
    }
  }
  return std::make_unique<FootPressureMargin>(ctx, std::move(rows), share);
}

std::vector<ReferenceInertia> reference_inertia(const Model& model, const TorqueLinearisation& at) {
  Data<double> data(model);
  std::vector<ReferenceInertia> out;
  for (std::size_t k = 0; k < at.q.size(); ++k) {
    ReferenceInertia in;
    in.mass_rows = crba(model, data, at.q[k]).bottomRows(model.n_joints);
    in.bias = nonlinear_effects(model, data, at.q[k], at.v[k]).tail(model.n_joints);
    out.push_back(std::move(in));
  }
  return out;
}

std::vector<TorquePair> torque_pairs(const Model& model, const KnotPlan& plan, const std::vector<LegChain>& legs,
                                     bool with_inertia, bool interval_starts) {
  std::vector<char> on_leg(static_cast<std::size_t>(model.n_joints), 0);
  for (const LegChain& leg : legs) {
    for (int j : leg.joints) on_leg[static_cast<std::size_t>(j)] = 1;
  }
  std::vector<TorquePair> pairs;
  const auto add_knot = [&](int k, int configuration_knot) {
    for (int j = 0; j < model.n_joints; ++j) {
      if (with_inertia || on_leg[static_cast<std::size_t>(j)]) pairs.push_back({k, j, configuration_knot});
    }
  };
  for (int k = 0; k < plan.num_knots; ++k) {
    const bool stance = std::any_of(plan.stance[k].begin(), plan.stance[k].end(), [](char c) { return c != 0; });
    // Without inertia, flight knots and arms carry no approximate torque (zero contact forces, no contacts).
    if (!stance && !with_inertia) continue;
    add_knot(k, k);
    if (interval_starts && stance && k > 0) add_knot(k, k - 1);
  }
  return pairs;
}

std::unique_ptr<ConstraintSet> make_torque_model(const KdContext& ctx, const std::vector<LegChain>& legs,
                                                 const std::vector<TorquePair>& pairs, const VecXd& torque_scale,
                                                 bool with_inertia) {
  std::vector<TorqueModel::Row> rows;
  std::vector<TorqueModel::Evaluation> evaluations;
  for (const TorquePair& p : pairs) {
    const TorqueModel::Evaluation at{p.knot, p.configuration_knot};
    if (evaluations.empty() || !(evaluations.back() == at)) evaluations.push_back(at);
    rows.push_back({at, p.joint, 1 / torque_scale[p.joint]});
  }
  std::vector<ReferenceInertia> inertia;
  if (with_inertia && ctx.plan->num_knots > 1) inertia = reference_inertia(*ctx.model, *ctx.linearisation);
  return std::make_unique<TorqueModel>(ctx, legs, std::move(rows), std::move(evaluations), std::move(inertia));
}

std::unique_ptr<ConstraintSet> make_actuator_limits(const KdContext& ctx, const std::vector<TorquePair>& pairs,
                                                     const std::vector<std::vector<LinearEnvelope>>& envelopes,
                                                     const VecXd& torque_scale) {
  std::vector<ActuatorLimits::Row> rows;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto [k, j, c] = pairs[i];
    const double s = torque_scale[j];
    for (const LinearTorqueSpeedRow& row : envelopes[static_cast<std::size_t>(c)][static_cast<std::size_t>(j)].rows) {
      // Speed rows (a = 0) are bounds on q̇, pure torque rows (b = 0) bounds on τ̃.
      if (row.a != 0 && row.b != 0) rows.push_back({static_cast<int>(i), k, c, j, row.a, row.b / s, row.c / s});
    }
  }
  return std::make_unique<ActuatorLimits>(ctx, std::move(rows));
}

void torque_variable_bounds(const std::vector<TorquePair>& pairs,
                            const std::vector<std::vector<LinearEnvelope>>& envelopes, const VecXd& torque_scale,
                            VariableSet& tau) {
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto [k, j, c] = pairs[i];
    const long p = static_cast<long>(i);
    for (const LinearTorqueSpeedRow& row : envelopes[static_cast<std::size_t>(c)][static_cast<std::size_t>(j)].rows) {
      if (row.a == 0 || row.b != 0) continue;
      // a s τ̃ ≤ c: an upper bound for a > 0, a lower one for a < 0.
      const double limit = row.c / (row.a * torque_scale[j]);
      if (row.a > 0) tau.upper[p] = std::min(tau.upper[p], limit);
      else tau.lower[p] = std::max(tau.lower[p], limit);
    }
  }
}

std::unique_ptr<Cost> make_tracking_cost(const KdContext& ctx, const TrackingWeights& w) {
  const KnotPlan& p = *ctx.plan;
  const Model& m = *ctx.model;
  const int K = p.num_knots, n = m.n_joints, nc = ctx.n_contacts();
  std::vector<std::tuple<VariableId, VecXd, VecXd>> groups;
  VecXd q_ref(K * m.nv), q_w(K * m.nv), v_ref(K * m.nv), v_w(K * m.nv);
  for (int k = 0; k < K; ++k) {
    q_ref.segment(m.nv * k, m.nv) << Vec3d::Zero(), p.q_ref[k].head<3>(), p.q_ref[k].tail(n);
    q_w.segment(m.nv * k, m.nv) << Vec3d::Constant(w.base_orientation), Vec3d::Constant(w.base_position),
        VecXd::Constant(n, w.joint_position);
    v_ref.segment(m.nv * k, m.nv) = p.v_ref[k];
    v_w.segment(m.nv * k, m.nv) << VecXd::Constant(6, w.base_velocity), VecXd::Constant(n, w.joint_velocity);
  }
  groups.emplace_back(ctx.vars.q, q_ref, q_w);
  groups.emplace_back(ctx.vars.v, v_ref, v_w);
  auto stack3 = [&](const std::vector<Vec3d>& ref) {
    VecXd out(3 * K);
    for (int k = 0; k < K; ++k) out.segment<3>(3 * k) = ref[k];
    return out;
  };
  groups.emplace_back(ctx.vars.com, stack3(p.com_ref), VecXd::Constant(3 * K, w.com_position));
  groups.emplace_back(ctx.vars.com_vel, stack3(p.com_vel_ref), VecXd::Constant(3 * K, w.com_velocity));
  groups.emplace_back(ctx.vars.com_acc, stack3(p.com_acc_ref), VecXd::Constant(3 * K, w.com_acceleration));
  groups.emplace_back(ctx.vars.h, stack3(p.h_ref), VecXd::Constant(3 * K, w.angular_momentum));
  groups.emplace_back(ctx.vars.hdot, stack3(p.hdot_ref), VecXd::Constant(3 * K, w.angular_momentum_rate));
  VecXd c_ref(3 * nc * K), f_ref(3 * nc * K);
  for (int k = 0; k < K; ++k) {
    c_ref.segment(3 * nc * k, 3 * nc) = p.contact_p_ref[k];
    f_ref.segment(3 * nc * k, 3 * nc) = p.contact_f_ref[k];
  }
  groups.emplace_back(ctx.vars.contact_p, c_ref, VecXd::Constant(3 * nc * K, w.contact_position));
  groups.emplace_back(ctx.vars.contact_f, f_ref, VecXd::Constant(3 * nc * K, w.contact_force));
  return std::make_unique<TrackingCost>(std::move(groups));
}

}  // namespace aakd
