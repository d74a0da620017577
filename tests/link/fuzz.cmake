# The libFuzzer target for the MAVLink parser, included by the top-level CMakeLists.txt when
# VTOL_FUZZ is on: build/<dir>/mavlink_parser_fuzz, the parser and tests/link/parser_fuzz.hpp
# under libFuzzer, ASan and UBSan. Needs a compiler with -fsanitize=fuzzer (clang):
#   CXX=clang++ CC=clang cmake -S . -B build-fuzz -DVTOL_FUZZ=ON -DVTOL_BUILD_BENCH=OFF
#   cmake --build build-fuzz --target mavlink_parser_fuzz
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

if(VTOL_HAVE_LIBFUZZER)
  add_executable(mavlink_parser_fuzz ${CMAKE_SOURCE_DIR}/tests/link/parser_fuzz_main.cpp
                                     ${CMAKE_SOURCE_DIR}/src/link/mavlink_frame.cpp
                                     ${CMAKE_SOURCE_DIR}/src/link/mavlink_parser.cpp
                                     ${CMAKE_SOURCE_DIR}/src/link/mavlink_messages.cpp)
  target_include_directories(mavlink_parser_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/include
                                                         ${CMAKE_SOURCE_DIR}/tests)
  target_compile_options(mavlink_parser_fuzz PRIVATE
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(mavlink_parser_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(mavlink_parser_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
else()
  message(WARNING "VTOL_FUZZ: ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} cannot build "
                  "with -fsanitize=fuzzer, so there is no mavlink_parser_fuzz target; configure "
                  "with CXX=clang++")
endif()
