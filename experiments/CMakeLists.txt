# The paper's experiments (Sec. 6), linked into the command-line tool (`smoothbeta experiment`).
# Not installed: they are the project's own, not part of the library's API.
add_library(smoothbeta_experiments STATIC experiment.cpp sine.cpp controller.cpp views.cpp
  grasp_common.cpp grasp_active.cpp grasp_single.cpp
  grasp_transfer.cpp)
target_include_directories(smoothbeta_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(smoothbeta_experiments PUBLIC smoothbeta::core smoothbeta::vision
  nlohmann_json::nlohmann_json PRIVATE smoothbeta_flags)
# Where the plotting scripts are, unless SMOOTHBETA_PLOT_DIR says otherwise at run time.
target_compile_definitions(smoothbeta_experiments PRIVATE
  SMOOTHBETA_PLOT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/plots")
# With the simulated world: views rendered from it and trials by its hand (sim_views.cpp).
if(TARGET smoothbeta::sim)
  target_sources(smoothbeta_experiments PRIVATE sim_views.cpp)
  target_link_libraries(smoothbeta_experiments PUBLIC smoothbeta::sim)
  target_compile_definitions(smoothbeta_experiments PUBLIC SMOOTHBETA_HAVE_SIM=1)
endif()
