# The deal.II finite-element engine (meshes, explicit elastodynamics) and the FEM solver.
add_library(sphfem_fem mesh.cc dof_order.cc elastodynamics.cc parameters.cc scene_engine.cc solver.cc solid.cc contact.cc
            solid_solver.cc)
target_link_libraries(sphfem_fem PUBLIC sphfem_run sphfem_scene sphfem_materials sphfem_dealii)
