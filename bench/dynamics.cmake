# bench_dynamics: our rigid-body algorithms on the shipped humanoid, with MuJoCo 2.2.2's equivalents on the same
# model in the same binary when MuJoCo is installed (docs/benchmarks.md, "Dynamics").
add_executable(bench_dynamics ${CMAKE_CURRENT_LIST_DIR}/bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE aakd_models benchmark::benchmark)
target_compile_definitions(bench_dynamics PRIVATE AAKD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET mujoco::mujoco)
  target_sources(bench_dynamics PRIVATE ${CMAKE_SOURCE_DIR}/tests/support/mujoco_model.cpp)
  target_link_libraries(bench_dynamics PRIVATE mujoco::mujoco)
  target_compile_definitions(bench_dynamics PRIVATE AAKD_BENCH_WITH_MUJOCO=1)
endif()
