cmake_minimum_required(VERSION 3.16)
project(smoothbeta VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SMOOTHBETA_NATIVE "Compile for the instruction set of the build machine (-march=native)" OFF)
option(SMOOTHBETA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SMOOTHBETA_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(SMOOTHBETA_BUILD_APPS "Build the smoothbeta command-line tool" ON)
option(SMOOTHBETA_BUILD_PYTHON "Build the Python package (python/) for SMOOTHBETA_PYTHON" ON)
# Debian's interpreter, whose numpy, scikit-learn and pybind11 the package is built and tested
# with; the python3 first on PATH may be another one that cannot see them.
set(SMOOTHBETA_PYTHON "/usr/bin/python3" CACHE FILEPATH "The Python interpreter to build for")
if(SMOOTHBETA_BUILD_PYTHON)
  # The module is a shared object that links our static libraries, so they must be
  # position-independent (on x86-64 this changes no arithmetic, so no result).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  set(Python_EXECUTABLE ${SMOOTHBETA_PYTHON} CACHE FILEPATH "" FORCE)
endif()
# `make sanitize` builds everything of ours (libraries, programs, tests) with these sanitizers
# in a folder of its own; any report ends the process with an error, so it fails its test.
set(SMOOTHBETA_SANITIZE "" CACHE STRING
  "Sanitizers for every target of the project, e.g. address,undefined (empty: none)")
if(SMOOTHBETA_SANITIZE)
  add_compile_options(-fsanitize=${SMOOTHBETA_SANITIZE} -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${SMOOTHBETA_SANITIZE})
endif()
option(SMOOTHBETA_FUZZ "Build the libFuzzer targets of fuzz/ (clang++ only)" OFF)
if(SMOOTHBETA_FUZZ)
  # Coverage instrumentation in every library, so that libFuzzer is guided by the readers' code
  # and not only by the harnesses'; it changes nothing else (the same build runs the tests).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.71 REQUIRED)
find_package(NLopt REQUIRED)
find_package(OpenMP REQUIRED)

# Compile options shared by every target of ours, never forced on downstream users.
add_library(smoothbeta_flags INTERFACE)
target_compile_options(smoothbeta_flags INTERFACE -Wall -Wextra -Wpedantic
  # GCC 12 warns inside its own AVX-512 intrinsics as Eigen uses them (a known false positive).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(SMOOTHBETA_NATIVE)
  target_compile_options(smoothbeta_flags INTERFACE -march=native)
endif()

add_library(smoothbeta_core
  src/beta.cpp
  src/kernel.cpp
  src/kernel_tree.cpp
  src/parallel.cpp
  src/model.cpp
  src/prior_mean.cpp
  src/bandwidth.cpp
  src/bandwidth_staged.cpp
  src/loo_loss.cpp
  src/error.cpp
  src/limits.cpp
  src/atomic_file.cpp
  src/csv.cpp
  src/model_file.cpp
  src/npy.cpp
  src/acquisition.cpp
  src/active.cpp
  src/control.cpp
  src/store.cpp
  src/learner.cpp
  src/interrupt.cpp
)
add_library(smoothbeta::core ALIAS smoothbeta_core)
# The leave-one-out loss gives the same bits on every x86-64 machine, whatever its vector width
# (src/loo_loss.cpp), so that learned precisions and the runs built on them do not depend on the
# CPU. GCC fuses a * b + c into one FMA wherever it sees fit, and it saw fit differently when
# building for AVX2 and for AVX-512 (measured: the least-squares loss differed in its last bits
# between -march=native and -march=native -mno-avx512f); without fusion both agree.
# The kernel sums and the criteria (kernel.cpp, active.cpp) likewise since issue 13, so that the
# posterior scores, and with them the pixels a run of Table 2 picks, are the same bits on both
# kinds of machine; docs/PERFORMANCE.md gives what it costs. The tree path of the sums
# (kernel_tree.cpp, issue 14) too, and the adaptive prior's regression (prior_mean.cpp, issue 15).
set_source_files_properties(src/loo_loss.cpp src/kernel.cpp src/kernel_tree.cpp src/active.cpp
                            src/prior_mean.cpp PROPERTIES
                            COMPILE_OPTIONS -ffp-contract=off)
set_target_properties(smoothbeta_core PROPERTIES EXPORT_NAME core OUTPUT_NAME smoothbeta)
target_include_directories(smoothbeta_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# Eigen's heap alignment otherwise follows the instruction set (64 bytes with AVX-512, 16
# without), and memory allocated on one side of our API and freed on the other would then be
# freed wrongly. Fixing it for the library and everything that links it makes the ABI the same
# whatever -march each side was built with.
target_compile_definitions(smoothbeta_core PUBLIC EIGEN_MAX_ALIGN_BYTES=64)
target_link_libraries(smoothbeta_core
  PUBLIC Eigen3::Eigen Boost::boost
  PRIVATE NLopt::nlopt OpenMP::OpenMP_CXX $<BUILD_INTERFACE:smoothbeta_flags>)

# Durable trial logs and ask/tell sessions on SQLite: a target of their own, so that the core
# stays free of SQLite for users who only fit and predict, and a later server-backed store can
# sit beside it the same way.
find_package(SQLite3 REQUIRED)
add_library(smoothbeta_session src/store_sqlite.cpp src/write_turns.cpp src/session.cpp
            src/session_group.cpp)
add_library(smoothbeta::session ALIAS smoothbeta_session)
set_target_properties(smoothbeta_session PROPERTIES EXPORT_NAME session
  OUTPUT_NAME smoothbeta_session)
target_include_directories(smoothbeta_session PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(smoothbeta_session
  PUBLIC smoothbeta_core
  PRIVATE SQLite::SQLite3 $<BUILD_INTERFACE:smoothbeta_flags>)
# The trial log on a PostgreSQL server (store_postgres.hpp), for a fleet of robots: in the same
# target, when libpqxx is found (Debian's libpqxx-dev, pkg-config libpqxx); without it the
# library is built all the same, and a postgresql:// URL is refused as "built without PostgreSQL".
option(SMOOTHBETA_POSTGRES "Build the PostgreSQL trial store if libpqxx is found" ON)
set(SMOOTHBETA_HAS_POSTGRES OFF)
if(SMOOTHBETA_POSTGRES)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(PQXX IMPORTED_TARGET libpqxx)
  endif()
  if(PQXX_FOUND)
    set(SMOOTHBETA_HAS_POSTGRES ON)
  else()
    message(STATUS "libpqxx not found: building without the PostgreSQL trial store")
  endif()
endif()
target_sources(smoothbeta_session PRIVATE src/store_postgres_url.cpp)
if(SMOOTHBETA_HAS_POSTGRES)
  target_sources(smoothbeta_session PRIVATE src/store_postgres.cpp src/store_postgres_schema.cpp
    src/postgres_connection.cpp)
  target_link_libraries(smoothbeta_session PRIVATE PkgConfig::PQXX)
else()
  target_sources(smoothbeta_session PRIVATE src/store_postgres_none.cpp)
endif()

# The descriptor bank (paper Sec. 5.2) and the view folder (docs/DATASET.md): the only part of
# the core's users that needs OpenCV.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
# PNG images are also read with libpng directly (vision/png.hpp), so that a program that reads
# only PNG need not load OpenCV's image codecs.
find_package(PNG REQUIRED)
# views.json is read and written with nlohmann-json (header-only), inside src/ only.
find_package(nlohmann_json 3 REQUIRED)
add_library(smoothbeta_vision src/vision/filter_bank.cpp src/vision/filter_bank_compute.cpp
  src/vision/filter_bank_recursive.cpp src/vision/recursive_gaussian.cpp
  src/vision/feature_scaler.cpp src/vision/image_pool.cpp src/vision/camera.cpp
  src/vision/dataset.cpp src/vision/png.cpp src/vision/image_header.cpp
  src/vision/image_read.cpp src/vision/depth.cpp
  src/vision/depth_read.cpp)
# The filter bank's responses, like the leave-one-out loss above, must not depend on the vector
# width: they are the features every grasping run learns from, and a last-bit difference between
# an AVX2 and an AVX-512 build (measured before this flag) can change which pixel a run chooses
# next, and so the whole run. Without FMA contraction both builds give the same bits.
get_target_property(smoothbeta_vision_sources smoothbeta_vision SOURCES)
set_source_files_properties(${smoothbeta_vision_sources} PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_library(smoothbeta::vision ALIAS smoothbeta_vision)
set_target_properties(smoothbeta_vision PROPERTIES EXPORT_NAME vision OUTPUT_NAME smoothbeta_vision)
target_include_directories(smoothbeta_vision PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  ${OpenCV_INCLUDE_DIRS})
target_link_libraries(smoothbeta_vision
  PUBLIC smoothbeta_core ${OpenCV_LIBS}
  PRIVATE OpenMP::OpenMP_CXX PNG::PNG $<BUILD_INTERFACE:smoothbeta_flags>
  # Header-only and used by no installed header: a build-time need only, so the installed
  # package does not ask downstream projects for it.
  $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# The simulated grasping world (paper Sec. 5.1, 6.3): MuJoCo physics, rendering off-screen
# through OSMesa. src/sim/ holds its sources; the target exists once they do.
option(SMOOTHBETA_BUILD_SIM "Build the simulated grasping world (needs MuJoCo and OSMesa)" ON)
file(GLOB SMOOTHBETA_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
if(SMOOTHBETA_BUILD_SIM AND SMOOTHBETA_SIM_SOURCES)
  find_package(mujoco 2.2 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  add_library(smoothbeta_sim ${SMOOTHBETA_SIM_SOURCES})
  add_library(smoothbeta::sim ALIAS smoothbeta_sim)
  target_include_directories(smoothbeta_sim PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(smoothbeta_sim PUBLIC smoothbeta_core smoothbeta_vision mujoco::mujoco
    PRIVATE PkgConfig::OSMESA OpenMP::OpenMP_CXX $<BUILD_INTERFACE:smoothbeta_flags>)
endif()

if(SMOOTHBETA_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(experiments)
  add_subdirectory(apps)
endif()

if(SMOOTHBETA_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SMOOTHBETA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(SMOOTHBETA_FUZZ)
  add_subdirectory(fuzz)
endif()

if(SMOOTHBETA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# An exported CMake package, so that downstream builds can find_package(smoothbeta).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(SMOOTHBETA_INSTALLED_TARGETS smoothbeta_core smoothbeta_session smoothbeta_vision)
# The simulated world too, when it is built; the package config then finds MuJoCo and OSMesa.
set(SMOOTHBETA_PACKAGE_HAS_SIM OFF)
if(TARGET smoothbeta_sim)
  set_target_properties(smoothbeta_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME smoothbeta_sim)
  target_include_directories(smoothbeta_sim PUBLIC $<INSTALL_INTERFACE:include>)
  list(APPEND SMOOTHBETA_INSTALLED_TARGETS smoothbeta_sim)
  set(SMOOTHBETA_PACKAGE_HAS_SIM ON)
endif()
install(TARGETS ${SMOOTHBETA_INSTALLED_TARGETS} EXPORT smoothbetaTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/smoothbeta DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT smoothbetaTargets NAMESPACE smoothbeta::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smoothbeta)
configure_package_config_file(cmake/smoothbetaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/smoothbetaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smoothbeta)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/smoothbetaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/smoothbetaConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/smoothbetaConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/smoothbeta)
