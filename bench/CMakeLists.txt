add_executable(smoothbeta_bench bench_main.cpp posterior_bench.cpp bandwidth_bench.cpp)
target_link_libraries(smoothbeta_bench PRIVATE smoothbeta::core benchmark::benchmark smoothbeta_flags)
