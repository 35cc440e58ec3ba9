# bench_planner: one evaluation of the KD/AAKD NLP's derivatives (Jacobian, exact Hessian of the Lagrangian) for the
# shipped front flip: where a planner iteration's own time goes (the rest is Ipopt + MUMPS).
add_executable(bench_planner ${CMAKE_CURRENT_LIST_DIR}/bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE aakd_problems benchmark::benchmark)
target_compile_definitions(bench_planner PRIVATE AAKD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
