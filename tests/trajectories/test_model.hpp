#pragma once
// A hand-built Model for the trajectory tests: only the fields trajectories/ reads (names, hash, contacts), so the
// tests do not depend on the URDF loader.
#include <string>

#include "models/model.hpp"

namespace aakd::test {

inline Model small_biped(const std::string& name = "test_biped", const std::string& hash = "0123abcd") {
  Model m;
  m.name = name;
  m.hash = hash;
  m.source = "hand-built in tests/trajectories";
  m.joint_names = {"left_hip_pitch", "left_knee", "right_hip_pitch", "right_knee"};
  m.n_joints = 4;
  m.n_bodies = 5;
  m.nq = 7 + m.n_joints;
  m.nv = 6 + m.n_joints;
  for (const char* c : {"left_toe", "left_heel", "right_toe", "right_heel"}) {
    ContactPoint p;
    p.name = c;
    p.role = ContactRole::Foot;
    m.contacts.push_back(p);
  }
  ContactPoint knee;
  knee.name = "left_knee_guard";
  knee.role = ContactRole::Collision;
  m.contacts.push_back(knee);
  return m;
}

}  // namespace aakd::test
