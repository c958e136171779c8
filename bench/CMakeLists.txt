# Benchmarks: each prints one JSON object with its baseline from the same run.
add_executable(otf-bench-drivers drivers_throughput.cpp)
target_link_libraries(otf-bench-drivers PRIVATE otforce::otforce_drivers)
add_dependencies(otf-bench-drivers otf-emu)
