# The paper's experiments (Sec. 6), linked into the command-line tool (`smoothbeta experiment`).
# The library is not installed (the protocols are the project's own, not part of the API); their
# plotting scripts are, with the smoothbeta binary.
add_library(smoothbeta_experiments STATIC experiment.cpp sine.cpp controller.cpp
  grasp_common.cpp grasp_baselines.cpp oracle.cpp grasp_active.cpp grasp_single.cpp
  grasp_transfer.cpp grasp_ceiling.cpp learners.cpp cornell_data.cpp cornell.cpp)
target_include_directories(smoothbeta_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# OpenCV's machine-learning module: the standard learners the Cornell benchmark shows beside
# the model (boosted trees, logistic regression, k nearest neighbours).
find_package(OpenCV 4 REQUIRED COMPONENTS ml)
target_link_libraries(smoothbeta_experiments PUBLIC smoothbeta::core smoothbeta::vision
  nlohmann_json::nlohmann_json PRIVATE opencv_ml smoothbeta_flags)
# The plotting scripts are installed in <prefix>/share/smoothbeta/plots and found at run time
# relative to the running program (experiment.cpp: plot_script), unless SMOOTHBETA_PLOT_DIR
# says otherwise. The build tree gets a copy at the same place relative to build/bin, so one
# rule serves both.
include(GNUInstallDirs)
set(SMOOTHBETA_PLOT_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/smoothbeta/plots)
file(RELATIVE_PATH SMOOTHBETA_PLOT_RELDIR ${CMAKE_INSTALL_FULL_BINDIR}
  ${CMAKE_INSTALL_FULL_DATADIR}/smoothbeta/plots)
target_compile_definitions(smoothbeta_experiments PRIVATE
  SMOOTHBETA_PLOT_RELDIR="${SMOOTHBETA_PLOT_RELDIR}")
file(GLOB SMOOTHBETA_PLOT_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plots/*.py)
foreach(script IN LISTS SMOOTHBETA_PLOT_SCRIPTS)
  get_filename_component(name ${script} NAME)
  # Copied again whenever the script changes (configure_file re-runs CMake then).
  configure_file(${script} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${SMOOTHBETA_PLOT_RELDIR}/${name}
    COPYONLY)
endforeach()
install(FILES ${SMOOTHBETA_PLOT_SCRIPTS} DESTINATION ${SMOOTHBETA_PLOT_INSTALL_DIR})
# With the simulated world: trials by its hand where a view was rendered (oracle.hpp).
if(TARGET smoothbeta::sim)
  target_link_libraries(smoothbeta_experiments PUBLIC smoothbeta::sim)
  target_compile_definitions(smoothbeta_experiments PUBLIC SMOOTHBETA_HAVE_SIM=1)
endif()
