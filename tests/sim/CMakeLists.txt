aakd_test(test_sim_physics SOURCES test_sim_physics.cpp LIBS aakd_executor LABELS unit)
aakd_test(test_sim_parts SOURCES test_sim_parts.cpp LIBS aakd_executor LABELS unit)
# MuJoCo 2.2.2 on the same URDF as an independent oracle (test-only; skipped when it is not installed).
if(TARGET mujoco::mujoco)
  aakd_test(test_sim_mujoco SOURCES test_sim_mujoco.cpp ${CMAKE_SOURCE_DIR}/tests/support/mujoco_model.cpp
            LIBS aakd_executor mujoco::mujoco LABELS oracle)
endif()
aakd_test(test_sim_log SOURCES test_sim_log.cpp LIBS aakd_executor LABELS unit)
