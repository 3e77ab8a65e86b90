/**
 * Micro-benchmarks of the SPH core: the neighbour search, the rate evaluation (pair loop, first
 * and second order) and a full kick-drift-kick step, in 1D, 2D and 3D, for a gas and for a
 * Johnson-Cook steel (solid_step: the deviator, its reconstruction, the shear contact and the
 * return mapping; 2D plane strain and 3D with all six components). items_per_second is
 * particles per second of wall time: for the step benchmarks particle-steps/s, per core with
 * one thread. Threads: DEAL_II_NUM_THREADS (default: all cores).
 *
 *   DEAL_II_NUM_THREADS=1 build/bin/sph_bench [--benchmark_filter=step]
 */
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

using namespace sphfem;

namespace
{
  /// A periodic gas lattice (slightly jittered, with a smooth pressure wave) of about n particles.
  template <int dim>
  sph::ParticleData<dim> make_particles(const unsigned int n, sph::Domain<dim> &domain)
  {
    const auto   per_side = static_cast<unsigned int>(std::round(std::pow(n, 1.0 / dim)));
    const double dx       = 1.0 / per_side;
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> jitter(-0.05 * dx, 0.05 * dx);
    sph::ParticleData<dim>                 p;
    const unsigned int                     total = std::pow(per_side, dim);
    for (unsigned int k = 0; k < total; ++k)
      {
        sph::Vector<dim> x;
        unsigned int     rest = k;
        for (unsigned int d = 0; d < dim; ++d)
          {
            x[d] = (rest % per_side + 0.5) * dx + jitter(rng);
            rest /= per_side;
          }
        const double pressure = 1.0 + 0.1 * std::sin(2 * M_PI * x[0]);
        p.add(x, sph::Vector<dim>(), std::pow(dx, dim), 1.0, pressure / 0.4, 0, 0);
      }
    for (unsigned int d = 0; d < dim; ++d)
      {
        domain.lower[d] = 0.0;
        domain.upper[d] = 1.0;
        domain.type[d]  = {sph::BoundaryType::periodic, sph::BoundaryType::periodic};
      }
    return p;
  }

  const std::vector<materials::EquationOfState> gas{materials::EquationOfState(materials::IdealGas{1.4})};

  template <int dim>
  void neighbour_search(benchmark::State &state)
  {
    sph::Domain<dim> domain;
    auto             p = make_particles<dim>(state.range(0), domain);
    std::vector<double> h(p.size(), 1.5 * std::pow(1.0 / p.size(), 1.0 / dim));
    std::vector<sph::Pair> pairs;
    sph::CellList<dim>     cells;
    for (auto _ : state)
      {
        cells.find_pairs(p.position, h, p.size(), 2.0, domain.periodicity(), pairs);
        benchmark::DoNotOptimize(pairs.data());
      }
    state.SetItemsProcessed(state.iterations() * p.size());
    state.counters["pairs_per_particle"] = double(pairs.size()) / p.size();
  }

  template <int dim, sph::Reconstruction order>
  void rates(benchmark::State &state)
  {
    sph::Domain<dim> domain;
    auto             p = make_particles<dim>(state.range(0), domain);
    sph::SchemeParameters scheme;
    scheme.reconstruction = order;
    scheme.smoothing_factor = 1.5;
    sph::RiemannHydro<dim> hydro(scheme, gas, domain);
    sph::Rates<dim>        r;
    for (auto _ : state)
      {
        hydro.compute_rates(p, r);
        benchmark::DoNotOptimize(r.force.data());
      }
    state.SetItemsProcessed(state.iterations() * p.size());
  }

  /// Args: the number of particles, and (optional) the Verlet list's skin in per cent of h.
  template <int dim, sph::Reconstruction order>
  void step(benchmark::State &state)
  {
    sph::Domain<dim> domain;
    auto             p = make_particles<dim>(state.range(0), domain);
    sph::SchemeParameters scheme;
    scheme.reconstruction = order;
    scheme.smoothing_factor = 1.5;
    if (state.range(1) >= 0)
      scheme.neighbour_skin = 0.01 * state.range(1);
    sph::RiemannHydro<dim>    hydro(scheme, gas, domain);
    sph::KickDriftKick<dim>   integrator(hydro, domain);
    integrator.initialize(p);
    const double dt = integrator.stable_time_step(p).dt;
    integrator.step(p, dt); // warm-up: the first step allocates the step's work arrays
    const std::size_t searches = hydro.n_neighbour_searches();
    for (auto _ : state)
      integrator.step(p, dt);
    state.SetItemsProcessed(state.iterations() * p.size());
    state.counters["steps_per_search"] =
      double(state.iterations()) / std::max<double>(1.0, hydro.n_neighbour_searches() - searches);
  }

  /**
   * The full step of a Johnson-Cook steel (4340, as the paper's case with strength) on the
   * periodic lattice of make_particles() scaled to a 1 mm box, at steel's density, with a
   * shear velocity field v_1 = 20 sin(2 pi x_0 / L) m/s that loads the deviator (yielding
   * where the flow stress is passed) and a pressure wave.
   */
  template <int dim>
  void solid_step(benchmark::State &state)
  {
    sph::Domain<dim> domain;
    auto             p = make_particles<dim>(state.range(0), domain);
    const double     L = 1e-3, rho = 7900.0;
    const double     dx = L * std::pow(1.0 / p.size(), 1.0 / dim);
    for (unsigned int i = 0; i < p.size(); ++i)
      {
        p.position[i] *= L;
        p.mass[i]    = rho * std::pow(dx, dim);
        p.density[i] = rho * (1.0 + 1e-3 * std::sin(2 * M_PI * p.position[i][0] / L));
        p.internal_energy[i] = 0.0;
        p.velocity[i][1]     = 20.0 * std::sin(2 * M_PI * p.position[i][0] / L);
      }
    for (unsigned int d = 0; d < dim; ++d)
      domain.upper[d] = L;
    const std::vector<materials::EquationOfState> steel{
      materials::EquationOfState(materials::MieGruneisen{rho, 4570.0, 1.49, 1.93})};
    materials::StrengthModel jc;
    jc.kind             = materials::StrengthModel::Kind::johnson_cook;
    jc.shear_modulus    = 80e9;
    jc.johnson_cook     = {792e6, 510e6, 0.26, 0.014, 1.03, 1.0, 293.0, 1793.0};
    jc.specific_heat    = 477.0;
    jc.minimum_pressure = -3e9;
    sph::SchemeParameters scheme;
    scheme.smoothing_factor = 1.5;
    scheme.impedance        = sph::Impedance::shock;
    sph::RiemannHydro<dim>  hydro(scheme, steel, domain, {jc});
    sph::KickDriftKick<dim> integrator(hydro, domain);
    integrator.initialize(p);
    const double dt = integrator.stable_time_step(p).dt;
    integrator.step(p, dt);
    for (auto _ : state)
      integrator.step(p, dt);
    state.SetItemsProcessed(state.iterations() * p.size());
  }
} // namespace

BENCHMARK(neighbour_search<1>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(neighbour_search<2>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(rates<1, sph::Reconstruction::first_order>)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(rates<2, sph::Reconstruction::first_order>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(rates<2, sph::Reconstruction::second_order>)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(step<1, sph::Reconstruction::second_order>)->Args({100000, -1})->Unit(benchmark::kMillisecond)->UseRealTime();
// The full 2D step at 1e4 / 1e5 / 1e6 particles with the default skin (-1), and at 1e5 with a
// search every step (skin 0) and other skins, for comparison. Every size runs the same 20 steps
// from the same start (a fixed count: the flow speeds up as the wave evolves, and with it the
// searches; a count set by the timer would time other steps at every size), and 1e4 also 150
// steps, further on, where its list is searched every ~7 steps.
BENCHMARK(step<2, sph::Reconstruction::second_order>)
  ->Args({10000, -1})->Args({100000, -1})->Args({1000000, -1})
  ->Args({100000, 0})->Args({100000, 15})->Args({100000, 50})->Iterations(20)
  ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(step<2, sph::Reconstruction::second_order>)->Args({10000, -1})->Iterations(150)
  ->Unit(benchmark::kMillisecond)->UseRealTime();

// 3D (issue 22): the gas step and the solid steps in 2D and 3D at 1e5 particles, 20 steps each.
BENCHMARK(step<3, sph::Reconstruction::second_order>)->Args({100000, -1})->Iterations(20)
  ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(solid_step<2>)->Arg(100000)->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(solid_step<3>)->Arg(100000)->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
