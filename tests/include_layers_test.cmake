# Checks that every `#include "phri/<folder>/..."` in src/phri/<folder>/ names a folder that
# docs/architecture.md ("Layers") lets it depend on, so that the dependencies between the folders
# of phri::core run one way. Run by ctest (IncludeLayers):
#   cmake -DSOURCE_DIR=<repository> -P tests/include_layers_test.cmake
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "pass -DSOURCE_DIR=<repository>")
endif()

# Each folder and the folders it may include from (itself always). Lower layers first.
set(allowed_util "")
set(allowed_model util)
set(allowed_config model util)
set(allowed_io config model util)
set(allowed_world model util)
set(allowed_control config model util world)
set(allowed_sim control config model util world)
set(allowed_synthetic io model sim util)

file(GLOB folders RELATIVE ${SOURCE_DIR}/src/phri ${SOURCE_DIR}/src/phri/*)
set(problems "")
foreach(folder ${folders})
  if(NOT IS_DIRECTORY ${SOURCE_DIR}/src/phri/${folder})
    continue()
  endif()
  if(NOT DEFINED allowed_${folder})
    string(APPEND problems
           "  src/phri/${folder}/ has no entry in tests/include_layers_test.cmake (and the "
           "layer table of docs/architecture.md)\n")
    continue()
  endif()
  file(GLOB_RECURSE files ${SOURCE_DIR}/src/phri/${folder}/*.h ${SOURCE_DIR}/src/phri/${folder}/*.cc)
  foreach(file ${files})
    file(STRINGS ${file} includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"phri/")
    foreach(line ${includes})
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"phri/([^/\"]+)/.*$" "\\1" target "${line}")
      if(target STREQUAL line OR target STREQUAL folder)
        continue()  # phri/version.h and the like, or the folder itself
      endif()
      list(FIND allowed_${folder} ${target} index)
      if(index EQUAL -1)
        file(RELATIVE_PATH relative ${SOURCE_DIR} ${file})
        string(STRIP "${line}" line)
        string(APPEND problems "  ${relative}: ${line} (${folder}/ may include from: "
                               "${allowed_${folder}})\n")
      endif()
    endforeach()
  endforeach()
endforeach()

if(problems)
  message(FATAL_ERROR "include layers broken:\n${problems}")
endif()
message(STATUS "include layers: every folder of src/phri includes only from the layers below it")
