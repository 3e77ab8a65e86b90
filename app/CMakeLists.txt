# The composition root: the scene with every module's entries, the solver of its mode, main.
add_library(sphfem_app scene_parameters.cc run_scene.cc)
target_link_libraries(sphfem_app PUBLIC sphfem_run sphfem_sph sphfem_fem sphfem_coupling sphfem_analysis)
add_executable(sphfem main.cc)
target_link_libraries(sphfem PRIVATE sphfem_app)
