add_library(sphfem_app scene_parameters.cc bodies.cc sph_simulation.cc sph_checkpoint.cc run_management.cc case_analysis.cc
  fem_simulation.cc fem_analysis.cc fem_checkpoint.cc fem_output.cc hybrid_simulation.cc)

target_link_libraries(sphfem_app PUBLIC sphfem_base sphfem_sph sphfem_fem sphfem_analytic sphfem_coupling)
add_executable(sphfem main.cc)
target_link_libraries(sphfem PRIVATE sphfem_app)
# The picture renderer (tools/render.py) is found from the source tree.
target_compile_definitions(sphfem_app PRIVATE SPHFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
