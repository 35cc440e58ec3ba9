# Actuators of the MIT Humanoid, public 4-DoF-arm variant (mit_humanoid_18dof.urdf).
# Schema: models/actuators.hpp (format aakd-actuators/1). Sources and derivations: docs/robot-model.md.
# Joint-side figures = module figures x belt_ratio; they reproduce the paper's Table I:
#   torque = max_torque_Nm x belt, speed = max_speed_rad_s / belt, reflected inertia = output_inertia x belt^2.
format: aakd-actuators/1
modules:
  U10:
    gear_ratio: 6.0                 # Table II "Gear ratio 6:1"
    output_inertia_kgm2: 0.0023     # Table II "Output Inertia"; rotor = 0.0023 / 6^2 = 6.39e-5 kg m^2
    rotor_transverse_ratio: 0.644   # URDF-Parser small rotor: transverse 1.084e-4 / spin 1.6841e-4
    mass_kg: 0.619                  # Table II "Mass 619 g"
    max_torque_Nm: 33.6             # Table II "Maximum Torque"
    max_speed_rad_s: 55.0           # Table II "Maximum Speed @60V"
    motor_file: actuators/u10.yaml  # motor + gearbox parameters (output of `aakd fit`)
  U12:
    gear_ratio: 6.0                 # Table II
    output_inertia_kgm2: 0.02       # Table II; rotor = 0.02 / 6^2 = 5.56e-4 kg m^2 (URDF-Parser large rotor 5.548e-4)
    rotor_transverse_ratio: 0.621   # URDF-Parser large rotor: transverse 3.443e-4 / spin 5.548e-4
    mass_kg: 1.174                  # Table II "Mass 1174 g"
    max_torque_Nm: 68.0             # Table II (gearbox limit)
    max_speed_rad_s: 45.0           # Table II
    motor_file: actuators/u12.yaml
# Module per joint and the belt stage after it (Table I: module and total gear ratio).
# belt 1.555 = 9.33 / 6 (ankle, elbow: 52.2 N m, 35 rad/s); belt 2 = 12 / 6 (knee: 136 N m, 22.5 rad/s).
joints:
  right_hip_yaw:          {module: U10, belt_ratio: 1}        # Table I: U10, 6.0
  right_hip_abad:         {module: U10, belt_ratio: 1}        # Table I: U10, 6.0
  right_hip_pitch:        {module: U12, belt_ratio: 1}        # Table I: U12, 6.0 (flexion)
  right_knee:             {module: U12, belt_ratio: 2}        # Table I: U12, 12.0
  right_ankle:            {module: U10, belt_ratio: 1.555}    # Table I: U10, 9.33
  left_hip_yaw:           {module: U10, belt_ratio: 1}        # Table I: U10, 6.0
  left_hip_abad:          {module: U10, belt_ratio: 1}        # Table I: U10, 6.0
  left_hip_pitch:         {module: U12, belt_ratio: 1}        # Table I: U12, 6.0 (flexion)
  left_knee:              {module: U12, belt_ratio: 2}        # Table I: U12, 12.0
  left_ankle:             {module: U10, belt_ratio: 1.555}    # Table I: U10, 9.33
  right_shoulder_pitch:   {module: U10, belt_ratio: 1}        # Table I: U10, 6.0 (flexion)
  right_shoulder_abad:    {module: U10, belt_ratio: 1}        # Table I: U10, 6.0
  right_shoulder_yaw:     {module: U10, belt_ratio: 1}        # not in the paper: U10, 6.0 as the other shoulder joints (URDF-Parser ratio 6)
  right_elbow:            {module: U10, belt_ratio: 1.555}    # Table I: U10, 9.33
  left_shoulder_pitch:    {module: U10, belt_ratio: 1}        # Table I: U10, 6.0 (flexion)
  left_shoulder_abad:     {module: U10, belt_ratio: 1}        # Table I: U10, 6.0
  left_shoulder_yaw:      {module: U10, belt_ratio: 1}        # not in the paper: U10, 6.0 as the other shoulder joints (URDF-Parser ratio 6)
  left_elbow:             {module: U10, belt_ratio: 1.555}    # Table I: U10, 9.33
# Battery (paper: "60V, 3Ah battery pack"; V_fin = (V_init + sqrt(V_init^2 - 4 P R_b)) / 2, never below 50 %).
battery:
  open_circuit_voltage_V: 60.0      # paper, Robot Design
  internal_resistance_ohm: 0.1      # not published: 16 high-rate cells of ~4-5 mOhm + wiring (docs/robot-model.md)
  capacity_Ah: 3.0                  # paper, Robot Design
  min_voltage_fraction: 0.5         # paper: "cannot drop further than 50 % of its fully charged state"
