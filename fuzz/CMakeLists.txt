# libFuzzer targets: built only with -DPHRI_BUILD_FUZZERS=ON and clang, where the root
# CMakeLists.txt compiles everything with -fsanitize=fuzzer-no-link,address,undefined so that
# phri_core is instrumented for coverage. fuzz/run.sh builds and runs them; docs/reliability.md.
set(PHRI_FUZZERS
  dataset_csv_fuzzer
  dataset_mat_fuzzer
  config_yaml_fuzzer
  config_json_fuzzer
  scenario_yaml_fuzzer
  controller_fuzzer
  bag_mcap_fuzzer)

add_custom_target(phri_fuzzers)
foreach(name ${PHRI_FUZZERS})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE phri_core)
  target_compile_options(${name} PRIVATE ${PHRI_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(phri_fuzzers ${name})
endforeach()
