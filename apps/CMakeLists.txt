# The command line is two programs (cli_heavy.hpp): smoothbeta-full with every subcommand, and
# smoothbeta, which links neither OpenCV nor the simulator, so that the commands a robot loop
# runs most (session ask on a pool, session tell, fit, predict) start in milliseconds, and hands
# everything else over to smoothbeta-full. What both run is compiled once, here.
add_library(smoothbeta_cli_light OBJECT cli_fit.cpp cli_predict.cpp cli_info.cpp cli_active.cpp
  cli_session.cpp cli_common.cpp cli_pool.cpp)
target_link_libraries(smoothbeta_cli_light PUBLIC smoothbeta::core smoothbeta::session
  CLI11::CLI11 nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX smoothbeta_flags)

add_executable(smoothbeta-full main.cpp cli_features.cpp cli_experiment.cpp cli_grasp.cpp
  cli_render.cpp cli_try.cpp cli_image.cpp cli_predict_image.cpp cli_fit_pixels.cpp
  cli_session_image.cpp)
target_link_libraries(smoothbeta-full PRIVATE smoothbeta_cli_light smoothbeta::vision
  smoothbeta_experiments)

add_executable(smoothbeta main.cpp cli_light.cpp full_binary.cpp)
target_link_libraries(smoothbeta PRIVATE smoothbeta_cli_light)
target_compile_definitions(smoothbeta PRIVATE SMOOTHBETA_LIGHT=1)
# Building smoothbeta builds the program it hands commands to.
add_dependencies(smoothbeta smoothbeta-full)

# --version reports the project version, kept in one place: the top-level project() call.
foreach(program smoothbeta smoothbeta-full)
  target_compile_definitions(${program} PRIVATE SMOOTHBETA_VERSION="${PROJECT_VERSION}")
endforeach()
# Both installed with the library, side by side (smoothbeta finds smoothbeta-full beside
# itself); the plotting scripts go to share/smoothbeta/plots (experiments/CMakeLists.txt),
# where smoothbeta-full looks for them relative to itself.
include(GNUInstallDirs)
install(TARGETS smoothbeta smoothbeta-full RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
