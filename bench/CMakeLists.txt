# One Google Benchmark executable per area; each area adds its own below.
find_package(mujoco 2.2 QUIET)
file(GLOB AAKD_BENCH_FILES ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${AAKD_BENCH_FILES})
  include(${f})
endforeach()
