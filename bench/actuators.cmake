# bench_actuators: the Ceres fit of a 100k-sample synthetic dyno log (target < 1 s), plus the envelope queries the
# planner and simulator make per joint and step.
add_executable(bench_actuators ${CMAKE_CURRENT_LIST_DIR}/bench_actuators.cpp)
target_link_libraries(bench_actuators PRIVATE aakd_models benchmark::benchmark)
target_compile_definitions(bench_actuators PRIVATE AAKD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
