# phri::identification — Ceres output-error fits over the core model. internal/ is the private
# core the robot and the person fits share (least squares, uncertainty, fit statistics).
file(GLOB_RECURSE PHRI_ID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/phri/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
add_library(phri_identification ${PHRI_ID_SOURCES})
add_library(phri::identification ALIAS phri_identification)
set_target_properties(phri_identification PROPERTIES EXPORT_NAME identification)
target_include_directories(phri_identification PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(phri_identification PUBLIC phri_core PRIVATE Ceres::ceres
                      nlohmann_json::nlohmann_json yaml-cpp)
target_compile_options(phri_identification PRIVATE ${PHRI_WARNINGS})
