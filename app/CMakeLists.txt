add_library(sphfem_app scene_parameters.cc bodies.cc sph_simulation.cc case_analysis.cc
  fem_simulation.cc fem_analysis.cc)

target_link_libraries(sphfem_app PUBLIC sphfem_base sphfem_sph sphfem_fem sphfem_analytic sphfem_coupling)
add_executable(sphfem main.cc)
target_link_libraries(sphfem PRIVATE sphfem_app)
