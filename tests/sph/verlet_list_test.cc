// The Verlet list (SPH/Neighbour skin, sph/riemann_hydro.h): a run that reuses its pair list
// until a pair could have come into the support from beyond it ends where a run with a search
// every evaluation ends, to round-off, with walls (frozen ghost images) and periodic faces, in
// a slow flow (long-lived lists) and a collision at the sound speed (lists of a step or two).
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

using namespace sphfem;

namespace
{
  struct Outcome
  {
    std::map<unsigned int, sph::Vector<2>> position, velocity; ///< by particle id
    std::size_t                            n_searches = 0;
  };

  /// Two gas blocks meeting at +-speed (in units of the sound speed, about 1.2), with jittered
  /// lattices, `steps` steps of the step the first evaluation allows.
  Outcome run(const double skin, const double speed, const sph::BoundaryType boundary,
              const unsigned int steps)
  {
    const unsigned int n  = 24;
    const double       dx = 1.0 / n;
    std::mt19937       rng(3);
    std::uniform_real_distribution<double> jitter(-0.1 * dx, 0.1 * dx);
    sph::ParticleData<2> p;
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int b = 0; b < n; ++b)
        {
          const sph::Vector<2> x({(a + 0.5) * dx + jitter(rng), (b + 0.5) * dx + jitter(rng)});
          const double         side = x[0] < 0.5 ? 1.0 : -1.0;
          p.add(x, sph::Vector<2>({side * speed, 0.3 * speed * std::sin(2 * M_PI * x[1])}), dx * dx,
                1.0, 2.5, 0, 0);
        }
    sph::Domain<2> domain;
    domain.lower = sph::Vector<2>({0.0, 0.0});
    domain.upper = sph::Vector<2>({1.0, 1.0});
    domain.type[0] = {boundary, boundary};
    domain.type[1] = {sph::BoundaryType::periodic, sph::BoundaryType::periodic};
    sph::SchemeParameters scheme;
    scheme.neighbour_skin = skin;
    const std::vector<materials::EquationOfState> eos{materials::EquationOfState(materials::IdealGas{1.4})};
    sph::RiemannHydro<2>  hydro(scheme, eos, domain);
    sph::KickDriftKick<2> integrator(hydro, domain);
    integrator.initialize(p);
    const double dt = integrator.stable_time_step(p).dt;
    for (unsigned int s = 0; s < steps; ++s)
      integrator.step(p, dt);
    Outcome out;
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        out.position[p.id[i]] = p.position[i];
        out.velocity[p.id[i]] = p.velocity[i];
      }
    out.n_searches = hydro.n_neighbour_searches();
    return out;
  }

  /// The largest difference of positions (per spacing) and velocities (per speed).
  void expect_same(const Outcome &a, const Outcome &b, const double speed)
  {
    ASSERT_EQ(a.position.size(), b.position.size());
    double dx = 0, dv = 0;
    for (const auto &[id, x] : a.position)
      {
        dx = std::max(dx, (x - b.position.at(id)).norm() * 24.0);
        dv = std::max(dv, (a.velocity.at(id) - b.velocity.at(id)).norm() / speed);
      }
    EXPECT_LT(dx, 1e-9);
    EXPECT_LT(dv, 1e-9);
  }
} // namespace

TEST(VerletList, SlowFlowKeepsItsListsAndEndsAsASearchEveryStep)
{
  const unsigned int steps = 150;
  const Outcome      every = run(0.0, 0.05, sph::BoundaryType::wall, steps);
  const Outcome      list  = run(0.3, 0.05, sph::BoundaryType::wall, steps);
  EXPECT_EQ(every.n_searches, steps + 1);
  // Lists live several steps (the renumbering every 25 steps starts one too) ...
  EXPECT_LT(list.n_searches, (steps + 1) / 4);
  expect_same(every, list, 0.05);
}

TEST(VerletList, CollisionAtTheSoundSpeedSearchesOftenAndEndsAsASearchEveryStep)
{
  const unsigned int steps = 100;
  const Outcome      every = run(0.0, 1.0, sph::BoundaryType::wall, steps);
  const Outcome      list  = run(0.3, 1.0, sph::BoundaryType::wall, steps);
  // ... and are searched again as soon as particles could have come into the support.
  EXPECT_GT(list.n_searches, steps / 10);
  expect_same(every, list, 1.0);
}

TEST(VerletList, PeriodicFacesAsASearchEveryStep)
{
  const unsigned int steps = 100;
  expect_same(run(0.0, 1.0, sph::BoundaryType::periodic, steps),
              run(0.5, 1.0, sph::BoundaryType::periodic, steps), 1.0);
}
