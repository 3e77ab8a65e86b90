# Google Benchmark micro-benchmarks (not tests): build/bin/sph_bench
add_executable(sph_bench sph_bench.cc)
target_link_libraries(sph_bench PRIVATE sphfem_sph benchmark::benchmark)
