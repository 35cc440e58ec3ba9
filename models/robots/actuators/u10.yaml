# U10 motor module (MIT Humanoid hip yaw/ab-ad, ankle, arms): default parameters derived from the paper's Table II
# (33.6 N·m peak, 55 rad/s at 60 V, 6:1) as described in docs/actuators.md, "Default U10 and U12 parameters".
# Replace with the output of `aakd fit` on a real dyno log.
format: aakd-motor/1
module: U10
motor:
  pole_pairs: 21                  # assumed (36N42P like the Mini Cheetah motor)
  flux_linkage_Wb: 0.0049987      # 60 V/sqrt(3) = p * lambda * 330 rad/s: electrical no-load at 55 rad/s output
  phase_resistance_ohm: 0.371     # Mini Cheetah's I_max*R / V_s,max ratio (0.50) kept
  d_inductance_H: 5.0e-5          # assumed electrical time constant L/R = 0.15 ms, slight saliency
  q_inductance_H: 5.6e-5
  saturation_torque_Nm: 6.737     # asymptote, motor side: slope halves at 31 N·m output
  saturation_sharpness: 4
  max_phase_current_A: 46.68      # reaches 33.6 N·m output (stall, motoring)
  modulation_limit: 0.57735       # SVPWM linear range: |v_dq| <= V_bus/sqrt(3)
gearbox:
  ratio: 6
  efficiency: 0.95                # assumed single-stage planetary
friction:
  coulomb_Nm: 0.3                 # output side; Mini Cheetah 0.2 scaled up
  viscous_Nms: 0.02
