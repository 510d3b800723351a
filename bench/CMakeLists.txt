# Google Benchmark programs (built by default, not run by the tests): docs/performance.md.
find_package(benchmark REQUIRED)
file(GLOB PHRI_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
add_executable(phri_bench ${PHRI_BENCH_SOURCES})
target_link_libraries(phri_bench PRIVATE phri_core phri_identification phri_tuning
                      benchmark::benchmark benchmark::benchmark_main)
# tests/common/data_dir.h: where the data folder (../shared or $PHRI_DATA_DIR) is.
target_include_directories(phri_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PHRI_SOURCE_DIR}/tests)
target_compile_options(phri_bench PRIVATE ${PHRI_WARNINGS})
target_compile_definitions(phri_bench PRIVATE PHRI_SOURCE_DIR="${PHRI_SOURCE_DIR}"
                           PHRI_SHARED_DIR="${PHRI_SOURCE_DIR}/../shared")
set_target_properties(phri_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
