add_library(sphfem_analytic riemann_exact.cc)
