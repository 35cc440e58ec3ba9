aakd_test(test_robot_config SOURCES test_robot_config.cpp LIBS aakd_executor LABELS unit)
aakd_test(test_robot_safety SOURCES test_robot_safety.cpp LIBS aakd_executor LABELS unit)
aakd_test(test_robot_emulator SOURCES test_robot_emulator.cpp LIBS aakd_executor LABELS unit)
# Real-time over ptys: flaky on a shared 2-core VM (missed-reply watchdog trips when the emulator is starved), so
# it carries its own label and CI leaves it out; run it on an idle machine with `ctest -L realtime`.
aakd_test(test_robot_e2e SOURCES test_robot_e2e.cpp LIBS aakd_executor LABELS realtime)
aakd_test(test_execute_robot_cli SOURCES test_execute_robot_cli.cpp LIBS aakd_validate aakd_executor
          nlohmann_json::nlohmann_json LABELS realtime)
if(TARGET test_execute_robot_cli AND TARGET aakd)
  add_dependencies(test_execute_robot_cli aakd)
endif()
