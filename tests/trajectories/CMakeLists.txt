aakd_test(test_trajectory_io SOURCES test_trajectory_io.cpp LIBS aakd_trajectories nlohmann_json::nlohmann_json LABELS unit)
aakd_test(test_interpolation SOURCES test_interpolation.cpp LIBS aakd_trajectories nlohmann_json::nlohmann_json LABELS unit)
aakd_test(test_trajectory_robot SOURCES test_trajectory_robot.cpp LIBS aakd_trajectories LABELS unit)
