// Google Benchmark of the SPH-FEM coupling exchange (not a test): one step's exchange through
// the interface layer (coupling/interface_layer.h): update() gathers position, velocity,
// density and stress of every interface particle from the FE solution, apply_forces() scatters
// their SPH forces back to the FE nodes. A steel strip of 20 x m Q1 cells with three rows of
// interface particles along its face (3 m particles). items_per_second: interface
// particle-exchanges per second (one thread: the exchange is serial).
//
//   build/bin/coupling_bench
#include <coupling/interface_layer.h>
#include <fem/elastodynamics.h>

#include <deal.II/base/mpi.h>

#include <benchmark/benchmark.h>

using namespace sphfem;

namespace
{
  void exchange(benchmark::State &state)
  {
    const unsigned int m       = state.range(0);
    const double       spacing = 1e-3, face = 20 * spacing;
    fem::BodyMesh      mesh;
    mesh.lower        = {{0.0, 0.0}};
    mesh.upper        = {{face, m * spacing}};
    mesh.element_size = spacing;
    mesh.lower_faces  = {{fem::FaceType::fixed, fem::FaceType::roller}};
    mesh.upper_faces  = {{fem::FaceType::free, fem::FaceType::roller}};
    fem::ExplicitElastodynamics solver(
      MPI_COMM_WORLD, {mesh}, {{7850.0, materials::LinearElastic::from_young_poisson(200e9, 0.3)}},
      fem::SolverParameters());
    std::vector<coupling::InterfaceLayer::Site> sites;
    for (unsigned int row = 0; row < 3; ++row)
      for (unsigned int k = 0; k < m; ++k)
        {
          const dealii::Point<2> x(face - (row + 0.5) * spacing, (k + 0.5) * spacing);
          sites.push_back({x, spacing * spacing, 1.5 * spacing, 0, 0, x});
        }
    coupling::InterfaceLayer layer(solver, sites);
    auto &particles = layer.particles();
    particles.force.assign(particles.size(), sph::Vector<2>({1e3, 10.0}));
    particles.work.assign(particles.size(), 0.0);
    for (auto _ : state)
      {
        layer.update(solver);
        layer.apply_forces(solver, 1e-9);
        benchmark::DoNotOptimize(particles.velocity.data());
      }
    state.SetItemsProcessed(state.iterations() * particles.size());
    state.counters["n_interface_particles"] = particles.size();
  }
} // namespace

// 300, 3000 and 30000 interface particles.
BENCHMARK(exchange)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond)->UseRealTime();

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
