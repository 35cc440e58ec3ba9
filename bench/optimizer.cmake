# bench_optimizer: the NLP layer + Ipopt on a chained ~10k-variable problem (pendulum swing-up, backward Euler),
# exact Hessian vs limited-memory, and the layer's own evaluation cost.
add_executable(bench_optimizer ${CMAKE_CURRENT_LIST_DIR}/bench_optimizer.cpp
                               ${CMAKE_SOURCE_DIR}/tests/optimizer/test_problems.cpp)
target_link_libraries(bench_optimizer PRIVATE aakd_optimizer benchmark::benchmark)
