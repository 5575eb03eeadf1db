# A project that uses an installed smoothbeta through its CMake package, as a user's would.
# tests/CMakeLists.txt installs smoothbeta into a temporary prefix and builds this against it.
cmake_minimum_required(VERSION 3.16)
project(smoothbeta_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(smoothbeta 0.1 REQUIRED)
add_executable(downstream ../library_example.cpp)
target_link_libraries(downstream PRIVATE smoothbeta::core)

# The simulated world, when the installation has it.
if(TARGET smoothbeta::sim)
  add_executable(downstream_sim sim_check.cpp)
  target_link_libraries(downstream_sim PRIVATE smoothbeta::sim)
endif()
