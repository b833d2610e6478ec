# Python module `xdem` on the particle core (pybind11 from Debian: pybind11-dev, python3-dev).
# Built into build/python/; import with PYTHONPATH=build/python (doc/python-module.md).
# Debian's interpreter (the one the tests and YADE use), not a python3 earlier on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND OR NOT Python3_FOUND)
  message(STATUS "xdem Python module: not built (install pybind11-dev python3-dev; scripts/bootstrap does)")
  return()
endif()
pybind11_add_module(xdem_python xdem_module.cpp)
set_target_properties(xdem_python PROPERTIES OUTPUT_NAME xdem
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(xdem_python PRIVATE xdem_core)
target_compile_options(xdem_python PRIVATE -Wall -Wextra)
