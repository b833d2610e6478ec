# XDEM: one configure/build for all C++ parts. SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.18)
project(xdem LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS ON)   # gnu++17: the Debian LIGGGHTS ABI was checked with it
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Engine-agnostic particle core (no LIGGGHTS/OpenFOAM/YADE headers).
add_subdirectory(liggghts-plugins/core)
# Standalone programs on the core (single particle, benchmarks).
add_subdirectory(liggghts-plugins/apps)
# Python module xdem on the core (build/python/).
add_subdirectory(liggghts-plugins/python)
# LIGGGHTS adapter: fix styles, launcher, preload library.
add_subdirectory(liggghts-plugins/liggghts)
add_subdirectory(tools/porosity)
# CFD coupling: coupler library (no OpenFOAM/LIGGGHTS headers) and tools;
# the OpenFOAM solver is built by openfoam-coupling/build-openfoam.sh.
add_subdirectory(openfoam-coupling)
