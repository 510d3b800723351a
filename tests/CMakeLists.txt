# One GoogleTest executable per library keeps link time low on 2 cores.
find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that read the data folder (../shared beside the checkout, or $PHRI_DATA_DIR: see
# tests/common/test_data.h) skip on a clone without it. Where the folder is here at configure
# time, ctest runs them with PHRI_REQUIRE_DATA=1, so that a missing file fails instead of
# skipping.
if(EXISTS ${PHRI_SOURCE_DIR}/../shared/datasets/wall3/IDENTIFICACION_DATOS.mat)
  set(_phri_require_data_default ON)
else()
  set(_phri_require_data_default OFF)
endif()
option(PHRI_TESTS_REQUIRE_DATA "A missing data file fails a test instead of skipping it"
       ${_phri_require_data_default})
if(PHRI_TESTS_REQUIRE_DATA)
  set(PHRI_TEST_ENVIRONMENT PHRI_REQUIRE_DATA=1)
else()
  set(PHRI_TEST_ENVIRONMENT PHRI_REQUIRE_DATA=0)
endif()

function(phri_add_test_suite name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json yaml-cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${PHRI_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    PHRI_SOURCE_DIR="${PHRI_SOURCE_DIR}"
    PHRI_SHARED_DIR="${PHRI_SOURCE_DIR}/../shared"
    PHRI_BINARY="${CMAKE_BINARY_DIR}/bin/phri")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 ENVIRONMENT ${PHRI_TEST_ENVIRONMENT})
endfunction()

phri_add_test_suite(phri_core_tests core phri_core)
phri_add_test_suite(phri_identification_tests identification phri_identification Ceres::ceres)
phri_add_test_suite(phri_tuning_tests tuning phri_tuning)
phri_add_test_suite(phri_cli_tests cli phri_core phri_tuning)
# The readers' memory bounds are measured by replacing malloc, which the sanitizers replace too.
if(NOT PHRI_SANITIZE)
  phri_add_test_suite(phri_memory_tests memory phri_core phri_tuning)
  target_link_libraries(phri_memory_tests PRIVATE PkgConfig::MATIO)
endif()
add_dependencies(phri_cli_tests phri)

# The dataset tests write small .mat files with libmatio and zlib themselves (phri_core links
# them privately).
# The bag tests write MCAP (zstd, lz4) and SQLite bags with CDR payloads themselves.
target_link_libraries(phri_core_tests PRIVATE PkgConfig::MATIO ZLIB::ZLIB PkgConfig::SQLITE3
                      PkgConfig::ZSTD PkgConfig::LZ4 fastcdr)

# Without the data folder, the tests that read it skip with a message (they do not fail).
function(phri_add_data_skip_test name target filter)
  add_test(NAME DataTestsSkipWithoutDataFolder.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/data_skip_test.sh $<TARGET_FILE:${target}>
                   "${filter}" IDENTIFICACION_DATOS.mat)
endfunction()
phri_add_data_skip_test(Core phri_core_tests
                        "DatasetMat.*Wall3*:DatasetMatLayout.RealWall3LogPasses:RealBags.*")
phri_add_data_skip_test(Identification phri_identification_tests
                        "RobotIdentificationTest.Wall3BeatsPublishedParameters")
if(NOT PHRI_SANITIZE)
  phri_add_data_skip_test(Memory phri_memory_tests
                          "ReaderMemory.MatDatasetsOfTheDataFolderWithinBound")
endif()

# The folders of src/phri include only from the layers below them (docs/architecture.md,
# "Layers"): model/ from nothing but util/. The second test checks that the check catches a
# model/ header including config/ (a fixture tree under tests/data/layers/).
add_test(NAME IncludeLayers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PHRI_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/include_layers_test.cmake)
add_test(NAME IncludeLayersCatchesAModelHeaderIncludingConfig
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/data/layers/model_includes_config
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/include_layers_test.cmake)
set_tests_properties(IncludeLayersCatchesAModelHeaderIncludingConfig PROPERTIES
  PASS_REGULAR_EXPRESSION "src/phri/model/bad\\.h: #include \"phri/config/controller_config\\.h\"")

# find_package(phri) works for a downstream robot program (an installable CMake package).
add_test(NAME InstallAndFindPackage
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR}
                 ${PHRI_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin/phri ${PHRI_SUNDIALS_USED})
set_tests_properties(InstallAndFindPackage PROPERTIES TIMEOUT 300)

# mpirun -np 1, 2, 3 of phri certify and phri tune write the single-process files, and a bad
# input ends every rank with status 2, Ctrl-C on one rank stops all at the same evaluation and
# --resume completes it, an input only one rank cannot read ends the job instead of hanging, a
# local stage with several starts and a DE stage (a generation per batch) write the same files,
# a run that faults on one rank ends the job naming the rank and the run (tests/mpi/mpi_test.sh;
# skipped without PHRI_WITH_MPI).
foreach(mode certify tune tune-starts tune-population bad-input interrupt diverged fault)
  string(REPLACE "-" "_" name ${mode})
  add_test(NAME Mpi.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_test.sh ${mode}
                   $<TARGET_FILE:phri> ${PHRI_WITH_MPI})
  # Open MPI refuses root without the first two; the tests start more ranks than there are
  # cores; the last one is not needed here but is in containers that forbid cross-process
  # memory access (docs/cluster.md).
  set_tests_properties(Mpi.${name} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
endforeach()
