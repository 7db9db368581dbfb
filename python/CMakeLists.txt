# Python bindings (pybind11 + numpy): the `omniloc` package. All binding code lives here; the
# C++ libraries know nothing of Python. docs/python.md describes the API and the set-up.
#
# Built by default when Python 3 (with its headers) and pybind11 are found, skipped with a
# message otherwise. The package is laid out in the build tree as it is installed:
#   <build>/python/omniloc/__init__.py, <build>/python/omniloc/_omniloc.<abi>.so
# so PYTHONPATH=<build>/python imports it without installing.

# An extension built with the sanitizers cannot be loaded by an uninstrumented python3.
if(OMNILOC_SANITIZE)
  message(STATUS "omniloc: Python bindings skipped: OMNILOC_SANITIZE is on")
  return()
endif()

# Debian's interpreter is the one with Debian's numpy, pybind11 and pytest (python3-numpy,
# python3-pybind11, python3-pytest): build for it when it exists, whatever `python3` is first
# on PATH (a pyenv one, say). -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the omniloc bindings are built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python3_FOUND)
  message(STATUS "omniloc: Python bindings skipped: no Python 3 interpreter with its headers "
                 "(apt-get install python3-dev python3-pybind11 python3-numpy)")
  return()
endif()

# pybind11's CMake package: Debian's pybind11-dev (/usr/lib/cmake/pybind11), or the one the
# interpreter's pybind11 package carries.
execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c "import pybind11; print(pybind11.get_cmake_dir())"
  OUTPUT_VARIABLE _omniloc_pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(pybind11 2.6 CONFIG QUIET HINTS "${_omniloc_pybind11_dir}")
if(NOT pybind11_FOUND)
  message(STATUS "omniloc: Python bindings skipped: pybind11 not found for ${Python3_EXECUTABLE} "
                 "(apt-get install python3-pybind11)")
  return()
endif()
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy"
                RESULT_VARIABLE _omniloc_numpy_missing OUTPUT_QUIET ERROR_QUIET)
if(_omniloc_numpy_missing)
  message(WARNING "omniloc: numpy is not importable by ${Python3_EXECUTABLE}: the bindings build, "
                  "but need it at run time (apt-get install python3-numpy)")
endif()
message(STATUS "omniloc: Python bindings for ${Python3_EXECUTABLE} (${Python3_VERSION}), "
               "pybind11 ${pybind11_VERSION}")

# The extension is a shared object: every static library it links must be position
# independent. Walk the link graph from the libraries the bindings use (whatever the layers
# are called) and switch it on for each static or object library of this project.
function(_omniloc_python_pic target)
  get_target_property(_aliased ${target} ALIASED_TARGET)
  if(_aliased)
    set(target ${_aliased})
  endif()
  get_target_property(_imported ${target} IMPORTED)
  get_property(_seen GLOBAL PROPERTY _omniloc_python_pic_${target})
  if(_imported OR _seen)
    return()
  endif()
  set_property(GLOBAL PROPERTY _omniloc_python_pic_${target} TRUE)
  get_target_property(_type ${target} TYPE)
  set(_deps "")
  if(_type STREQUAL "STATIC_LIBRARY" OR _type STREQUAL "OBJECT_LIBRARY")
    set_property(TARGET ${target} PROPERTY POSITION_INDEPENDENT_CODE ON)
  endif()
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(_direct ${target} LINK_LIBRARIES)
    if(_direct)
      list(APPEND _deps ${_direct})
    endif()
  endif()
  get_target_property(_interface ${target} INTERFACE_LINK_LIBRARIES)
  if(_interface)
    list(APPEND _deps ${_interface})
  endif()
  foreach(_dep IN LISTS _deps)
    if(_dep MATCHES "^\\$<LINK_ONLY:(.+)>$")
      set(_dep "${CMAKE_MATCH_1}")
    endif()
    if(TARGET "${_dep}")
      _omniloc_python_pic("${_dep}")
    endif()
  endforeach()
endfunction()
_omniloc_python_pic(omniloc_experiments)

# pybind11 links the module with -flto unless the project says otherwise: an 18 s serial link
# (docs/performance.md, "Build time") that gains nothing, since the libraries the module binds
# are not built with LTO.
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()
pybind11_add_module(omniloc_python MODULE
  src/module.cpp
  src/convert.cpp
  src/estimate_bindings.cpp
  src/run_bindings.cpp
)
set_target_properties(omniloc_python PROPERTIES
  OUTPUT_NAME _omniloc
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/omniloc")
target_compile_definitions(omniloc_python PRIVATE OMNILOC_VERSION="${PROJECT_VERSION}")
target_link_libraries(omniloc_python PRIVATE omniloc_experiments omniloc_warnings)

# The pure-Python part of the package, next to the extension (copied again when it changes).
set(_omniloc_python_files omniloc/__init__.py)
foreach(_file IN LISTS _omniloc_python_files)
  configure_file(${_file} "${CMAKE_CURRENT_BINARY_DIR}/${_file}" COPYONLY)
endforeach()

# Installed with the package, into the prefix's site directory for this interpreter
# (Debian: PREFIX/lib/python3.X/dist-packages, which Debian's python3 searches for /usr/local
# and /usr; elsewhere site-packages).
if(Python3_SITEARCH MATCHES "dist-packages")
  set(_omniloc_site "dist-packages")
else()
  set(_omniloc_site "site-packages")
endif()
set(OMNILOC_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_omniloc_site}"
    CACHE STRING "Where the omniloc Python package is installed, relative to the prefix")
install(TARGETS omniloc_python LIBRARY DESTINATION "${OMNILOC_PYTHON_INSTALL_DIR}/omniloc"
        COMPONENT python)
install(FILES ${_omniloc_python_files} DESTINATION "${OMNILOC_PYTHON_INSTALL_DIR}/omniloc"
        COMPONENT python)

# pytest, one CTest test per file, against the build tree's package and CLI.
if(OMNILOC_BUILD_TESTS)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest, numpy"
                  RESULT_VARIABLE _omniloc_pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(_omniloc_pytest_missing)
    message(STATUS "omniloc: Python tests skipped: pytest or numpy not importable by "
                   "${Python3_EXECUTABLE} (apt-get install python3-pytest python3-numpy)")
  else()
    file(GLOB _omniloc_python_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py")
    foreach(_test IN LISTS _omniloc_python_tests)
      get_filename_component(_name "${_test}" NAME_WE)
      add_test(NAME python.${_name}
               COMMAND "${CMAKE_COMMAND}" -E env
                       "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
                       "OMNILOC_CLI=$<TARGET_FILE:omniloc>"
                       PYTHONDONTWRITEBYTECODE=1 MPLBACKEND=Agg
                       "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                       --rootdir "${CMAKE_CURRENT_SOURCE_DIR}/tests"
                       --basetemp "${CMAKE_CURRENT_BINARY_DIR}/pytest-${_name}" "${_test}")
      set_tests_properties(python.${_name} PROPERTIES LABELS python TIMEOUT 600)
    endforeach()
  endif()
endif()
