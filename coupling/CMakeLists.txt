# The SPH <-> FEM interface-particle adapter (issue 5). An empty shell until then.
add_library(sphfem_coupling coupling.cc)
target_link_libraries(sphfem_coupling PUBLIC sphfem_sph sphfem_fem)
