# libFuzzer targets (fuzz/README.md; `make fuzz`). libFuzzer comes with clang, so this folder is
# configured only with clang++ and SMOOTHBETA_FUZZ=ON, which also instruments every library for
# coverage (the top-level CMakeLists.txt).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SMOOTHBETA_FUZZ needs clang++ (libFuzzer): configure with "
    "-DCMAKE_CXX_COMPILER=clang++, as `make fuzz` does")
endif()

if(NOT SMOOTHBETA_BUILD_APPS)
  message(FATAL_ERROR "SMOOTHBETA_FUZZ needs SMOOTHBETA_BUILD_APPS (fuzz_image reads images as "
    "the command line does)")
endif()

add_library(smoothbeta_fuzz_util STATIC fuzz_util.cpp)
target_link_libraries(smoothbeta_fuzz_util PUBLIC smoothbeta::core PRIVATE smoothbeta_flags)

set(SMOOTHBETA_FUZZ_TARGETS csv npy model views image session CACHE INTERNAL "")
foreach(name IN LISTS SMOOTHBETA_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE smoothbeta_fuzz_util smoothbeta_flags)
endforeach()
target_link_libraries(fuzz_model PRIVATE Boost::boost)
target_link_libraries(fuzz_views PRIVATE smoothbeta::vision)
target_link_libraries(fuzz_session PRIVATE smoothbeta::session)
# The command line's image reading, compiled from apps/ (the object libraries there hold
# commands that need the other programs, so only the reading's two files).
target_sources(fuzz_image PRIVATE ${PROJECT_SOURCE_DIR}/apps/cli_image_read.cpp
  ${PROJECT_SOURCE_DIR}/apps/cli_image_file.cpp)
target_link_libraries(fuzz_image PRIVATE smoothbeta::vision)
list(TRANSFORM SMOOTHBETA_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE smoothbeta_fuzz_executables)
add_custom_target(fuzzers)
add_dependencies(fuzzers ${smoothbeta_fuzz_executables})

