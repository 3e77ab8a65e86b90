add_library(sphfem_sph neighbour_search.cc riemann_hydro.cc boundaries.cc)
target_link_libraries(sphfem_sph PUBLIC sphfem_materials sphfem_dealii)
