# Google Benchmark micro-benchmarks (not tests), left out of the default build (the test command
# must fit CI): cmake --build build --target benchmarks, then build/bin/sph_bench, ...
add_executable(sph_bench EXCLUDE_FROM_ALL sph_bench.cc)
target_link_libraries(sph_bench PRIVATE sphfem_sph benchmark::benchmark)
# build/bin/fem_bench: one explicit FEM step, DoF-steps/s per core
add_executable(fem_bench EXCLUDE_FROM_ALL fem_bench.cc)
target_link_libraries(fem_bench PRIVATE sphfem_fem benchmark::benchmark)
# build/bin/coupling_bench: the SPH-FEM exchange through the interface layer
add_executable(coupling_bench EXCLUDE_FROM_ALL coupling_bench.cc)
target_link_libraries(coupling_bench PRIVATE sphfem_coupling benchmark::benchmark)
add_custom_target(benchmarks DEPENDS sph_bench fem_bench coupling_bench)
