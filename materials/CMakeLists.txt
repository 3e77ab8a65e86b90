add_library(sphfem_materials eos.cc)
target_link_libraries(sphfem_materials PUBLIC sphfem_dealii)
