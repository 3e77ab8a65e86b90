// Google Benchmark of the FEM engine (not a test): one explicit central-difference step
// (ghost exchange, K u with the assembled stiffness, traction, velocity and displacement updates,
// energy sums) and the instability guard (check_state(), as the run loop calls it every step)
// on a plane-strain steel square meshed with n x n Q1 (or Q2) elements. Reports DoF-steps/s
// (items_per_second; per core with one thread). Threads: DEAL_II_NUM_THREADS (default: all
// cores). Run: DEAL_II_NUM_THREADS=1 build/bin/fem_bench
//
// solid_step: one step of the large-deformation solid (fem/solid.h: one-point Q1 with viscous
// hourglass control, bulk viscosity, Johnson-Cook OFHC copper with heating over Mie-Gruneisen)
// on a 1 mm plane-strain square of n x n elements in simple shear at 1e5 1/s, every element in
// plastic flow after the warm-up; element-steps/s per core (the solid runs one thread a rank).
//
// solid_impact: the contact and erosion's cost. Two plane-strain steel blocks (1 mm squares of
// n x n elements each, Johnson-Cook strength and fracture over Mie-Gruneisen), one at 720 m/s
// onto the other: variant 0 has neither contact nor erosion (the bodies welded where they
// touch, the plain FE step), 1 penalty contact between the separate meshes, 2 contact and
// erosion. The counter contact_share is the contact's part of the step (search, forces, the
// surfaces' gather); the erosion's cost is variant 2's time against variant 1's.
#include <fem/elastodynamics.h>
#include <fem/solid.h>

#include <deal.II/base/mpi.h>

#include <benchmark/benchmark.h>

#include <chrono>

using namespace sphfem;

namespace
{
  void fem_step(benchmark::State &state)
  {
    const unsigned int n      = state.range(0);
    const unsigned int degree = state.range(1);
    fem::BodyMesh      body;
    body.lower        = {{0.0, 0.0}};
    body.upper        = {{1.0, 1.0}};
    body.element_size = 1.0 / n;
    body.lower_faces  = {{fem::FaceType::fixed, fem::FaceType::roller}};
    body.upper_faces  = {{fem::FaceType::traction, fem::FaceType::free}};
    fem::SolverParameters parameters;
    parameters.degree = degree;
    fem::ExplicitElastodynamics solver(
      MPI_COMM_WORLD, {body}, {{7850.0, materials::LinearElastic::from_young_poisson(200e9, 0.3)}},
      parameters);
    solver.set_traction(0, std::make_shared<dealii::Functions::ConstantFunction<2>>(
                             std::vector<double>{1e6, 0.0}));
    const double dt = solver.stable_time_step().dt;
    solver.step(dt); // warm-up
    for (auto _ : state)
      {
        solver.step(dt);
        benchmark::DoNotOptimize(solver.check_state());
      }
    state.SetItemsProcessed(state.iterations() * solver.n_dofs());
    state.counters["n_dofs"] = solver.n_dofs();
  }

  void solid_step(benchmark::State &state)
  {
    const unsigned int n = state.range(0);
    fem::BodyMesh      body;
    body.lower        = {{0.0, 0.0}};
    body.upper        = {{1e-3, 1e-3}};
    body.element_size = 1e-3 / n;
    fem::solid::Material copper;
    copper.density = 8960.0;
    copper.eos     = materials::EquationOfState(materials::MieGruneisen{8960.0, 3940.0, 1.49, 2.02});
    copper.strength.kind          = materials::StrengthModel::Kind::johnson_cook;
    copper.strength.shear_modulus = 46e9;
    copper.strength.specific_heat = 383.0;
    fem::ExplicitSolid solid(MPI_COMM_WORLD, {body}, {copper}, fem::SolidParameters());
    solid.set_initial_velocity([](const dealii::Point<2> &x, unsigned int) {
      return dealii::Tensor<1, 2>({1e5 * x[1], 0.0});
    });
    for (unsigned int k = 0; k < 50; ++k) // warm-up: into plastic flow
      solid.step(solid.stable_time_step().dt);
    for (auto _ : state)
      {
        solid.step(solid.stable_time_step().dt);
        benchmark::DoNotOptimize(solid.check_state());
      }
    state.SetItemsProcessed(state.iterations() * solid.n_cells());
    state.counters["n_cells"]            = solid.n_cells();
    state.counters["max_plastic_strain"] = solid.max_plastic_strain();
  }

  void solid_impact(benchmark::State &state)
  {
    const unsigned int    n       = state.range(0);
    const unsigned int    variant = state.range(1);
    std::vector<fem::BodyMesh> bodies(2);
    for (unsigned int b = 0; b < 2; ++b)
      {
        bodies[b].lower        = {{0.0, b * 1e-3}};
        bodies[b].upper        = {{1e-3, (b + 1) * 1e-3}};
        bodies[b].element_size = 1e-3 / n;
      }
    fem::solid::Material steel;
    steel.density = 7900.0;
    steel.eos     = materials::EquationOfState(materials::MieGruneisen{7900.0, 4570.0, 1.49, 1.93});
    steel.strength.kind          = materials::StrengthModel::Kind::johnson_cook;
    steel.strength.shear_modulus = 80e9;
    steel.strength.specific_heat = 477.0;
    steel.strength.johnson_cook  = {792e6, 510e6, 0.26, 0.014, 1.03, 1.0, 293.0, 1793.0};
    steel.strength.failure       = materials::StrengthModel::Failure::johnson_cook;
    steel.strength.fracture      = {0.05, 3.44, -2.12, 0.002, 0.61, 1.0};
    steel.strength.minimum_pressure = -3e9;
    fem::SolidParameters p;
    p.contact.enabled = variant >= 1;
    p.erosion.enabled = variant >= 2;
    p.erosion.dt_ratio = 0.1;
    fem::ExplicitSolid solid(MPI_COMM_WORLD, bodies, {steel, steel}, p);
    solid.set_initial_velocity([](const dealii::Point<2> &, unsigned int body) {
      return dealii::Tensor<1, 2>({0.0, body == 1 ? -720.0 : 0.0});
    });
    for (unsigned int k = 0; k < 100; ++k) // warm-up: the bodies in contact, the shock running
      solid.step(solid.stable_time_step().dt);
    const double contact_before = solid.contact_seconds();
    const auto   start          = std::chrono::steady_clock::now();
    for (auto _ : state)
      {
        solid.step(solid.stable_time_step().dt);
        benchmark::DoNotOptimize(solid.check_state());
      }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetItemsProcessed(state.iterations() * solid.n_cells());
    state.counters["n_cells"]       = solid.n_cells();
    state.counters["contact_share"] = (solid.contact_seconds() - contact_before) / seconds;
    state.counters["n_contacts"]    = solid.n_contacts();
    state.counters["n_eroded"]      = solid.n_eroded();
  }
} // namespace

// The solid: 1e4 and 1e5 elements.
BENCHMARK(solid_step)->Arg(100)->Arg(316)->Unit(benchmark::kMicrosecond)->UseRealTime();
// Contact and erosion: 2 x 50^2 and 2 x 150^2 elements, the three variants.
BENCHMARK(solid_impact)->ArgsProduct({{50, 150}, {0, 1, 2}})->Unit(benchmark::kMicrosecond)->UseRealTime();

// Q1: 1e4, 1e5, 1e6 DoFs (n = 70, 223, 707); Q2 at about 1e5 DoFs (n = 111).
BENCHMARK(fem_step)->Args({70, 1})->Args({223, 1})->Args({707, 1})->Args({111, 2})
  ->Unit(benchmark::kMicrosecond)->UseRealTime();

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, dealii::numbers::invalid_unsigned_int);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
