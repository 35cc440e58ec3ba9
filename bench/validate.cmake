# bench_validate: `aakd validate`'s library call on a 35-knot plan (target: a few ms) and a 5 s, 1 kHz log (target:
# well under a second).
add_executable(bench_validate ${CMAKE_CURRENT_LIST_DIR}/bench_validate.cpp)
target_link_libraries(bench_validate PRIVATE aakd_validate benchmark::benchmark)
target_compile_definitions(bench_validate PRIVATE AAKD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
