# bench_qp: the online QP solvers (WBIC-sized dense QP, condensed landing-MPC QP, and the sparse-KKT alternative).
add_executable(bench_qp ${CMAKE_CURRENT_LIST_DIR}/bench_qp.cpp)
target_link_libraries(bench_qp PRIVATE aakd_optimizer benchmark::benchmark benchmark::benchmark_main)
