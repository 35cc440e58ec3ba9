aakd_test(test_robot_config SOURCES test_robot_config.cpp LIBS aakd_executor LABELS unit)
aakd_test(test_robot_safety SOURCES test_robot_safety.cpp LIBS aakd_executor LABELS unit)
aakd_test(test_robot_emulator SOURCES test_robot_emulator.cpp LIBS aakd_executor LABELS unit)
aakd_test(test_robot_e2e SOURCES test_robot_e2e.cpp LIBS aakd_executor LABELS e2e)
