# The libFuzzer targets, one per parser of outside input, included by the top-level
# CMakeLists.txt when VTOL_FUZZ is on. Needs a compiler with -fsanitize=fuzzer (clang);
# tools/fuzz.sh configures, builds and runs them all:
#   CXX=clang++ CC=clang cmake -S . -B build-fuzz -DVTOL_FUZZ=ON -DVTOL_BUILD_BENCH=OFF
#   cmake --build build-fuzz --target fuzz_targets
#
# The module libraries are compiled with libFuzzer's coverage instrumentation and ASan + UBSan
# (the parsers live there, so their branches guide the search and their memory is checked);
# anything linking them gets the sanitizer runtimes. Each target is one vtol_fuzz_target() line
# below: build-fuzz/<name> from one source beside the feature's tests, linking the modules it
# needs. Its seed corpus is tests/fuzz/corpus/<name>/, its dictionary tests/fuzz/<name>.dict
# (when there is one); build-fuzz/fuzz_targets.txt lists the names for tools/fuzz.sh.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=fuzzer")
check_cxx_source_compiles(
  "#include <cstddef>
   #include <cstdint>
   extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }"
  VTOL_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)

if(NOT VTOL_HAVE_LIBFUZZER)
  message(WARNING "VTOL_FUZZ: ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} cannot build "
                  "with -fsanitize=fuzzer, so there are no fuzz targets; configure with "
                  "CXX=clang++ CC=clang")
  return()
endif()

set(VTOL_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer)
foreach(module ${VTOL_MODULES})
  target_compile_options(vtol_${module} PRIVATE ${VTOL_FUZZ_SANITIZE} -fsanitize=fuzzer-no-link)
  target_link_options(vtol_${module} INTERFACE -fsanitize=address,undefined)
endforeach()

set(VTOL_FUZZ_TARGETS "")
function(vtol_fuzz_target name source)
  add_executable(${name} ${CMAKE_SOURCE_DIR}/${source})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${VTOL_FUZZ_SANITIZE} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  list(APPEND VTOL_FUZZ_TARGETS ${name})
  set(VTOL_FUZZ_TARGETS ${VTOL_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

# name                       source                                 modules
vtol_fuzz_target(mavlink_parser_fuzz tests/link/parser_fuzz_main.cpp vtol_link)
vtol_fuzz_target(tlog_fuzz tests/link/tlog_fuzz.cpp vtol_link)
vtol_fuzz_target(config_xml_fuzz tests/config/xml_fuzz.cpp vtol_sim)
vtol_fuzz_target(flight_meta_fuzz tests/record/flight_meta_fuzz.cpp vtol_record)
vtol_fuzz_target(frames_csv_fuzz tests/hal/frames_csv_fuzz.cpp vtol_hal)
vtol_fuzz_target(adc_csv_fuzz tests/hal/adc_csv_fuzz.cpp vtol_hal)
vtol_fuzz_target(rangefinder_csv_fuzz tests/hal/rangefinder_csv_fuzz.cpp vtol_hal)
vtol_fuzz_target(mission_csv_fuzz tests/flight/mission_csv_fuzz.cpp vtol_flight)
vtol_fuzz_target(ply_fuzz tests/terrain/ply_fuzz.cpp vtol_terrain)
vtol_fuzz_target(trajectory_fuzz tests/evaluate/trajectory_fuzz.cpp vtol_evaluate)

add_custom_target(fuzz_targets DEPENDS ${VTOL_FUZZ_TARGETS})
list(JOIN VTOL_FUZZ_TARGETS "\n" VTOL_FUZZ_TARGET_LINES)
file(WRITE ${CMAKE_BINARY_DIR}/fuzz_targets.txt "${VTOL_FUZZ_TARGET_LINES}\n")
