# MuJoCo 2.2.2 as an independent oracle for our dynamics (test-only dependency; skipped when it is not installed).
if(TARGET mujoco::mujoco)
  aakd_test(test_mujoco_dynamics SOURCES test_mujoco_dynamics.cpp ${CMAKE_SOURCE_DIR}/tests/support/mujoco_model.cpp
            LIBS aakd_models mujoco::mujoco LABELS oracle)
endif()
