aakd_test(test_sim_physics SOURCES test_sim_physics.cpp LIBS aakd_executor LABELS unit)
