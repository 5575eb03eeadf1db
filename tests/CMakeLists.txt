include(GoogleTest)
# One test executable per concept, as the layout promises: tests/<concept>_test.cpp.
file(GLOB SMOOTHBETA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/vision/*_test.cpp)
if(TARGET smoothbeta::sim)
  file(GLOB SMOOTHBETA_SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*_test.cpp)
  list(APPEND SMOOTHBETA_TEST_SOURCES ${SMOOTHBETA_SIM_TEST_SOURCES})
endif()
foreach(source IN LISTS SMOOTHBETA_TEST_SOURCES)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/test_util.cpp)
  # src/ too, for white-box tests of private headers (the SIMD exponential).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE smoothbeta::core smoothbeta::session smoothbeta::vision GTest::gtest_main
    OpenMP::OpenMP_CXX smoothbeta_flags)
  if(TARGET smoothbeta::sim)
    target_link_libraries(${name} PRIVATE smoothbeta::sim)
  endif()
  if(name STREQUAL "store_sqlite_test")  # writes foreign and damaged files through SQLite
    target_link_libraries(${name} PRIVATE SQLite::SQLite3)
  endif()
  if(TARGET smoothbeta_experiments)  # the experiments' own tests (tests/experiments_*_test.cpp)
    target_link_libraries(${name} PRIVATE smoothbeta_experiments)
  endif()
  target_compile_definitions(${name} PRIVATE
    SMOOTHBETA_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SMOOTHBETA_PEERS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/peers")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# The command line, end to end (tests/cli_test.sh).
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME cli_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:smoothbeta>
    ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()

# score and select, end to end (tests/cli_active_test.sh).
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME cli_active_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_active_test.sh
    $<TARGET_FILE:smoothbeta> ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()

# fit and predict under mpirun with 2 ranks give the single-process results, to the bit
# (tests/mpi_test.sh; issue 14, item 4), when the build found MPI and mpirun is installed.
if(SMOOTHBETA_BUILD_APPS AND TARGET smoothbeta-mpi)
  find_program(SMOOTHBETA_MPIRUN NAMES mpirun mpiexec)
  if(SMOOTHBETA_MPIRUN)
    add_test(NAME mpi_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh
      $<TARGET_FILE:smoothbeta> ${SMOOTHBETA_MPIRUN} ${CMAKE_CURRENT_SOURCE_DIR}/data)
    # Two ranks on the machine's two cores: alone, so that neither waits behind other tests.
    set_tests_properties(mpi_test PROPERTIES RUN_SERIAL TRUE)
  endif()
endif()

# Commands killed at random moments leave whole files (tests/crash_safety_test.sh).
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME crash_safety_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/crash_safety_test.sh
    $<TARGET_FILE:smoothbeta> ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()

# The paper's experiments, short runs (tests/experiment_test.sh), and their reproduction: tiny
# runs of every experiment against the CSVs committed in tests/data/reproduce
# (experiments/reproduce.sh --small; issue 13, item 8).
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME experiment_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiment_test.sh
    $<TARGET_FILE:smoothbeta>)
  # The Cornell benchmark on the five images of tests/data/cornell.
  add_test(NAME cornell_experiment_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cornell_experiment_test.sh
    $<TARGET_FILE:smoothbeta> ${CMAKE_CURRENT_SOURCE_DIR}/data)
  if(TARGET smoothbeta::sim)
    add_test(NAME reproduce_small COMMAND ${PROJECT_SOURCE_DIR}/experiments/reproduce.sh --small
      $<TARGET_FILE:smoothbeta>)
  endif()
endif()

# The Python package's tests (python/tests, pytest), one ctest per file so that they run in
# parallel, on the package as laid out in the build tree. SMOOTHBETA_BUILD_DIR lets them find
# the command-line tool, whose results they compare with.
if(TARGET smoothbeta_python)
  file(GLOB SMOOTHBETA_PYTHON_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/tests/test_*.py)
  foreach(file IN LISTS SMOOTHBETA_PYTHON_TESTS)
    get_filename_component(name ${file} NAME_WE)
    # -p no:cacheprovider: pytest writes nothing into the checkout.
    add_test(NAME python_${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
      ${file} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SMOOTHBETA_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The README's library example, compiled and run.
add_executable(library_example ${PROJECT_SOURCE_DIR}/examples/library_example.cpp)
target_link_libraries(library_example PRIVATE smoothbeta::core smoothbeta_flags)
add_test(NAME example_test COMMAND library_example)

# The installed CMake package, used by a downstream project (examples/downstream).
add_test(NAME package_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR}
  ${PROJECT_SOURCE_DIR}/examples/downstream ${CMAKE_COMMAND})
if(SMOOTHBETA_SANITIZE)  # the installed libraries need the sanitizers' runtimes downstream too,
  # from the same compiler (clang's and GCC's runtimes do not mix)
  set_tests_properties(package_test PROPERTIES ENVIRONMENT
    "CXX=${CMAKE_CXX_COMPILER};CXXFLAGS=-fsanitize=${SMOOTHBETA_SANITIZE};LDFLAGS=-fsanitize=${SMOOTHBETA_SANITIZE}")
endif()

# The descriptor bank's contact sheet (docs/FEATURES.md); running it is a smoke test.
add_executable(contact_sheet ${PROJECT_SOURCE_DIR}/examples/contact_sheet.cpp)
target_link_libraries(contact_sheet PRIVATE smoothbeta::vision smoothbeta_flags)
add_test(NAME contact_sheet_test COMMAND contact_sheet ${CMAKE_CURRENT_BINARY_DIR}/contact_sheet.png)

# Images as pools and trials (predict/score/select --image, fit --pixels), end to end
# (tests/cli_image_test.sh).
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME cli_image_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_image_test.sh
    $<TARGET_FILE:smoothbeta> ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()

# The features subcommand, end to end (tests/cli_features_test.sh).
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME cli_features_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_features_test.sh
    $<TARGET_FILE:smoothbeta>)
endif()

# smoothbeta session, end to end (tests/cli_session_test.sh): needs Debian's sqlite3 and Python.
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME cli_session_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_session_test.sh
    $<TARGET_FILE:smoothbeta>)
endif()

# smoothbeta session on a PostgreSQL server the test starts itself
# (tests/cli_session_postgres_test.sh): skipped (77) without PostgreSQL's binaries or libpqxx.
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME cli_session_postgres_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_session_postgres_test.sh $<TARGET_FILE:smoothbeta>)
  set_tests_properties(cli_session_postgres_test PROPERTIES SKIP_RETURN_CODE 77)
endif()

# smoothbeta session on images (ask --image, tell --image --pixel), end to end
# (tests/cli_session_image_test.sh): needs Debian's sqlite3 and numpy.
if(SMOOTHBETA_BUILD_APPS)
  add_test(NAME cli_session_image_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_session_image_test.sh
    $<TARGET_FILE:smoothbeta>)
endif()

# The robot loops of examples/ (robot_loop.sh through the command line, robot_loop.cpp through
# the library), each crashed and resumed (tests/cli_session_robot_test.sh).
if(TARGET smoothbeta::sim)
  add_executable(robot_loop ${PROJECT_SOURCE_DIR}/examples/robot_loop.cpp)
  target_link_libraries(robot_loop PRIVATE smoothbeta::session smoothbeta::vision smoothbeta::sim
    smoothbeta_flags)
  if(SMOOTHBETA_BUILD_APPS)
    add_test(NAME cli_session_robot_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_session_robot_test.sh
      $<TARGET_FILE:smoothbeta> $<TARGET_FILE:robot_loop> ${PROJECT_SOURCE_DIR}/examples/robot_loop.sh)
  endif()
endif()
