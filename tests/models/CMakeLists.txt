aakd_test(test_dynamics SOURCES test_dynamics.cpp LIBS aakd_models)
aakd_test(test_urdf_loader SOURCES test_urdf_loader.cpp LIBS aakd_models)
