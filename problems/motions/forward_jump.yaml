# Forward jump of 0.5 m.
format: aakd-motion/1
name: forward_jump
robot: ../../models/robots/mit_humanoid.urdf
planner: aakd
knot_dt_s: 0.025
phases:
  - {name: takeoff, duration_s: 0.35, contacts: [right_toe, right_heel, left_toe, left_heel]}
  - {name: flight, duration_s: 0.35, contacts: []}
initial:
  base_xy: [0.0, 0.0]
  posture: {right_hip_pitch: -0.5, right_knee: 1.0, right_ankle: -0.5, left_hip_pitch: -0.5, left_knee: 1.0, left_ankle: -0.5}
terminal:
  rotation: {axis: [0, 0, 1], angle_deg: 0, tolerance_deg: 5}
  displacement: {xy: [0.5, 0.0], tolerance_m: 0.1}
  posture: {right_hip_pitch: -0.5, right_knee: 1.0, right_ankle: -0.5, left_hip_pitch: -0.5, left_knee: 1.0, left_ankle: -0.5}
  posture_tolerance_rad: 0.4
terrain:
  ground_height: 0.0
  friction: 0.8
solver: {max_iterations: 1500, tolerance: 1.0e-4, max_wall_time_s: 1800}
