cmake_minimum_required(VERSION 3.22)
project(aakd VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(AAKD_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(AAKD_BUILD_TESTS "Build the tests" ON)
option(AAKD_BUILD_BENCH "Build the benchmarks" ON)
option(AAKD_WERROR "Treat warnings as errors" OFF)

option(AAKD_NATIVE "Compile for this machine's CPU (-march=native): Eigen's AVX paths halve the planner's time" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(AAKD_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native AAKD_HAS_MARCH_NATIVE)
  if(AAKD_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
    # GCC 12 reports Eigen 3.4's AVX loads and stores, inlined from its intrinsics headers, as out of bounds or
    # uninitialised (false positives: the generic build of the same code is clean and ASan passes it).
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      add_compile_options(-Wno-array-bounds -Wno-maybe-uninitialized)
    endif()
  endif()
endif()
if(AAKD_WERROR)
  add_compile_options(-Werror)
endif()
if(AAKD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies: Debian 12 packages only (see scripts/setup.sh and ../shared/reference/build-notes.md).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
# BLAS: the generic libblas and liblapack, which Debian's alternatives resolve to the BLAS installed: OpenBLAS
# (scripts/setup.sh), whose kernels for this CPU make a front-flip solve 10 % faster than ATLAS's generic build
# (docs/benchmarks.md). Debian built Ceres against ATLAS: its target and its SuiteSparse search name ATLAS's own
# libraries, which, linked first, would decide every BLAS call of the process, MUMPS's included.
set(BLA_VENDOR Generic)
find_package(Ceres 2.1 REQUIRED)
get_target_property(AAKD_CERES_LIBS Ceres::ceres INTERFACE_LINK_LIBRARIES)
list(FILTER AAKD_CERES_LIBS EXCLUDE REGEX "/lib(f77blas|atlas)\\.so$")
set_target_properties(Ceres::ceres PROPERTIES INTERFACE_LINK_LIBRARIES "${AAKD_CERES_LIBS}")
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(Threads REQUIRED)

# Every folder is one library target; dependencies point down DESIGN.md's table only.
include_directories(${CMAKE_SOURCE_DIR})
set(AAKD_VERSION_STRING ${PROJECT_VERSION})

foreach(room models trajectories optimizer problems validate executor cli)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()

if(AAKD_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AAKD_BUILD_BENCH AND NOT AAKD_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
