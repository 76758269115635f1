# The Python module `cicada` (docs/python.md), optional: CICADA_PYTHON=AUTO builds it when
# pybind11, a Python 3 interpreter with its headers, and NumPy are found, and says why not
# otherwise; ON requires them; OFF skips it. The C++ host never needs Python.
set(CICADA_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
set_property(CACHE CICADA_PYTHON PROPERTY STRINGS AUTO ON OFF)
set(CICADA_PYTHON_INSTALL_DIR lib/python CACHE STRING "Where the module is installed, beside lib/cicada/plugins")

# Says why the module is not built: fatal when it was asked for (ON), a note otherwise.
function(cicada_python_skip why)
  if(CICADA_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "CICADA_PYTHON=ON: ${why}")
  endif()
  message(STATUS "Python module: not built (${why})")
endfunction()

if(CICADA_PYTHON STREQUAL "OFF")
  message(STATUS "Python module: not built (CICADA_PYTHON=OFF)")
  return()
endif()
# A sanitized extension would need the sanitizer runtime preloaded into the interpreter.
if(CICADA_SANITIZER_FLAGS OR CICADA_FUZZ)
  cicada_python_skip("not in sanitizer or fuzzing builds")
  return()
endif()

# Debian's pybind11 belongs to Debian's interpreter (/usr/bin/python3, with python3-numpy), but a
# pyenv or conda python3 earlier on PATH would be found first: unless an interpreter is named
# (-DPython3_EXECUTABLE=... or -DPython3_ROOT_DIR=...), look first under pybind11's own prefix.
if(NOT Python3_EXECUTABLE AND NOT Python3_ROOT_DIR)
  find_path(CICADA_PYBIND11_INCLUDE_DIR pybind11/pybind11.h)
  if(CICADA_PYBIND11_INCLUDE_DIR)
    get_filename_component(Python3_ROOT_DIR "${CICADA_PYBIND11_INCLUDE_DIR}" DIRECTORY)
  endif()
endif()
find_package(Python3 3.7 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND)
  cicada_python_skip("no Python 3 interpreter with headers and NumPy: apt-get install python3-dev python3-numpy")
  return()
endif()
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  cicada_python_skip("pybind11 not found: apt-get install pybind11-dev")
  return()
endif()
message(STATUS "Python module: built for ${Python3_EXECUTABLE} (${Python3_VERSION})")
set(CICADA_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)  # the interpreter tests/python runs

# NO_EXTRAS: no LTO and no stripping, as the rest of the build.
pybind11_add_module(cicada_python MODULE NO_EXTRAS cicada_module.cpp watched_run.cpp)
set_target_properties(cicada_python PROPERTIES OUTPUT_NAME cicada
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/python)
target_link_libraries(cicada_python PRIVATE cicada::runtime Boost::filesystem Boost::headers ${CMAKE_DL_LIBS})
target_compile_definitions(cicada_python PRIVATE CICADA_VERSION="${PROJECT_VERSION}")
install(TARGETS cicada_python LIBRARY DESTINATION ${CICADA_PYTHON_INSTALL_DIR})
