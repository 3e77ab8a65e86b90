# The case analyses: a run's record against the scene's reference solution.
add_library(sphfem_analysis analysis.cc parameters.cc record.cc)
target_link_libraries(sphfem_analysis PUBLIC sphfem_scene sphfem_analytic)
