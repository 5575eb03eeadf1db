# The Python package (python/README.md): the compiled module smoothbeta._core on pybind11 and
# the pure-Python layer around it, laid out in <build>/python/smoothbeta so that
# PYTHONPATH=<build>/python imports it from the build tree, and installed into the site-packages
# of the interpreter it was built for (Debian's /usr/bin/python3 unless told otherwise).
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

file(GLOB SMOOTHBETA_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: without link-time optimisation, which made every link take minutes serially.
pybind11_add_module(smoothbeta_python NO_EXTRAS ${SMOOTHBETA_PYTHON_SOURCES})
# pybind11's headers with Eigen's and OpenCV's are most of every binding file's compile time
# (measured: 9.5 CPU-minutes for the module without this); compiled once, they are shared.
target_precompile_headers(smoothbeta_python PRIVATE src/common.hpp <opencv2/core.hpp>)
# The bindings only convert arguments and call the libraries, which do the arithmetic with their
# own optimisation: -O1 halves the module's build time and changes no result.
target_compile_options(smoothbeta_python PRIVATE $<$<CONFIG:Release>:-O1>)
set(SMOOTHBETA_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/smoothbeta)
set_target_properties(smoothbeta_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${SMOOTHBETA_PYTHON_DIR})
target_compile_definitions(smoothbeta_python PRIVATE SMOOTHBETA_VERSION="${PROJECT_VERSION}")
target_link_libraries(smoothbeta_python PRIVATE smoothbeta::core smoothbeta::session
  smoothbeta::vision OpenMP::OpenMP_CXX smoothbeta_flags
  # vision's image-session binding writes the reservations' JSON as the command line does.
  nlohmann_json::nlohmann_json)
if(TARGET smoothbeta::sim)
  target_link_libraries(smoothbeta_python PRIVATE smoothbeta::sim)
  target_compile_definitions(smoothbeta_python PRIVATE SMOOTHBETA_PYTHON_HAVE_SIM=1)
endif()
if(TARGET smoothbeta_experiments)
  target_link_libraries(smoothbeta_python PRIVATE smoothbeta_experiments)
  target_compile_definitions(smoothbeta_python PRIVATE SMOOTHBETA_PYTHON_HAVE_EXPERIMENTS=1)
endif()

# The pure-Python files, copied beside the module (again whenever one changes: configure_file
# re-runs CMake then).
file(GLOB SMOOTHBETA_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/smoothbeta/*.py
  ${CMAKE_CURRENT_SOURCE_DIR}/smoothbeta/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/smoothbeta/py.typed)
foreach(file IN LISTS SMOOTHBETA_PYTHON_FILES)
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${SMOOTHBETA_PYTHON_DIR}/${name} COPYONLY)
endforeach()

# The experiments' plotting scripts, which smoothbeta.experiments points the library at.
file(GLOB SMOOTHBETA_PYTHON_PLOTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/experiments/plots/*.py)
foreach(file IN LISTS SMOOTHBETA_PYTHON_PLOTS)
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${SMOOTHBETA_PYTHON_DIR}/plots/${name} COPYONLY)
endforeach()

# Where `cmake --install` puts the package: the interpreter's own place for packages, relative
# to the install prefix. On Debian that is lib/python3.X/dist-packages under /usr/local (the
# default prefix), which /usr/bin/python3 searches.
if(NOT DEFINED SMOOTHBETA_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
"import os, sysconfig
p = sysconfig.get_path('platlib')
if p.startswith('/usr/local/'):
    print(os.path.relpath(p, '/usr/local'), end='')
else:
    print(os.path.relpath(p, sysconfig.get_config_var('platbase')), end='')"
    OUTPUT_VARIABLE SMOOTHBETA_PYTHON_INSTALL_DIR RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "could not ask ${Python_EXECUTABLE} where packages go")
  endif()
endif()
set(SMOOTHBETA_PYTHON_INSTALL_DIR ${SMOOTHBETA_PYTHON_INSTALL_DIR} CACHE STRING
  "Where the Python package is installed, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS smoothbeta_python LIBRARY DESTINATION ${SMOOTHBETA_PYTHON_INSTALL_DIR}/smoothbeta)
install(FILES ${SMOOTHBETA_PYTHON_FILES} DESTINATION ${SMOOTHBETA_PYTHON_INSTALL_DIR}/smoothbeta)
install(FILES ${SMOOTHBETA_PYTHON_PLOTS}
  DESTINATION ${SMOOTHBETA_PYTHON_INSTALL_DIR}/smoothbeta/plots)
