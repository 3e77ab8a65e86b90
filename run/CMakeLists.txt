# The one run loop of every mode, the solver contract, checkpoints, progress and signals.
add_library(sphfem_run loop.cc checkpoint.cc progress.cc parameters.cc solver.cc)
target_link_libraries(sphfem_run PUBLIC sphfem_analysis sphfem_scene sphfem_base)
# The picture renderer (tools/render.py) is found from the source tree.
target_compile_definitions(sphfem_run PRIVATE SPHFEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
