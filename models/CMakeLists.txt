file(GLOB_RECURSE AAKD_MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(aakd_models ${AAKD_MODELS_SOURCES})
target_link_libraries(aakd_models PUBLIC Eigen3::Eigen yaml-cpp urdfdom::urdfdom_model Ceres::ceres fmt::fmt)
