cmake_minimum_required(VERSION 3.22)
project(phri VERSION 0.1.0 LANGUAGES CXX)

# Build configuration ---------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PHRI_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PHRI_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PHRI_WERROR "Treat warnings as errors" OFF)
option(PHRI_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PHRI_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; see fuzz/run.sh)" OFF)
option(PHRI_WITH_PYTHON
       "Build the Python module phri when pybind11, Python 3 and NumPy are found (python/)" ON)

set(PHRI_WARNINGS -Wall -Wextra -Wpedantic -Wshadow)
# GCC 12's -Wrestrict fires on std::string concatenation inside libstdc++ (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND PHRI_WARNINGS -Wno-restrict)
endif()
if(PHRI_WERROR)
  list(APPEND PHRI_WARNINGS -Werror)
endif()
if(PHRI_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PHRI_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "PHRI_BUILD_FUZZERS needs clang (CXX=clang++); fuzzers not built")
  set(PHRI_BUILD_FUZZERS OFF)
endif()
if(PHRI_BUILD_FUZZERS)
  # Coverage instrumentation for everything (phri_core included); any sanitizer report aborts.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# Dependencies (see docs/dependencies.md for why each one) -----------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(PhriSundials)  # PHRI_SUNDIALS=bundled|system: target phri_sundials
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)
# ROS 2 bags: SQLite storage, MCAP chunk compression (zstd, lz4), CDR messages (Fast CDR).
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(fastcdr REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# MPI (Open MPI on Debian): `mpirun -np N phri tune|certify` shares each bank evaluation's runs
# over the ranks (tuning/phri/tuning/distributed.h, docs/cluster.md). On when MPI is found.
if(NOT DEFINED PHRI_WITH_MPI OR PHRI_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
option(PHRI_WITH_MPI "Distribute tuning and certification runs over MPI ranks" ${MPI_CXX_FOUND})
if(PHRI_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "PHRI_WITH_MPI=ON but no MPI for C++ was found (libopenmpi-dev)")
endif()
message(STATUS "phri: MPI ${PHRI_WITH_MPI}")

# Version (configure time) and git commit (stamped at every build by cmake/git_commit.cmake,
# compiled into phri_core), baked into the binary for manifests and reports.
configure_file(cmake/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/phri/version.h @ONLY)

set(PHRI_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(src)
add_subdirectory(identification)
add_subdirectory(tuning)
add_subdirectory(cli)

if(PHRI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PHRI_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(PHRI_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(PHRI_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Installable CMake package: find_package(phri) gives phri::core, phri::identification,
# phri::tuning. ----------------------------------------------------------------------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS phri_core phri_sundials phri_identification phri_tuning EXPORT phriTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS phri RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir src identification tuning)
  install(DIRECTORY ${dir}/phri DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/phri/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/phri)
install(DIRECTORY share/ DESTINATION ${CMAKE_INSTALL_DATADIR}/phri OPTIONAL)
# The bundled SUNDIALS (static, with its headers and CMake package) goes with phri, so that a
# find_package(phri) user compiles against the same headers and links the same library.
if(PHRI_SUNDIALS_USED STREQUAL "bundled")
  install(DIRECTORY ${PHRI_SUNDIALS_BUNDLED_PREFIX}/
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/phri/sundials USE_SOURCE_PERMISSIONS)
endif()
install(EXPORT phriTargets NAMESPACE phri:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/phri)
configure_package_config_file(cmake/phriConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/phriConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/phri)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/phriConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/phriConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/phriConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/phri)
