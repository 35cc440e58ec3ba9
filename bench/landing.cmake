# bench_landing: the landing controller's online parts: one WBIC tick (model terms, both prioritisation stages, QP,
# inverse dynamics) and one landing-MPC solve (build + condensed QP), on the MIT Humanoid at a touchdown state.
add_executable(bench_landing ${CMAKE_CURRENT_LIST_DIR}/bench_landing.cpp)
target_link_libraries(bench_landing PRIVATE aakd_executor benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(bench_landing PRIVATE AAKD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
