# The MIT Humanoid on CAN: buses, motor ids, joint mapping, protocol ranges, safety. Schema: docs/robot.md
# (format aakd-robot/1, executor/robot/robot_config.hpp).
#
# INVENTED VALUES. The paper publishes the actuators (Table I/II) but not the wiring or the drivers' flash settings,
# so every bus name, device path, CAN id, direction sign, zero offset and torque range below is an invented, plausible
# value for the emulator (`aakd emulate`) and the tests. Before running a real robot, replace each with the measured
# one: ids and ranges from each driver's flash menu, signs and offsets from a calibration pose.
format: aakd-robot/1
name: mit_humanoid
model: mit_humanoid.urdf
control_period_s: 0.002            # 500 Hz, the paper's WBIC rate

# Motor output side (after the module's 6:1 planetary stage, which is the drivers' GR). Belt stages after the module
# (knee 2, ankle/elbow 1.555) are in `belt_ratio` per joint below, not here.
motor_types:
  u10:
    firmware: katz_stm32
    position: [-12.5, 12.5]        # rad, firmware default P_MIN/P_MAX
    velocity: [-65, 65]            # rad/s, firmware default (U10: 55 rad/s at 60 V)
    kp: [0, 500]
    kd: [0, 5]
    torque: [-36, 36]              # invented flash: I_MAX 40 A x KT*GR 0.9 N m/A (U10 peak 33.6 N m, Table II)
  u12:
    firmware: katz_stm32
    torque: [-72, 72]              # invented flash: I_MAX 40 A x KT*GR 1.8 N m/A (U12 gearbox limit 68 N m)

# One bus per limb (invented device paths; `aakd emulate --create-ptys` makes them as links to pseudo-terminals).
buses:
  right_leg: {interface: slcan, device: /tmp/aakd-can/right_leg, bitrate: 1000000}
  left_leg:  {interface: slcan, device: /tmp/aakd-can/left_leg, bitrate: 1000000}
  right_arm: {interface: slcan, device: /tmp/aakd-can/right_arm, bitrate: 1000000}
  left_arm:  {interface: slcan, device: /tmp/aakd-can/left_arm, bitrate: 1000000}

imu: {bus: left_arm, base_id: 256}              # aakd-imu/1 frames at 0x100..0x102 (docs/can.md)
contact_switches: {bus: right_arm, id: 272}     # aakd-contacts/1 frame at 0x110 (docs/robot.md)

# q_joint = direction * q_motor / belt_ratio + zero_offset_rad (invented signs and offsets: left side mirrored
# in ab/ad and yaw; knees calibrated at mid-range, elbows near the middle of their range).
joints:
  right_hip_yaw:        {bus: right_leg, id: 1, type: u10, direction: 1}
  right_hip_abad:       {bus: right_leg, id: 2, type: u10, direction: 1}
  right_hip_pitch:      {bus: right_leg, id: 3, type: u12, direction: 1}
  right_knee:           {bus: right_leg, id: 4, type: u12, direction: 1, zero_offset_rad: 1.1, belt_ratio: 2}
  right_ankle:          {bus: right_leg, id: 5, type: u10, direction: 1, belt_ratio: 1.555}
  left_hip_yaw:         {bus: left_leg, id: 1, type: u10, direction: -1}
  left_hip_abad:        {bus: left_leg, id: 2, type: u10, direction: -1}
  left_hip_pitch:       {bus: left_leg, id: 3, type: u12, direction: 1}
  left_knee:            {bus: left_leg, id: 4, type: u12, direction: 1, zero_offset_rad: 1.1, belt_ratio: 2}
  left_ankle:           {bus: left_leg, id: 5, type: u10, direction: 1, belt_ratio: 1.555}
  right_shoulder_pitch: {bus: right_arm, id: 1, type: u10, direction: 1}
  right_shoulder_abad:  {bus: right_arm, id: 2, type: u10, direction: 1}
  right_elbow:          {bus: right_arm, id: 3, type: u10, direction: 1, zero_offset_rad: -1.1, belt_ratio: 1.555}
  left_shoulder_pitch:  {bus: left_arm, id: 1, type: u10, direction: 1}
  left_shoulder_abad:   {bus: left_arm, id: 2, type: u10, direction: -1}
  left_elbow:           {bus: left_arm, id: 3, type: u10, direction: 1, zero_offset_rad: -1.1, belt_ratio: 1.555}

safety:
  position_margin_rad: 0.02        # commands stay this far inside the URDF limits
  position_trip_margin_rad: 0.1    # measured beyond a limit by more than this: stop
  over_speed_factor: 1.5           # measured speed above 1.5 x the velocity limit: stop
  max_missed_ticks: 3              # a silent motor is detected within 3 ticks (6 ms)
  max_consecutive_overruns: 3
  resend_fraction: 0.5             # a command whose reply is missing after 1 ms is sent once more
  damping_kd_Nms: 3.0              # joint side
  damping_duration_s: 1.0
  motor_off_repeats: 3
  preflight_timeout_s: 0.1
  start_pose_tolerance_rad: 0.5
  min_bus_voltage_V: 30            # stock Katz firmware reports 0..40 V: a 60 V bus reads 40 (docs/robot.md)
  max_bus_voltage_V: 63
  ramp_duration_s: 2.0
  ramp_kp: 100
  ramp_kd: 2

realtime:
  sched_fifo: true
  priority: 80
  lock_memory: true
