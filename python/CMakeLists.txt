# The Python package: build/python/sratrl/ holds the extension module and a copy of the pure-Python files, so
# `PYTHONPATH=build/python /usr/bin/python3 -c "import sratrl"` works straight after the build.
set(SRATRL_PY_DIR ${CMAKE_BINARY_DIR}/python/sratrl)
pybind11_add_module(sratrl_python MODULE NO_EXTRAS module.cc)  # NO_EXTRAS: no LTO pass at link time
set_target_properties(sratrl_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${SRATRL_PY_DIR})
target_link_libraries(sratrl_python PRIVATE sratrl::env sratrl::viz fmt::fmt)
sratrl_target_options(sratrl_python)
# The layers under the module are static libraries; it is a shared object, so they must be position-independent.
set_target_properties(sratrl_core sratrl_sim sratrl_ngsim sratrl_env sratrl_viz PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB SRATRL_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sratrl/*.py)
set(SRATRL_PY_COPIES)
foreach(src ${SRATRL_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${SRATRL_PY_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${SRATRL_PY_DIR}/${name}
                     DEPENDS ${src})
  list(APPEND SRATRL_PY_COPIES ${SRATRL_PY_DIR}/${name})
endforeach()
add_custom_target(sratrl_python_files ALL DEPENDS ${SRATRL_PY_COPIES})
add_dependencies(sratrl_python sratrl_python_files)

# `cmake --install build --component python` puts the package under the install prefix; with the default prefix
# /usr/local that is /usr/local/lib/python3.X/dist-packages, on Debian's python3 path (README, Python).
set(SRATRL_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages CACHE STRING "install folder of the Python package")
install(DIRECTORY ${SRATRL_PY_DIR} DESTINATION ${SRATRL_PYTHON_INSTALL_DIR} COMPONENT python EXCLUDE_FROM_ALL
        PATTERN "__pycache__" EXCLUDE)

if(SRATRL_BUILD_TESTS)
  add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SRATRL_CLI=$<TARGET_FILE:sratrl>;SRATRL_WITH_TORCH=${SRATRL_WITH_TORCH}")
endif()
