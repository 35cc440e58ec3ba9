# U12 motor module (MIT Humanoid hip flexion and knee): default parameters derived from the paper's Table II
# (68 N·m gearbox limit, 45 rad/s at 60 V, 6:1) as described in docs/actuators.md, "Default U10 and U12 parameters".
# Replace with the output of `aakd fit` on a real dyno log.
format: aakd-motor/1
module: U12
motor:
  pole_pairs: 21                  # assumed
  flux_linkage_Wb: 0.0061095      # 60 V/sqrt(3) = p * lambda * 270 rad/s: electrical no-load at 45 rad/s output
  phase_resistance_ohm: 0.251     # Mini Cheetah's I_max*R / V_s,max ratio (0.50) kept
  d_inductance_H: 3.4e-5          # assumed L/R = 0.15 ms, slight saliency
  q_inductance_H: 3.8e-5
  saturation_torque_Nm: 19.3      # asymptote, motor side: 110 N·m output, far above the gearbox limit
  saturation_sharpness: 4
  max_phase_current_A: 69.05      # the motor could give 72 N·m: the gearbox limit binds first (paper)
  modulation_limit: 0.57735
gearbox:
  ratio: 6
  efficiency: 0.95
  max_torque_Nm: 68.0             # mechanical limit of the gearbox (paper, Table II)
friction:
  coulomb_Nm: 0.5
  viscous_Nms: 0.04
