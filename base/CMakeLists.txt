add_library(sphfem_base scene.cc output.cc state_registry.cc)
target_link_libraries(sphfem_base PUBLIC sphfem_dealii)
target_compile_definitions(sphfem_base PRIVATE SPHFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
