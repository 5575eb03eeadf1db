add_executable(smoothbeta main.cpp cli_fit.cpp cli_predict.cpp cli_info.cpp cli_features.cpp
  cli_active.cpp cli_experiment.cpp cli_grasp.cpp cli_render.cpp cli_try.cpp cli_session.cpp
  cli_common.cpp cli_image.cpp cli_session_image.cpp)
target_link_libraries(smoothbeta PRIVATE smoothbeta::core smoothbeta::session smoothbeta::vision smoothbeta_experiments CLI11::CLI11
  nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX smoothbeta_flags)
# --version reports the project version, kept in one place: the top-level project() call.
target_compile_definitions(smoothbeta PRIVATE SMOOTHBETA_VERSION="${PROJECT_VERSION}")
# Installed with the library; its plotting scripts go to share/smoothbeta/plots
# (experiments/CMakeLists.txt), where it looks for them relative to itself.
include(GNUInstallDirs)
install(TARGETS smoothbeta RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
