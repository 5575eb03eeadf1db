# The command line is three programs (cli_heavy.hpp), so that each command loads only the
# libraries it needs:
# - smoothbeta links neither OpenCV nor the simulator: the commands a robot loop runs most
#   (session ask on a pool, session tell, fit, predict) start in milliseconds;
# - smoothbeta-image adds OpenCV's core and image filters and libpng, for the commands that read
#   images (session ask --image, session tell --image, score/select --image, fit --pixels);
# - smoothbeta-full has every subcommand, with OpenCV's image codecs (140 libraries) and the
#   simulator (MuJoCo, OSMesa).
# Each hands what it cannot run over to the next. What they share is compiled once, here.
add_library(smoothbeta_cli_light OBJECT cli_fit.cpp cli_predict.cpp cli_info.cpp cli_active.cpp
  cli_session.cpp cli_common.cpp cli_pool.cpp)
target_link_libraries(smoothbeta_cli_light PUBLIC smoothbeta::core smoothbeta::session
  CLI11::CLI11 nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX smoothbeta_flags)
add_library(smoothbeta_cli_image OBJECT cli_image.cpp cli_image_file.cpp cli_fit_pixels.cpp
  cli_session_image.cpp)
target_link_libraries(smoothbeta_cli_image PUBLIC smoothbeta_cli_light smoothbeta::vision)

add_executable(smoothbeta-full main.cpp cli_features.cpp cli_experiment.cpp cli_grasp.cpp
  cli_render.cpp cli_try.cpp cli_image_read.cpp cli_predict_image.cpp)
# (An object library's objects go only into the targets that name it, so both are named.)
target_link_libraries(smoothbeta-full PRIVATE smoothbeta_cli_light smoothbeta_cli_image
  smoothbeta_experiments)

add_executable(smoothbeta-image main.cpp cli_image_program.cpp cli_image_read_png.cpp
  full_binary.cpp)
target_link_libraries(smoothbeta-image PRIVATE smoothbeta_cli_light smoothbeta_cli_image)
target_compile_definitions(smoothbeta-image PRIVATE SMOOTHBETA_LIGHT=1)
# smoothbeta::vision carries every OpenCV module it uses, image codecs included (the view
# folder reads JPEG too); this program calls none of their functions, and --as-needed keeps
# their libraries out of its start-up (tests/package_test.sh checks what it loads).
target_link_options(smoothbeta-image PRIVATE -Wl,--as-needed)

add_executable(smoothbeta main.cpp cli_light.cpp full_binary.cpp)
target_link_libraries(smoothbeta PRIVATE smoothbeta_cli_light)
target_compile_definitions(smoothbeta PRIVATE SMOOTHBETA_LIGHT=1 SMOOTHBETA_MPI_HANDOVER=1)

# smoothbeta-mpi: fit, predict and session ask split across the ranks of mpirun (issue 14; docs/SCALING.md),
# when the build finds MPI (Debian's Open MPI: libopenmpi-dev). smoothbeta hands itself over to
# it when mpirun starts more than one process; without MPI it says so. A program of its own,
# so that the others do not load Open MPI's libraries at every start.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_executable(smoothbeta-mpi main.cpp cli_light.cpp full_binary.cpp mpi_group.cpp)
  target_link_libraries(smoothbeta-mpi PRIVATE smoothbeta_cli_light MPI::MPI_CXX)
  target_compile_definitions(smoothbeta-mpi PRIVATE SMOOTHBETA_LIGHT=1 SMOOTHBETA_MPI=1)
  add_dependencies(smoothbeta smoothbeta-mpi)
  set(SMOOTHBETA_MPI_PROGRAM smoothbeta-mpi)
endif()
# Building a program builds the programs it hands commands to.
add_dependencies(smoothbeta-image smoothbeta-full)
add_dependencies(smoothbeta smoothbeta-image smoothbeta-full)

# --version reports the project version, kept in one place: the top-level project() call.
foreach(program smoothbeta smoothbeta-image smoothbeta-full ${SMOOTHBETA_MPI_PROGRAM})
  target_compile_definitions(${program} PRIVATE SMOOTHBETA_VERSION="${PROJECT_VERSION}")
endforeach()
# All three installed with the library, side by side (each finds the next beside itself); the
# plotting scripts go to share/smoothbeta/plots (experiments/CMakeLists.txt),
# where smoothbeta-full looks for them relative to itself.
include(GNUInstallDirs)
install(TARGETS smoothbeta smoothbeta-image smoothbeta-full ${SMOOTHBETA_MPI_PROGRAM}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
