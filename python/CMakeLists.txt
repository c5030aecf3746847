# The Python module (import tpde): pybind11 over the library, with the CLI's flag definitions.
# TPDE_PYTHON_EXECUTABLE is the interpreter it is built and installed for (default: the python3 on
# PATH); `cmake --install build --component python` puts the package where it looks. The tests run
# under an interpreter of the same version that has numpy and pytest (TPDE_PYTEST_PYTHON).
find_program(TPDE_PYTHON_EXECUTABLE NAMES python3 REQUIRED)
set(Python_EXECUTABLE ${TPDE_PYTHON_EXECUTABLE})
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "The Python module needs pybind11 (Debian: pybind11-dev python3-dev), or -DTPDE_PYTHON=OFF")
endif()

pybind11_add_module(tpde_python NO_EXTRAS tpde_module.cpp)
set_target_properties(tpde_python PROPERTIES OUTPUT_NAME _native LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tpde)
target_link_libraries(tpde_python PRIVATE tpde_cli tpde_internal)
# The package's Python files beside the module, so that PYTHONPATH=build/python imports the build.
configure_file(tpde/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/tpde/__init__.py COPYONLY)

if(TPDE_BUILD_TESTS)
  # The first interpreter of the module's version that has numpy and pytest (Debian's python3,
  # where another python3 comes first on PATH without them).
  execute_process(COMMAND ${TPDE_PYTHON_EXECUTABLE} -c "import sys; print('%d.%d' % sys.version_info[:2])"
                  OUTPUT_VARIABLE module_version OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT TPDE_PYTEST_PYTHON)
    foreach(candidate ${TPDE_PYTHON_EXECUTABLE} /usr/bin/python3)
      execute_process(COMMAND ${candidate} -c "import sys, numpy, pytest; print('%d.%d' % sys.version_info[:2])"
                      RESULT_VARIABLE rc OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(rc EQUAL 0 AND version STREQUAL module_version)
        set(TPDE_PYTEST_PYTHON ${candidate} CACHE FILEPATH "Interpreter that runs the Python tests")
        break()
      endif()
    endforeach()
  endif()
  if(NOT TPDE_PYTEST_PYTHON)
    message(FATAL_ERROR "No Python ${module_version} with numpy and pytest for the Python tests "
                        "(Debian: python3-numpy python3-pytest), or -DTPDE_PYTHON=OFF")
  endif()
  add_test(NAME python.pytest
           COMMAND ${TPDE_PYTEST_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};TPDE_CLI=$<TARGET_FILE:tpde-cl>;TPDE_SCENES=${PROJECT_SOURCE_DIR}/scenes"
    TIMEOUT 600)
endif()

# Installed for the module's interpreter, and for the tests' where that is another (Debian's
# python3 with numpy, beside a python3 of the same version that comes first on PATH).
set(interpreters ${TPDE_PYTHON_EXECUTABLE})
if(TPDE_PYTEST_PYTHON AND NOT TPDE_PYTEST_PYTHON STREQUAL TPDE_PYTHON_EXECUTABLE)
  list(APPEND interpreters ${TPDE_PYTEST_PYTHON})
endif()
set(dirs "")
foreach(interpreter ${interpreters})
  execute_process(COMMAND ${interpreter} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                  OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND dirs ${platlib})
endforeach()
set(TPDE_PYTHON_INSTALL_DIRS "${dirs}" CACHE STRING "Where `cmake --install --component python` puts the tpde package")
foreach(dir ${TPDE_PYTHON_INSTALL_DIRS})
  install(TARGETS tpde_python LIBRARY DESTINATION ${dir}/tpde COMPONENT python EXCLUDE_FROM_ALL)
  install(FILES tpde/__init__.py DESTINATION ${dir}/tpde COMPONENT python EXCLUDE_FROM_ALL)
endforeach()
