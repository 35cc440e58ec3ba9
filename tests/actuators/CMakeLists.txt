aakd_test(test_actuator_model SOURCES test_actuator_model.cpp LIBS aakd_models LABELS unit)
aakd_test(test_dyno SOURCES test_dyno.cpp test_svg_plot.cpp LIBS aakd_models LABELS unit)
aakd_test(test_actuator_fit SOURCES test_actuator_fit.cpp LIBS aakd_models LABELS unit)
# The issue's accuracy target (1 % of truth) on a full 100k-sample log: seconds in Release, slow under sanitizers.
aakd_test(test_actuator_fit_accuracy SOURCES test_actuator_fit_accuracy.cpp LIBS aakd_models LABELS e2e)
