add_library(sphfem_sph neighbour_search.cc distribution.cc riemann_hydro.cc boundaries.cc parameters.cc
  particle_system.cc solver.cc)
target_link_libraries(sphfem_sph PUBLIC sphfem_run sphfem_scene sphfem_materials sphfem_dealii)
