// Solids in plane-strain Riemann-SPH: the tangential (shear) Riemann problem carries a shear
// wave at c_s = sqrt(G / rho), and the tensile instability with and without the artificial
// stress remedy.
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

using namespace sphfem;

namespace
{
  constexpr double rho0 = 7900.0, c0 = 4570.0, shear = 80e9;

  struct Block
  {
    sph::ParticleData<2>                    particles;
    sph::Domain<2>                          domain;
    std::vector<materials::EquationOfState> eos{
      materials::EquationOfState(materials::MieGruneisen{rho0, c0, 1.49, 1.93})};
    std::vector<materials::StrengthModel> strength;
    double                                dx;

    /// n_x x n_y particles of spacing dx, periodic in both directions, elastic.
    Block(const unsigned int n_x, const unsigned int n_y, const double dx, const double density)
      : dx(dx)
    {
      for (unsigned int a = 0; a < n_x; ++a)
        for (unsigned int b = 0; b < n_y; ++b)
          particles.add(sph::Vector<2>({(a + 0.5) * dx, (b + 0.5) * dx}), sph::Vector<2>(),
                        density * dx * dx, density, 0.0, 0, 0);
      domain.lower = sph::Vector<2>({0.0, 0.0});
      domain.upper = sph::Vector<2>({n_x * dx, n_y * dx});
      for (auto &t : domain.type)
        t = {sph::BoundaryType::periodic, sph::BoundaryType::periodic};
      materials::StrengthModel elastic;
      elastic.kind          = materials::StrengthModel::Kind::elastic;
      elastic.shear_modulus = shear;
      strength.push_back(elastic);
    }
  };

  double min_pair_distance(const sph::ParticleData<2> &p, const sph::Domain<2> &domain)
  {
    const auto periodicity = domain.periodicity();
    double     d_min       = 1e300;
    for (unsigned int i = 0; i < p.n_real; ++i)
      for (unsigned int j = i + 1; j < p.n_real; ++j)
        d_min = std::min(d_min, periodicity.separation(p.position[i], p.position[j]).norm());
    return d_min;
  }
} // namespace

// A standing shear wave v_y = v0 sin(2 pi x / L) in a periodic elastic block: the amplitude
// a(t) = sum v_y sin(k x) / sum sin^2(k x) goes as v0 cos(2 pi t / T), T = L / c_s. The period
// from the first two zero crossings of a(t) must be within 1 % of L / c_s (40 particles per
// wavelength).
TEST(ShearWave, PeriodFromTheTangentialRiemannProblem)
{
  const unsigned int n = 40;
  const double       L = 1e-3, v0 = 0.1, k = 2.0 * M_PI / L;
  Block              block(n, 8, L / n, rho0);
  for (unsigned int i = 0; i < block.particles.n_real; ++i)
    block.particles.velocity[i][1] = v0 * std::sin(k * block.particles.position[i][0]);
  sph::SchemeParameters scheme;
  scheme.smoothing_factor = 1.5;
  sph::RiemannHydro<2>  hydro(scheme, block.eos, block.domain, block.strength);
  sph::KickDriftKick<2> integrator(hydro, block.domain);
  integrator.initialize(block.particles);

  auto amplitude = [&]() {
    double num = 0.0, den = 0.0;
    for (unsigned int i = 0; i < block.particles.n_real; ++i)
      {
        const double s = std::sin(k * block.particles.position[i][0]);
        num += block.particles.velocity[i][1] * s;
        den += s * s;
      }
    return num / den;
  };
  const double        period = L / std::sqrt(shear / rho0);
  double              t = 0.0, a_old = amplitude();
  std::vector<double> crossings;
  while (t < 1.2 * period && crossings.size() < 2)
    {
      const double dt = integrator.stable_time_step(block.particles).dt;
      integrator.step(block.particles, dt);
      t += dt;
      const double a = amplitude();
      if ((a < 0.0) != (a_old < 0.0))
        crossings.push_back(t - dt * a / (a - a_old));
      a_old = a;
    }
  ASSERT_EQ(crossings.size(), 2u);
  const double ratio = 2.0 * (crossings[1] - crossings[0]) / period;
  std::cout << "shear wave: period / (L / c_s) = " << ratio << std::endl;
  EXPECT_NEAR(ratio, 1.0, 0.01);
}

namespace
{
  /// Min pair distance / dx after a block under uniform tension (density 0.99 rho0, p about
  /// -1.6 GPa, positions perturbed by 1 % of dx) has run for 20 transit times of a 20 dx box.
  double clumping(const double artificial_stress, const bool with_strength, const double eta,
                  const double transits = 20.0)
  {
    Block              block(20, 20, 1e-5, 0.99 * rho0);
    std::mt19937       rng(7);
    std::uniform_real_distribution<double> u(-0.01, 0.01);
    for (unsigned int i = 0; i < block.particles.n_real; ++i)
      for (unsigned int d = 0; d < 2; ++d)
        block.particles.position[i][d] += u(rng) * block.dx;
    if (!with_strength)
      block.strength.clear();
    sph::SchemeParameters scheme;
    scheme.smoothing_factor  = eta;
    scheme.artificial_stress = artificial_stress;
    sph::RiemannHydro<2>  hydro(scheme, block.eos, block.domain, block.strength);
    sph::KickDriftKick<2> integrator(hydro, block.domain);
    integrator.initialize(block.particles);
    const double end = transits * 20.0 * block.dx / c0;
    for (double t = 0.0; t < end;)
      {
        const double dt = integrator.stable_time_step(block.particles).dt;
        integrator.step(block.particles, dt);
        t += dt;
      }
    return min_pair_distance(block.particles, block.domain) / block.dx;
  }
} // namespace

// The tensile instability: in uniform tension the particles of a slightly perturbed lattice
// pair up (measured minimum distance after 20 transit times, eta 1.5: 0.80 dx elastic, 0.67 dx
// hydrodynamic; it then stays there, 0.76 / 0.67 after 60 transits: the Riemann dissipation
// stops the clumping from collapsing, but does not prevent it). The artificial stress
// (eps 0.3, n 4) keeps the lattice: 0.98 / 0.96 dx after 20 transits (0.86 / 0.81 after 60).
TEST(TensileInstability, ClumpsWithoutTheRemedyAndNotWithIt)
{
  for (const bool with_strength : {true, false})
    {
      SCOPED_TRACE(with_strength ? "elastic" : "hydrodynamic");
      const double plain  = clumping(0.0, with_strength, 1.5);
      const double remedy = clumping(0.3, with_strength, 1.5);
      EXPECT_LT(plain, 0.85);
      EXPECT_GT(remedy, 0.93);
    }
}
