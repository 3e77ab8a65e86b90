# The SPH <-> FEM interface-particle adapter (DESIGN.md section 7).
add_library(sphfem_coupling interface_layer.cc)
target_link_libraries(sphfem_coupling PUBLIC sphfem_sph sphfem_fem)
