# One test binary per module folder (tests/<module>/*_test.cpp), each test registered with ctest
# and labelled with its module.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(vtolpilot_test_support STATIC support/test_support.cpp)
target_include_directories(vtolpilot_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vtolpilot_test_support PUBLIC vtolpilot_core)
# In a cross build, tests that start the vtolpilot binary start it through the emulator ctest
# runs the test binaries with (qemu-user); empty in a native build.
set(VTOL_BINARY_LAUNCHER "")
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " VTOL_BINARY_LAUNCHER)
endif()
target_compile_definitions(vtolpilot_test_support PRIVATE
  VTOL_BINARY_LAUNCHER="${VTOL_BINARY_LAUNCHER}"
  VTOL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  VTOL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  VTOL_BINARY="$<TARGET_FILE:vtolpilot>")

# tests/px4 flies against the real PX4 SITL: registered only when the package is there (it is in
# CI), alone (each run is real time: PX4 and the daemon want the cores).
set(VTOL_PX4_SITL_DIR "${CMAKE_SOURCE_DIR}/../shared/px4-sitl" CACHE PATH "PX4 SITL package")
get_filename_component(VTOL_PX4_SITL_DIR "${VTOL_PX4_SITL_DIR}" ABSOLUTE)
set(VTOL_WITH_PX4_SITL OFF)
if(EXISTS "${VTOL_PX4_SITL_DIR}/bin/px4")
  set(VTOL_WITH_PX4_SITL ON)
endif()
message(STATUS "PX4 SITL tests (label px4): ${VTOL_WITH_PX4_SITL} (${VTOL_PX4_SITL_DIR})")

file(GLOB VTOL_TEST_MODULES LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${VTOL_TEST_MODULES})
  if(dir MATCHES "/px4$" AND NOT VTOL_WITH_PX4_SITL)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND NOT dir MATCHES "/(data|support)$")
    get_filename_component(module ${dir} NAME)
    file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
    if(sources)
      add_executable(test_${module} ${sources})
      target_link_libraries(test_${module} PRIVATE vtolpilot_test_support GTest::gtest_main GTest::gmock)
      add_dependencies(test_${module} vtolpilot)
      if(module STREQUAL "px4")
        target_compile_definitions(test_px4 PRIVATE VTOL_PX4_SITL_DIR="${VTOL_PX4_SITL_DIR}")
        gtest_discover_tests(test_${module} TEST_PREFIX "${module}." DISCOVERY_TIMEOUT 60
          NO_PRETTY_VALUES PROPERTIES LABELS ${module} RUN_SERIAL TRUE TIMEOUT 400)
      else()
        gtest_discover_tests(test_${module} TEST_PREFIX "${module}." DISCOVERY_TIMEOUT 60
          NO_PRETTY_VALUES PROPERTIES LABELS ${module})
      endif()
    endif()
  endif()
endforeach()

# The module graph (cmake/modules.cmake): it holds on this tree, and the check does fail on an
# upward include (a fixture tree whose core includes loop).
add_test(NAME arch.ModuleGraphHoldsOnThisTree
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -P ${CMAKE_SOURCE_DIR}/cmake/check_modules.cmake)
add_test(NAME arch.ModuleGraphRejectsAnUpwardInclude
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/arch/upward_include
    -P ${CMAKE_SOURCE_DIR}/cmake/check_modules.cmake)
set_tests_properties(arch.ModuleGraphRejectsAnUpwardInclude PROPERTIES
  PASS_REGULAR_EXPRESSION "src/core/clock.cpp: module 'core' may not include 'loop'")
set_tests_properties(arch.ModuleGraphHoldsOnThisTree arch.ModuleGraphRejectsAnUpwardInclude
  PROPERTIES LABELS arch)
