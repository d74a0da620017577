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
option(VTOL_FUZZ "Build the libFuzzer target for the MAVLink parser (needs clang)" OFF)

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

# Version facts baked into `vtolpilot version`.
execute_process(COMMAND git describe --always --dirty --abbrev=12
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE VTOL_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT VTOL_GIT_REVISION)
  set(VTOL_GIT_REVISION "unknown")
endif()
configure_file(src/core/build_info.cpp.in ${CMAKE_BINARY_DIR}/generated/build_info.cpp @ONLY)

file(GLOB_RECURSE VTOL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM VTOL_CORE_SOURCES ${CMAKE_SOURCE_DIR}/src/main.cpp)
add_library(vtolpilot_core STATIC ${VTOL_CORE_SOURCES} ${CMAKE_BINARY_DIR}/generated/build_info.cpp)
target_include_directories(vtolpilot_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(vtolpilot_core PUBLIC
  opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video opencv_calib3d Eigen3::Eigen
  PkgConfig::TINYXML2 PkgConfig::LIBSERIAL PkgConfig::SYSTEMD ${I2C_LIBRARY} Threads::Threads)
target_include_directories(vtolpilot_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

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
  include(tests/link/fuzz.cmake)
endif()

# Developer tool: the raw sensor streams of a scripted descent (tools/make-sample-flight.sh).
add_executable(synth-flight tools/synth_flight.cpp)
target_link_libraries(synth-flight PRIVATE vtolpilot_core)
set_target_properties(synth-flight PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
