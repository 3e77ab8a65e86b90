# The deal.II finite-element engine (issue 4). An empty shell until then.
add_library(sphfem_fem fem.cc)
target_link_libraries(sphfem_fem PUBLIC sphfem_dealii)
