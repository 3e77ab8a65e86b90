# sphfem: Riemann-SPH / deal.II FEM hybrid code for high-velocity impact.
cmake_minimum_required(VERSION 3.16)

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
if(NOT DEAL_II_WITH_MPI)
  message(FATAL_ERROR "sphfem needs a deal.II built with MPI")
endif()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

project(sphfem LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)

# deal.II's imported targets (deal.ii, deal.ii.g) with their link interface.
include(${DEAL_II_TARGET_CONFIG})
# deal.II's interface target, picked Release/Debug to match our build type.
add_library(sphfem_dealii INTERFACE)
target_include_directories(sphfem_dealii SYSTEM INTERFACE ${DEAL_II_INCLUDE_DIRS})
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_link_libraries(sphfem_dealii INTERFACE ${DEAL_II_TARGET_DEBUG} MPI::MPI_CXX)
  target_compile_definitions(sphfem_dealii INTERFACE DEBUG)
else()
  target_link_libraries(sphfem_dealii INTERFACE ${DEAL_II_TARGET_RELEASE} MPI::MPI_CXX)
endif()

add_compile_options(-Wall -Wextra)
# SPHFEM_SANITIZE=ON: AddressSanitizer + UndefinedBehaviorSanitizer at -O0 (the quickest to
# build). scripts/test.sh builds it in build-sanitize/ and runs the unit tests of
# tests/CMakeLists.txt's SPHFEM_SANITIZE_TESTS there. Any report fails the test: UBSan does not
# recover, ASan stops at the first error. deal.II, MPI and HDF5 are not instrumented.
option(SPHFEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SPHFEM_SANITIZE)
  add_compile_options(-O0 -g1 -fno-omit-frame-pointer -fsanitize=address,undefined
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(CMAKE_BUILD_TYPE STREQUAL "Release")
  # -fno-math-errno: std::sqrt inline, without the errno branch. -ffp-contract=off: no fused
  # multiply-adds the source does not write, so that the pair loops' two-pair form gives the
  # bits of the one-pair form (base/simd.h) on any -march.
  add_compile_options(-O3 -march=x86-64-v2 -fno-math-errno -ffp-contract=off)
endif()

# One library per folder; folder = target = namespace = include prefix.
include_directories(${CMAKE_SOURCE_DIR})
add_subdirectory(base)
add_subdirectory(materials)
add_subdirectory(analytic)
add_subdirectory(scene)
add_subdirectory(analysis)
add_subdirectory(run)
add_subdirectory(sph)
add_subdirectory(fem)
add_subdirectory(coupling)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
