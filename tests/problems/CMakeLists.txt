aakd_test(test_planner SOURCES test_planner.cpp LIBS aakd_problems)
