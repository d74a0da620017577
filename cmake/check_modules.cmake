# cmake -DSOURCE_DIR=<tree> [-DSTAMP=<file>] -P check_modules.cmake
# Reads every file under <tree>/src/<module>/ and <tree>/include/vtolpilot/<module>/ and fails,
# naming each file and line, when it includes a module that cmake/modules.cmake does not allow
# for its own, or when a folder is not a known module.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/modules.cmake)
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "check_modules.cmake: -DSOURCE_DIR=<tree> is required")
endif()
file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR}
  ${SOURCE_DIR}/src/*.cpp ${SOURCE_DIR}/src/*.hpp ${SOURCE_DIR}/src/*.in
  ${SOURCE_DIR}/include/vtolpilot/*.hpp)
set(problems "")
foreach(file ${files})
  if(file MATCHES "^src/[^/]+$")
    continue()  # src/main.cpp: the binary, above every module
  endif()
  if(NOT file MATCHES "^(src|include/vtolpilot)/([a-z_]+)/")
    string(APPEND problems "${file}: not inside a module folder\n")
    continue()
  endif()
  set(module ${CMAKE_MATCH_2})
  if(NOT module IN_LIST VTOL_MODULES)
    string(APPEND problems "${file}: '${module}' is not a module of cmake/modules.cmake\n")
    continue()
  endif()
  file(STRINGS ${SOURCE_DIR}/${file} includes REGEX "^[ \t]*#[ \t]*include[ \t]+\"vtolpilot/")
  foreach(line ${includes})
    string(REGEX MATCH "vtolpilot/([a-z_]+)/" _ "${line}")
    set(target ${CMAKE_MATCH_1})
    if(NOT target STREQUAL module AND NOT target IN_LIST VTOL_MODULE_DEPS_${module})
      string(APPEND problems
        "${file}: module '${module}' may not include '${target}' (${line}); it may include: "
        "${VTOL_MODULE_DEPS_${module}}\n")
    endif()
  endforeach()
endforeach()
if(problems)
  message(FATAL_ERROR "module dependencies broken (see cmake/modules.cmake):\n${problems}")
endif()
if(STAMP)
  file(TOUCH ${STAMP})
endif()
