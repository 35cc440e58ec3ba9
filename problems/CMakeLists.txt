file(GLOB_RECURSE AAKD_PROBLEMS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(aakd_problems ${AAKD_PROBLEMS_SOURCES})
target_link_libraries(aakd_problems PUBLIC aakd_models aakd_optimizer aakd_trajectories Ceres::ceres)
