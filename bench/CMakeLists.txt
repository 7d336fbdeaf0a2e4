find_package(benchmark REQUIRED)
add_executable(bench_micro micro.cpp)
target_link_libraries(bench_micro PRIVATE tribodem_core benchmark::benchmark tribodem_warnings)
