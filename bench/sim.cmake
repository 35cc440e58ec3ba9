# bench_sim: simulator steps per second on the shipped humanoid, standing (foot contacts active) and in flight,
# beside MuJoCo 2.2.2's mj_step on the same URDF in the same binary when MuJoCo is installed (docs/simulator.md).
add_executable(bench_sim ${CMAKE_CURRENT_LIST_DIR}/bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE aakd_executor benchmark::benchmark)
target_compile_definitions(bench_sim PRIVATE AAKD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TARGET mujoco::mujoco)
  target_sources(bench_sim PRIVATE ${CMAKE_SOURCE_DIR}/tests/support/mujoco_model.cpp)
  target_link_libraries(bench_sim PRIVATE mujoco::mujoco)
  target_compile_definitions(bench_sim PRIVATE AAKD_BENCH_WITH_MUJOCO=1)
endif()
