# The deal.II finite-element engine: meshes and explicit elastodynamics.
add_library(sphfem_fem mesh.cc elastodynamics.cc)
target_link_libraries(sphfem_fem PUBLIC sphfem_materials sphfem_dealii)
