# aakd_test(NAME SOURCES a.cpp b.cpp LIBS aakd_models ... [LABELS unit|e2e|oracle])
# One GoogleTest executable per call, registered with ctest through gtest_discover_tests.
include(GoogleTest)
function(aakd_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  # While several people work in one tree, a test whose file is not written yet must not break everyone's
  # configure; in CI (CI=true) a missing file is an error.
  foreach(src ${T_SOURCES})
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src} AND NOT IS_ABSOLUTE ${src})
      if(DEFINED ENV{CI})
        message(FATAL_ERROR "test ${name}: missing source ${src}")
      endif()
      message(WARNING "skipping test ${name}: missing source ${src}")
      return()
    endif()
  endforeach()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE AAKD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             AAKD_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
  set_property(GLOBAL APPEND PROPERTY AAKD_TEST_TARGETS ${name})
endfunction()

# MuJoCo is a test-only oracle for the dynamics.
find_package(mujoco 2.2 QUIET)

# AAKD_TEST_AREAS (a ;-list of tests/ subfolders) restricts the build to some areas, e.g. for the sanitizer pass.
set(AAKD_TEST_AREAS "" CACHE STRING "tests/ subfolders to build (empty: all)")
if(AAKD_TEST_AREAS)
  set(aakd_areas ${AAKD_TEST_AREAS})
else()
  file(GLOB aakd_areas LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
endif()
foreach(area ${aakd_areas})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# `aakd_tests` builds every test executable (and only what they need).
get_property(aakd_test_targets GLOBAL PROPERTY AAKD_TEST_TARGETS)
add_custom_target(aakd_tests DEPENDS ${aakd_test_targets})
