# The torque validator (unit: hand-built trajectories of the shipped humanoid) and `aakd validate` (e2e: the CLI).
aakd_test(test_torque_validation SOURCES test_torque_validation.cpp LIBS aakd_validate LABELS unit)
aakd_test(test_validate_cli SOURCES test_validate_cli.cpp LIBS aakd_validate LABELS e2e)
if(TARGET test_validate_cli AND TARGET aakd)
  add_dependencies(test_validate_cli aakd)
endif()
