# The Python package `hddcal`: the native module _hddcal (pybind11) beside the pure-Python
# __init__.py, the type stubs and py.typed. The build tree's python/ is importable as is
# (PYTHONPATH=build/python); `cmake --install` puts the package under HDDCAL_PYTHON_INSTALL_DIR.
find_package(pybind11 2.6 CONFIG REQUIRED)

set(package_dir ${PROJECT_BINARY_DIR}/python/hddcal)
pybind11_add_module(hddcal_python NO_EXTRAS src/module.cpp src/errors.cpp src/recordings.cpp src/calibration.cpp
  src/simulation.cpp src/survey.cpp src/tracking.cpp src/path.cpp src/reference.cpp src/job.cpp src/records.cpp)
set_target_properties(hddcal_python PROPERTIES OUTPUT_NAME _hddcal
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(hddcal_python PRIVATE hddcal::hddcal hddcal_warnings)

configure_file(hddcal/__init__.py ${package_dir}/__init__.py @ONLY)
configure_file(hddcal/__init__.pyi ${package_dir}/__init__.pyi COPYONLY)
configure_file(hddcal/py.typed ${package_dir}/py.typed COPYONLY)

set(HDDCAL_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where `cmake --install` puts the Python package, relative to the prefix (or absolute)")
install(TARGETS hddcal_python LIBRARY DESTINATION ${HDDCAL_PYTHON_INSTALL_DIR}/hddcal)
install(FILES ${package_dir}/__init__.py ${package_dir}/__init__.pyi ${package_dir}/py.typed
        DESTINATION ${HDDCAL_PYTHON_INSTALL_DIR}/hddcal)

if(HDDCAL_BUILD_TESTS)
  add_test(NAME python_pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_pytest PROPERTIES LABELS optimized TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;HDDCAL_CLI=$<TARGET_FILE:hddcal_cli>;HDDCAL_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data;MPLBACKEND=Agg;HDDCAL_EXAMPLES=${PROJECT_SOURCE_DIR}/examples")
  # The package installed the Python way (pyproject.toml, setup.py) into a fresh venv, through
  # this CMake tree, and imported from outside the source tree.
  add_test(NAME python_pip_install
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/python/pip_install.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(python_pip_install PROPERTIES LABELS optimized TIMEOUT 600)
endif()
