# The SPH <-> FEM interface-particle adapter (DESIGN.md section 7) and the hybrid solver.
add_library(sphfem_coupling interface_layer.cc parameters.cc hybrid_solver.cc conversion.cc particle_contact.cc adaptive_solver.cc)
target_link_libraries(sphfem_coupling PUBLIC sphfem_sph sphfem_fem)
