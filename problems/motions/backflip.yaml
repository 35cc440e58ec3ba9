# Back flip off a 0.4 m platform, landing on the floor behind it (paper Fig. 1).
format: aakd-motion/1
name: backflip
robot: ../../models/robots/mit_humanoid.urdf
planner: aakd
knot_dt_s: 0.025
phases:
  # 0.45 s of push-off, not 0.35 as the other motions: in 0.35 s the KD plan asks 14 kW of the battery at liftoff
  # (knees 250 N·m at 17 rad/s, hip pitch on its −1.5 rad stop) and AAKD's first solve stalls in restoration; over
  # 0.45 s it converges (docs/motion-spec.md).
  - {name: takeoff, duration_s: 0.45, contacts: [right_toe, right_heel, left_toe, left_heel]}
  - {name: flight, duration_s: 0.50, contacts: []}
initial:
  base_xy: [0.0, 0.0]
  posture: {right_hip_pitch: -0.5, right_knee: 1.0, right_ankle: -0.5, left_hip_pitch: -0.5, left_knee: 1.0, left_ankle: -0.5}
terminal:
  rotation: {axis: [0, 1, 0], angle_deg: -360, tolerance_deg: 5}
  displacement: {xy: [-0.5, 0.0], tolerance_m: 0.1}
  posture: {right_hip_pitch: -0.5, right_knee: 1.0, right_ankle: -0.5, left_hip_pitch: -0.5, left_knee: 1.0, left_ankle: -0.5}
  posture_tolerance_rad: 0.4
terrain:
  ground_height: 0.0
  friction: 0.8
  boxes:
    - {center: [0.2, 0.0, 0.2], size: [0.6, 1.0, 0.4], yaw: 0.0}
solver: {max_iterations: 1500, tolerance: 1.0e-4, max_wall_time_s: 1800}
