# What a scene describes whatever the solver: dimension, mode, geometry, domain, materials, bodies.
add_library(sphfem_scene scene.cc bodies.cc)
target_link_libraries(sphfem_scene PUBLIC sphfem_materials sphfem_base)
