cmake_minimum_required(VERSION 3.25)
project(vtolpilot VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(VTOL_WERROR "Treat warnings as errors (on in CI)" OFF)
option(VTOL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VTOL_BUILD_TESTS "Build the tests" ON)
option(VTOL_BUILD_BENCH "Build the benchmarks" ON)
option(VTOL_FUZZ "Build the libFuzzer targets of the input parsers (needs clang)" OFF)

add_compile_options(-Wall -Wextra)
if(VTOL_WERROR)
  add_compile_options(-Werror)
endif()
if(VTOL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video calib3d)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
pkg_check_modules(LIBSERIAL REQUIRED IMPORTED_TARGET libserial)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_library(I2C_LIBRARY NAMES i2c REQUIRED)
find_package(Threads REQUIRED)
# The terrain map's k-d tree (header-only; a cross build finds it in its target tree).
find_package(nanoflann REQUIRED)

# Version facts baked into `vtolpilot version`.
execute_process(COMMAND git describe --always --dirty --abbrev=12
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE VTOL_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT VTOL_GIT_REVISION)
  set(VTOL_GIT_REVISION "unknown")
endif()
configure_file(src/core/build_info.cpp.in ${CMAKE_BINARY_DIR}/generated/build_info.cpp @ONLY)

# One static library per module (src/<module>/*.cpp), each linking only the modules
# cmake/modules.cmake allows it; the include check runs before any of them compiles.
include(cmake/modules.cmake)
file(GLOB_RECURSE VTOL_ALL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp
  ${CMAKE_SOURCE_DIR}/src/*.in ${CMAKE_SOURCE_DIR}/include/vtolpilot/*.hpp)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/module_check.stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DSTAMP=${CMAKE_BINARY_DIR}/module_check.stamp -P ${CMAKE_SOURCE_DIR}/cmake/check_modules.cmake
  DEPENDS ${VTOL_ALL_SOURCES} ${CMAKE_SOURCE_DIR}/cmake/modules.cmake
    ${CMAKE_SOURCE_DIR}/cmake/check_modules.cmake
  COMMENT "Checking the module graph (cmake/modules.cmake)" VERBATIM)
add_custom_target(vtol_module_check DEPENDS ${CMAKE_BINARY_DIR}/module_check.stamp)

# What each module links from outside, beyond the modules below it.
set(VTOL_MODULE_LIBS_core Eigen3::Eigen Threads::Threads)
set(VTOL_MODULE_LIBS_config PkgConfig::TINYXML2)
set(VTOL_MODULE_LIBS_hal opencv_core opencv_imgcodecs opencv_videoio PkgConfig::LIBSERIAL
  ${I2C_LIBRARY} Threads::Threads)
set(VTOL_MODULE_LIBS_vision opencv_core opencv_imgproc opencv_video opencv_calib3d)
set(VTOL_MODULE_LIBS_terrain nanoflann::nanoflann)
set(VTOL_MODULE_LIBS_evaluate opencv_core opencv_imgcodecs opencv_imgproc)
set(VTOL_MODULE_LIBS_record opencv_imgcodecs)
set(VTOL_MODULE_LIBS_loop opencv_core PkgConfig::SYSTEMD)
set(VTOL_MODULE_LIBS_sim opencv_core opencv_imgcodecs opencv_imgproc)
set(VTOL_MODULE_LIBS_app opencv_core opencv_imgcodecs opencv_imgproc opencv_videoio)

foreach(module ${VTOL_MODULES})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${module}/*.cpp)
  if(module STREQUAL core)
    list(APPEND sources ${CMAKE_BINARY_DIR}/generated/build_info.cpp)
  endif()
  add_library(vtol_${module} STATIC ${sources})
  add_dependencies(vtol_${module} vtol_module_check)
  target_include_directories(vtol_${module} PUBLIC ${CMAKE_SOURCE_DIR}/include)
  target_include_directories(vtol_${module} SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  foreach(dep ${VTOL_MODULE_DEPS_${module}})
    target_link_libraries(vtol_${module} PUBLIC vtol_${dep})
  endforeach()
  target_link_libraries(vtol_${module} PUBLIC ${VTOL_MODULE_LIBS_${module}})
endforeach()
# Everything, for the binary, the tests and the benchmarks.
add_library(vtolpilot_core INTERFACE)
target_link_libraries(vtolpilot_core INTERFACE vtol_app)

add_executable(vtolpilot src/main.cpp)
target_link_libraries(vtolpilot PRIVATE vtolpilot_core)
# The binary lands at build/vtolpilot whatever the generator.
set_target_properties(vtolpilot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

install(TARGETS vtolpilot RUNTIME DESTINATION bin)
install(DIRECTORY config/ DESTINATION share/vtolpilot/config)
install(FILES systemd/vtolpilot.service DESTINATION lib/systemd/system)
install(FILES systemd/vtolpilot.sysusers DESTINATION lib/sysusers.d RENAME vtolpilot.conf)
install(FILES systemd/60-vtolpilot.rules DESTINATION lib/udev/rules.d)

if(VTOL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VTOL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VTOL_FUZZ)
  include(tests/fuzz/fuzz.cmake)
endif()

# Developer tool: the raw sensor streams of a scripted descent (tools/make-sample-flight.sh).
add_executable(synth-flight tools/synth_flight.cpp)
target_link_libraries(synth-flight PRIVATE vtolpilot_core)
set_target_properties(synth-flight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
