# Which SUNDIALS phri links (docs/dependencies.md, "SUNDIALS: the packaging problem"):
#   PHRI_SUNDIALS=bundled  the optimised static copy that scripts/build-sundials builds from
#                          Debian's source package (same version, Debian's patches, -O2)
#   PHRI_SUNDIALS=system   Debian's libsundials-dev (its CVODES is built without optimisation)
#   empty (default)        bundled if the copy is built, or fetched and can be built now
#                          (no network at configure time); otherwise system, with a message
# Defines the target phri_sundials (exported as phri::sundials) that phri_core links, and
# PHRI_SUNDIALS_USED / PHRI_SUNDIALS_BUNDLED_PREFIX for the install rules and phriConfig.cmake.
set(PHRI_SUNDIALS "" CACHE STRING "SUNDIALS to link: bundled, system, or empty for automatic")
set_property(CACHE PHRI_SUNDIALS PROPERTY STRINGS "" bundled system)
if(NOT PHRI_SUNDIALS MATCHES "^(|bundled|system)$")
  message(FATAL_ERROR "PHRI_SUNDIALS must be 'bundled', 'system' or empty, not '${PHRI_SUNDIALS}'")
endif()

set(_phri_sundials_script ${CMAKE_CURRENT_SOURCE_DIR}/scripts/build-sundials)
set(_phri_sundials_status missing)
set(_phri_sundials_prefix "")
if(NOT PHRI_SUNDIALS STREQUAL "system")
  execute_process(COMMAND ${_phri_sundials_script} prefix OUTPUT_VARIABLE _phri_sundials_prefix
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${_phri_sundials_script} status OUTPUT_VARIABLE _phri_sundials_status
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_phri_sundials_status STREQUAL "fetched")
    message(STATUS "phri: building the optimised SUNDIALS from the fetched Debian source "
                   "(once per machine, about a minute)")
    execute_process(COMMAND ${_phri_sundials_script} build)
    execute_process(COMMAND ${_phri_sundials_script} status
                    OUTPUT_VARIABLE _phri_sundials_status OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
endif()

set(_phri_sundials_why "Debian's libsundials_cvodes is compiled without optimisation (its "
    "debian/rules sets CMAKE_C_FLAGS=-fcommon, which replaces -O2), so identification and "
    "simulation are slower (docs/performance.md). 'scripts/build-sundials' (or "
    "'scripts/phri-setup') fetches Debian's source package and builds an optimised copy, which "
    "the next configure uses.")
if(PHRI_SUNDIALS STREQUAL "system")
  set(PHRI_SUNDIALS_USED system)
elseif(_phri_sundials_status STREQUAL "built")
  set(PHRI_SUNDIALS_USED bundled)
elseif(PHRI_SUNDIALS STREQUAL "bundled")
  message(FATAL_ERROR "PHRI_SUNDIALS=bundled but no optimised SUNDIALS is built in "
                      "${_phri_sundials_prefix}: run scripts/build-sundials (it needs the network "
                      "for apt-get source) or configure with -DPHRI_SUNDIALS=system")
else()
  set(PHRI_SUNDIALS_USED system)
endif()

if(PHRI_SUNDIALS_USED STREQUAL "bundled")
  find_package(SUNDIALS 6.4.1 EXACT REQUIRED CONFIG
               PATHS ${_phri_sundials_prefix} NO_DEFAULT_PATH)
  set(PHRI_SUNDIALS_BUNDLED_PREFIX ${_phri_sundials_prefix})
  set(_phri_sundials_libs SUNDIALS::cvodes_static SUNDIALS::nvecserial_static)
  message(STATUS "phri: SUNDIALS ${SUNDIALS_VERSION} bundled (optimised, static) from "
                 "${_phri_sundials_prefix}")
else()
  find_package(SUNDIALS 6 REQUIRED)
  set(PHRI_SUNDIALS_BUNDLED_PREFIX "")
  set(_phri_sundials_libs SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared)
  if(PHRI_SUNDIALS STREQUAL "system")
    message(STATUS "phri: SUNDIALS ${SUNDIALS_VERSION} from the system (PHRI_SUNDIALS=system)")
  else()
    string(CONCAT _msg "phri: using the system's SUNDIALS ${SUNDIALS_VERSION}, not an optimised "
                       "copy (none built in ${_phri_sundials_prefix}). " ${_phri_sundials_why})
    message(WARNING "${_msg}")
  endif()
endif()

# One target for the choice, so that phri_core and find_package(phri) users link the same one.
add_library(phri_sundials INTERFACE)
add_library(phri::sundials ALIAS phri_sundials)
set_target_properties(phri_sundials PROPERTIES EXPORT_NAME sundials)
target_link_libraries(phri_sundials INTERFACE ${_phri_sundials_libs})
