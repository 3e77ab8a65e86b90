// A closed or periodic Riemann-SPH run conserves mass, momentum and energy to 1e-10 relative
// over 1000 steps, in every scheme variant.
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace sphfem;

namespace
{
  struct Totals
  {
    double          mass = 0, energy = 0, scale = 0;
    sph::Vector<2>  momentum;
  };

  Totals totals(const sph::ParticleData<2> &p)
  {
    Totals t;
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        t.mass += p.mass[i];
        t.energy += p.mass[i] * (p.internal_energy[i] + 0.5 * p.velocity[i].norm_square());
        t.momentum += p.mass[i] * p.velocity[i];
        t.scale += p.mass[i] * p.velocity[i].norm();
      }
    return t;
  }

  /// A 2D gas block with a pressure bump and random velocities, 1000 steps.
  void run(const sph::SchemeParameters &scheme, const sph::BoundaryType boundary)
  {
    const unsigned int n = 20;
    const double       dx = 1.0 / n;
    std::mt19937       rng(42);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    sph::ParticleData<2> p;
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int b = 0; b < n; ++b)
        {
          const sph::Vector<2> x({(a + 0.5) * dx, (b + 0.5) * dx});
          const double         r2   = (x - sph::Vector<2>({0.5, 0.5})).norm_square();
          const double         pres = 1.0 + 2.0 * std::exp(-r2 / 0.02);
          p.add(x, sph::Vector<2>({u(rng), u(rng)}), dx * dx, 1.0, pres / 0.4, 0, 0);
        }
    sph::Domain<2> domain;
    domain.lower = sph::Vector<2>({0.0, 0.0});
    domain.upper = sph::Vector<2>({1.0, 1.0});
    for (auto &t : domain.type)
      t = {boundary, boundary};
    const std::vector<materials::EquationOfState> eos{materials::EquationOfState(materials::IdealGas{1.4})};
    sph::RiemannHydro<2>  hydro(scheme, eos, domain);
    sph::KickDriftKick<2> integrator(hydro, domain);
    integrator.initialize(p);
    const Totals before = totals(p);
    for (unsigned int step = 0; step < 1000; ++step)
      integrator.step(p, integrator.stable_time_step(p).dt);
    const Totals after = totals(p);

    EXPECT_NEAR(after.mass / before.mass, 1.0, 1e-14);
    EXPECT_NEAR(after.energy / before.energy, 1.0, 1e-10);
    const sph::Vector<2> dp = after.momentum - before.momentum - integrator.wall_impulse();
    EXPECT_LT(dp.norm() / before.scale, 1e-10);
    if (boundary == sph::BoundaryType::periodic)
      {
        EXPECT_LT((after.momentum - before.momentum).norm() / before.scale, 1e-10);
      }
    // Something happened: the pressure bump has spread.
    double p_max = 0;
    for (unsigned int i = 0; i < p.n_real; ++i)
      p_max = std::max(p_max, p.pressure[i]);
    EXPECT_LT(p_max, 2.5);
  }

  /// A 2D steel block (Mie-Gruneisen, elastic-perfectly-plastic) with random velocities of
  /// 200 m/s, 500 steps: the deviator's work goes to the internal energy through the same pair
  /// forces, so energy and momentum stay exact; some particles must yield.
  void run_solid(const sph::BoundaryType boundary, const sph::SchemeParameters &scheme = {})
  {
    const unsigned int n = 20;
    const double       dx = 1e-3;
    std::mt19937       rng(7);
    std::uniform_real_distribution<double> u(-200.0, 200.0);
    sph::ParticleData<2> p;
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int b = 0; b < n; ++b)
        p.add(sph::Vector<2>({(a + 0.5) * dx, (b + 0.5) * dx}), sph::Vector<2>({u(rng), u(rng)}),
              7900.0 * dx * dx, 7900.0, 1e3, 0, 0);
    sph::Domain<2> domain;
    domain.lower = sph::Vector<2>({0.0, 0.0});
    domain.upper = sph::Vector<2>({n * dx, n * dx});
    for (auto &t : domain.type)
      t = {boundary, boundary};
    const std::vector<materials::EquationOfState> eos{
      materials::EquationOfState(materials::MieGruneisen{7900.0, 4570.0, 1.49, 1.93})};
    materials::StrengthModel strength;
    strength.kind          = materials::StrengthModel::Kind::perfectly_plastic;
    strength.shear_modulus = 80e9;
    strength.yield_stress  = 0.5e9;
    sph::RiemannHydro<2>  hydro(scheme, eos, domain, {strength});
    sph::KickDriftKick<2> integrator(hydro, domain);
    integrator.initialize(p);
    const Totals before = totals(p);
    for (unsigned int step = 0; step < 500; ++step)
      integrator.step(p, integrator.stable_time_step(p).dt);
    const Totals after = totals(p);
    EXPECT_NEAR(after.energy / before.energy, 1.0, 1e-10);
    const sph::Vector<2> dp = after.momentum - before.momentum - integrator.wall_impulse();
    EXPECT_LT(dp.norm() / before.scale, 1e-10);
    double max_plastic = 0.0, max_mises = 0.0;
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        max_plastic = std::max(max_plastic, p.plastic_strain[i]);
        max_mises   = std::max(max_mises, p.deviator[i].von_mises());
      }
    EXPECT_GT(max_plastic, 0.0);
    EXPECT_LT(max_mises, 0.5e9 * (1.0 + 1e-12));
  }
} // namespace

TEST(Conservation, SolidWithStrengthPeriodic)
{
  run_solid(sph::BoundaryType::periodic);
}

TEST(Conservation, SolidWithStrengthInAClosedBox)
{
  run_solid(sph::BoundaryType::wall);
}

// A clamped face (no-slip mirror images) takes force but does no work: the power of the pairs
// with its images is taken at the clamp's velocity, zero. Energy stays exact, momentum
// changes by the clamps' impulse only.
TEST(Conservation, SolidWithStrengthInAClampedBox)
{
  run_solid(sph::BoundaryType::clamped);
}

// The corrected forces act on (B_i + B_j) e / 2 instead of e, equal and opposite on the two
// particles of a pair: momentum and energy stay exact (periodic, and against walls).
TEST(Conservation, SolidWithCorrectedForces)
{
  sph::SchemeParameters s;
  s.corrected_forces = true;
  run_solid(sph::BoundaryType::periodic, s);
  run_solid(sph::BoundaryType::wall, s);
}

TEST(Conservation, PeriodicFirstOrder)
{
  sph::SchemeParameters s;
  s.reconstruction = sph::Reconstruction::first_order;
  run(s, sph::BoundaryType::periodic);
}

TEST(Conservation, PeriodicSecondOrderShockImpedance)
{
  sph::SchemeParameters s;
  s.impedance = sph::Impedance::shock;
  run(s, sph::BoundaryType::periodic);
}

TEST(Conservation, PeriodicLowDissipationMinmod)
{
  sph::SchemeParameters s;
  s.dissipation = sph::Dissipation::low;
  s.limiter     = sph::Limiter::minmod;
  run(s, sph::BoundaryType::periodic);
}

TEST(Conservation, ClosedBoxWithMirrorWalls)
{
  // Walls do no work (U* = 0 against a mirror image): energy is conserved; momentum changes
  // only by the walls' impulse.
  run(sph::SchemeParameters(), sph::BoundaryType::wall);
}

TEST(Conservation, CorrectedForcesAndContinuity)
{
  // The kernel-corrected continuity changes only the density rate: mass, momentum and energy
  // stay exact, for gas and solid, periodic and between walls.
  sph::SchemeParameters s;
  s.corrected_forces     = true;
  s.corrected_continuity = true;
  s.impedance            = sph::Impedance::shock;
  run(s, sph::BoundaryType::periodic);
  run(s, sph::BoundaryType::wall);
  run_solid(sph::BoundaryType::periodic, s);
}

namespace
{
  /// The largest relative error of -drho/dt / rho against div v = tr A for the interior
  /// particles of a jittered 2D lattice moving with v = A x (uniform density and pressure).
  double divergence_error(const bool corrected)
  {
    const unsigned int n  = 24;
    const double       dx = 1.0 / n;
    std::mt19937       rng(3);
    std::uniform_real_distribution<double> jitter(-0.15 * dx, 0.15 * dx);
    const double a[2][2] = {{0.3, -0.2}, {0.5, -0.1}}; // div v = 0.2, with rotation and shear
    sph::ParticleData<2> p;
    for (unsigned int i = 0; i < n; ++i)
      for (unsigned int j = 0; j < n; ++j)
        {
          const sph::Vector<2> x({(i + 0.5) * dx + jitter(rng), (j + 0.5) * dx + jitter(rng)});
          const sph::Vector<2> v({a[0][0] * x[0] + a[0][1] * x[1], a[1][0] * x[0] + a[1][1] * x[1]});
          p.add(x, v, dx * dx, 1.0, 2.5, 0, 0);
        }
    sph::Domain<2> domain;
    domain.lower = sph::Vector<2>({-1.0, -1.0});
    domain.upper = sph::Vector<2>({2.0, 2.0});
    for (auto &t : domain.type)
      t = {sph::BoundaryType::free, sph::BoundaryType::free};
    sph::SchemeParameters scheme;
    scheme.smoothing_factor     = 1.2;
    scheme.corrected_continuity = corrected;
    const std::vector<materials::EquationOfState> eos{materials::EquationOfState(materials::IdealGas{1.4})};
    sph::RiemannHydro<2> hydro(scheme, eos, domain);
    sph::Rates<2>        rates;
    hydro.compute_rates(p, rates);
    double error = 0.0;
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        const auto &x = p.position[i];
        if (std::min({x[0], x[1], 1.0 - x[0], 1.0 - x[1]}) < 4.0 * dx)
          continue; // a full kernel support (2 h = 2.4 dx) inside the lattice
        error = std::max(error, std::abs(-rates.density_rate[i] / p.density[i] / 0.2 - 1.0));
      }
    return error;
  }
} // namespace

TEST(CorrectedContinuity, ExactDivergenceOfALinearVelocityField)
{
  // With B = M^-1 the continuity sum is exact for a linear field on any arrangement; the
  // plain sum is off by the kernel moment (0.991 on the square lattice at eta 1.2) and by the
  // jitter.
  EXPECT_LT(divergence_error(true), 1e-10);
  EXPECT_GT(divergence_error(false), 5e-3);
}
