aakd_test(test_mit_protocol SOURCES test_mit_protocol.cpp LIBS aakd_executor)
aakd_test(test_can_transports SOURCES test_virtual_bus.cpp test_slcan.cpp test_socketcan.cpp LIBS aakd_executor)
aakd_test(test_imu_can SOURCES test_imu.cpp LIBS aakd_executor)
aakd_test(test_python_can_interop SOURCES test_python_can_interop.cpp LIBS aakd_executor nlohmann_json::nlohmann_json LABELS e2e)
