aakd_test(test_dynamics SOURCES test_dynamics.cpp LIBS aakd_models)
