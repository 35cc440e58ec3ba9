aakd_test(test_planner SOURCES test_planner.cpp LIBS aakd_problems)
aakd_test(test_plans_e2e SOURCES test_plans_e2e.cpp LIBS aakd_problems aakd_validate LABELS e2e)
