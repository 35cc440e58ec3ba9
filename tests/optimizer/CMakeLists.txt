# The NLP layer, the derivative checker and the Ipopt adapter.
aakd_test(test_nlp SOURCES test_nlp.cpp test_problems.cpp LIBS aakd_optimizer)
aakd_test(test_derivative_check SOURCES test_derivative_check.cpp test_problems.cpp LIBS aakd_optimizer)
aakd_test(test_ipopt_solver SOURCES test_ipopt_solver.cpp test_problems.cpp LIBS aakd_optimizer)
aakd_test(test_worker_pool SOURCES test_worker_pool.cpp LIBS aakd_optimizer)
