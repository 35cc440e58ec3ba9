#include "problems/model_branches.hpp"

#include <algorithm>

#include "models/error.hpp"

namespace aakd {

int ModelBranch::body_of(int b) const {
  const auto it = std::find(bodies.begin(), bodies.end(), b);
  return it == bodies.end() ? -1 : static_cast<int>(it - bodies.begin());
}

VecXd ModelBranch::restrict_tangent(const VecXd& x) const {
  VecXd out(model.nv);
  for (int i = 0; i < model.nv; ++i) out[i] = x[full_tangent_index(i)];
  return out;
}

VecXd ModelBranch::restrict_configuration(const VecXd& q) const {
  VecXd out(model.nq);
  out.head<7>() = q.head<7>();
  for (int l = 0; l < model.n_joints; ++l) out[7 + l] = q[Model::q_index(joints[static_cast<std::size_t>(l)])];
  return out;
}

std::vector<ModelBranch> model_branches(const Model& model) {
  std::vector<ModelBranch> branches;
  for (int root = 1; root < model.n_bodies; ++root) {
    if (model.parent[root] != 0) continue;
    ModelBranch br;
    br.bodies = {0};
    // Topological order: a body's parent precedes it, so one ascending sweep collects the subtree.
    for (int b = root; b < model.n_bodies; ++b) {
      if (b == root || std::find(br.bodies.begin() + 1, br.bodies.end(), model.parent[b]) != br.bodies.end()) {
        br.bodies.push_back(b);
      }
    }
    Model& m = br.model;
    const int n = static_cast<int>(br.bodies.size()) - 1;
    m.name = model.name + "/" + model.body_names[static_cast<std::size_t>(root)];
    m.n_joints = n;
    m.n_bodies = n + 1;
    m.nq = 7 + n;
    m.nv = 6 + n;
    m.gravity = model.gravity;
    for (int s = 0; s <= n; ++s) {
      const int b = br.bodies[static_cast<std::size_t>(s)];
      m.body_names.push_back(model.body_names[b]);
      m.parent.push_back(s == 0 ? -1 : br.body_of(model.parent[b]));
      m.X_tree.push_back(model.X_tree[b]);
      m.axis.push_back(model.axis[b]);
      m.rotor_inertia.push_back(model.rotor_inertia[b]);
      const bool counted_elsewhere = s == 0 && !branches.empty();
      m.inertia.push_back(counted_elsewhere ? Inertia<double>() : model.inertia[b]);
      if (s > 0) {
        const int j = b - 1;
        br.joints.push_back(j);
        m.joint_names.push_back(model.joint_names[j]);
        m.limits.push_back(model.limits[j]);
        m.drive.push_back(model.drive[j]);
      }
    }
    branches.push_back(std::move(br));
  }
  int joints = 0;
  for (const ModelBranch& br : branches) joints += br.model.n_joints;
  AAKD_DEMAND(joints == model.n_joints, "model branches: the base's subtrees do not cover every joint");
  return branches;
}

}  // namespace aakd
