# Benchmarks are mostly scripts that drive the grainlab command side by side with peer codes
# (see bench/README.md). Compiled here: the machine's memory bandwidth, to tell memory-bound
# stages (bench/README.md, "What bounds the dense-sphere runs").
add_executable(memory_bandwidth memory_bandwidth.cpp)
target_link_libraries(memory_bandwidth PRIVATE OpenMP::OpenMP_CXX)
