add_library(sphfem_materials eos.cc parameters.cc)
target_link_libraries(sphfem_materials PUBLIC sphfem_base)
