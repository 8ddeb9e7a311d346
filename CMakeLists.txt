# The extrudem plugin: pkg/extrudem/*.cpp compiled as one YADE plugin library.
#
# It must be compiled with exactly the definitions and flags YADE itself was compiled with
# (Real type, OpenMP, logger, VTK... change class layouts: a mismatch corrupts memory
# silently), so we read them from YADE's compile_commands.json instead of guessing.
# Normally configured by tools/setup; by hand:
#   cmake -S . -B build/plugin -DYADE_BUILD_DIR=<YADE build tree> -DYADE_INSTALL_DIR=<YADE install>
cmake_minimum_required(VERSION 3.19)
project(extrudem LANGUAGES CXX)

set(YADE_BUILD_DIR "" CACHE PATH "YADE's build tree, holding compile_commands.json")
set(YADE_INSTALL_DIR "" CACHE PATH "YADE's install prefix")
set(commands_file "${YADE_BUILD_DIR}/compile_commands.json")
if(NOT EXISTS "${commands_file}")
  message(FATAL_ERROR "YADE_BUILD_DIR='${YADE_BUILD_DIR}' has no compile_commands.json: "
                      "configure YADE with -DCMAKE_EXPORT_COMPILE_COMMANDS=ON (tools/setup does)")
endif()

# Take the command of a pkg/dem compile unit (a unity batch holds several of them).
file(READ "${commands_file}" commands)
string(JSON n_units LENGTH "${commands}")
math(EXPR last "${n_units} - 1")
set(yade_command "")
foreach(i RANGE ${last})
  string(JSON unit_file GET "${commands}" ${i} file)
  if(unit_file MATCHES "/pkg/dem/")
    string(JSON yade_command GET "${commands}" ${i} command)
    break()
  endif()
endforeach()
if(yade_command STREQUAL "")
  message(FATAL_ERROR "no pkg/dem compile unit in ${commands_file}")
endif()

separate_arguments(yade_args UNIX_COMMAND "${yade_command}")
list(POP_FRONT yade_args yade_compiler)
# Drop what belongs to that one unit: its output, its input, and temp-file options.
set(yade_flags "")
set(skip_next FALSE)
foreach(arg IN LISTS yade_args)
  if(skip_next)
    set(skip_next FALSE)
  elseif(arg STREQUAL "-o" OR arg STREQUAL "-c")
    set(skip_next TRUE)
  elseif(arg MATCHES "^-save-temps")
  else()
    list(APPEND yade_flags "${arg}")
  endif()
endforeach()

get_filename_component(yade_compiler_real "${yade_compiler}" REALPATH)
get_filename_component(our_compiler_real "${CMAKE_CXX_COMPILER}" REALPATH)
if(NOT yade_compiler_real STREQUAL our_compiler_real)
  message(FATAL_ERROR "YADE was compiled with ${yade_compiler_real}, this build uses ${our_compiler_real}: "
                      "pass -DCMAKE_CXX_COMPILER=${yade_compiler}")
endif()

# Our own headers come first, then YADE's exact flags; no CMake defaults on top of them.
set(CMAKE_CXX_FLAGS "")
set(CMAKE_CXX_FLAGS_RELEASE "")
set(CMAKE_BUILD_TYPE "")
file(GLOB_RECURSE extrudem_sources CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/pkg/extrudem/*.cpp")
add_library(extrudem MODULE ${extrudem_sources})
set_target_properties(extrudem PROPERTIES PREFIX "lib" OUTPUT_NAME "extrudem")
target_include_directories(extrudem PRIVATE "${CMAKE_SOURCE_DIR}")
target_compile_options(extrudem PRIVATE ${yade_flags})
# YADE's symbols come from libyade.so, which YADE loads RTLD_GLOBAL before its plugins.
message(STATUS "extrudem: ${CMAKE_CXX_COMPILER} with YADE's flags from ${commands_file}")
file(WRITE "${CMAKE_BINARY_DIR}/yade-flags.txt" "${yade_flags}\n")

# CGAL (header-only) for the scanner's alpha shapes; its exact predicates need GMP and MPFR.
find_library(GMP_LIBRARY gmp REQUIRED)
find_library(MPFR_LIBRARY mpfr REQUIRED)
target_link_libraries(extrudem PRIVATE ${MPFR_LIBRARY} ${GMP_LIBRARY})
