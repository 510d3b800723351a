# phri::core — model equations, runtime controller, configuration, dataset I/O, simulator.
# Eigen + SUNDIALS + small I/O libraries only: no Ceres, no NLopt.
file(GLOB_RECURSE PHRI_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/phri/*.cc)
set(PHRI_GIT_COMMIT_SOURCE ${CMAKE_BINARY_DIR}/generated/phri/git_commit.cc)
add_custom_target(phri_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PHRI_SOURCE_DIR} -DOUTPUT=${PHRI_GIT_COMMIT_SOURCE}
          -P ${PHRI_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${PHRI_GIT_COMMIT_SOURCE}
  COMMENT "Stamping the git commit"
  VERBATIM)
add_library(phri_core ${PHRI_CORE_SOURCES} ${PHRI_GIT_COMMIT_SOURCE})
add_dependencies(phri_core phri_git_commit)
add_library(phri::core ALIAS phri_core)
set_target_properties(phri_core PROPERTIES EXPORT_NAME core OUTPUT_NAME phri_core)
target_include_directories(phri_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(phri_core
  PUBLIC Eigen3::Eigen phri_sundials
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json PkgConfig::MATIO ZLIB::ZLIB
          PkgConfig::SQLITE3 PkgConfig::ZSTD PkgConfig::LZ4 fastcdr Threads::Threads)
target_compile_options(phri_core PRIVATE ${PHRI_WARNINGS})
# The collision monitor's culling loops select with floating-point comparisons that GCC
# vectorises only when it may assume no floating-point traps; phri enables none and reads no
# exception flags, and the values computed are the same.
set_source_files_properties(phri/control/collision_monitor.cc PROPERTIES
  COMPILE_OPTIONS -fno-trapping-math)
target_compile_definitions(phri_core PRIVATE PHRI_SHARE_DIR="${PHRI_SOURCE_DIR}/share")
