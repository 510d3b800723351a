# phri::tuning — NLopt search over closed-loop simulations.
file(GLOB_RECURSE PHRI_TUNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/phri/*.cc)
add_library(phri_tuning ${PHRI_TUNING_SOURCES})
add_library(phri::tuning ALIAS phri_tuning)
set_target_properties(phri_tuning PROPERTIES EXPORT_NAME tuning)
target_include_directories(phri_tuning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(phri_tuning PUBLIC phri_core PRIVATE NLopt::nlopt
                      nlohmann_json::nlohmann_json yaml-cpp Threads::Threads)
target_compile_options(phri_tuning PRIVATE ${PHRI_WARNINGS})
# The MPI executor (distributed.h), outside phri/ so that the glob above leaves it out.
if(PHRI_WITH_MPI)
  target_sources(phri_tuning PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_executor.cc)
  target_compile_definitions(phri_tuning PRIVATE PHRI_WITH_MPI=1 OMPI_SKIP_MPICXX=1
                             MPICH_SKIP_MPICXX=1)
  target_link_libraries(phri_tuning PRIVATE MPI::MPI_CXX)
endif()
