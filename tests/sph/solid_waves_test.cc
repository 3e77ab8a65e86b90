// Solids in plane-strain Riemann-SPH: the tangential (shear) Riemann problem carries a shear
// wave at c_s = sqrt(G / rho), and the tensile instability with and without the artificial
// stress remedy.
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <gtest/gtest.h>

#include <array>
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
  /// The elastic steel of the 3D tests (Mie-Gruneisen pressure, elastic deviator, eta 1.5):
  /// the physics and its kick-drift-kick integrator in the domain.
  struct ElasticSteel3D
  {
    explicit ElasticSteel3D(const sph::Domain<3> &domain)
      : hydro(scheme(), {materials::EquationOfState(materials::MieGruneisen{rho0, c0, 1.49, 1.93})},
              domain, {elastic()})
      , integrator(hydro, domain)
    {}
    static sph::SchemeParameters scheme()
    {
      sph::SchemeParameters s;
      s.smoothing_factor = 1.5;
      return s;
    }
    static materials::StrengthModel elastic()
    {
      materials::StrengthModel m;
      m.kind          = materials::StrengthModel::Kind::elastic;
      m.shear_modulus = shear;
      return m;
    }
    sph::RiemannHydro<3>  hydro;
    sph::KickDriftKick<3> integrator;
  };
} // namespace

// The shear wave in 3D: v = v0 sin(2 pi z / L) (1, 1/2, 0), a standing wave along z polarised
// obliquely in x-y, in a periodic elastic block (8 x 8 x 40 particles): it lives on the S_xz
// and S_yz components alone, and both velocity components must oscillate with the period
// L / c_s, within 1 % (as in plane strain above).
TEST(ShearWave, ThreeDimensionalObliquePolarisation)
{
  const unsigned int n = 40, m = 8;
  const double       L = 1e-3, v0 = 0.1, k = 2.0 * M_PI / L, dx = L / n;
  sph::ParticleData<3> particles;
  for (unsigned int a = 0; a < m; ++a)
    for (unsigned int b = 0; b < m; ++b)
      for (unsigned int c = 0; c < n; ++c)
        {
          const double z = (c + 0.5) * dx;
          particles.add(sph::Vector<3>({(a + 0.5) * dx, (b + 0.5) * dx, z}),
                        sph::Vector<3>({v0 * std::sin(k * z), 0.5 * v0 * std::sin(k * z), 0.0}),
                        rho0 * dx * dx * dx, rho0, 0.0, 0, 0);
        }
  sph::Domain<3> domain;
  domain.lower = sph::Vector<3>({0.0, 0.0, 0.0});
  domain.upper = sph::Vector<3>({m * dx, m * dx, L});
  for (auto &t : domain.type)
    t = {sph::BoundaryType::periodic, sph::BoundaryType::periodic};
  ElasticSteel3D        steel(domain);
  sph::KickDriftKick<3> &integrator = steel.integrator;
  integrator.initialize(particles);

  auto amplitude = [&](const unsigned int d) {
    double num = 0.0, den = 0.0;
    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        const double s = std::sin(k * particles.position[i][2]);
        num += particles.velocity[i][d] * s;
        den += s * s;
      }
    return num / den;
  };
  const double                       period = L / std::sqrt(shear / rho0);
  double                             t      = 0.0;
  std::array<double, 2>              a_old{amplitude(0), amplitude(1)};
  std::array<std::vector<double>, 2> crossings;
  double                             max_xz = 0.0;
  while (t < 1.2 * period && (crossings[0].size() < 2 || crossings[1].size() < 2))
    {
      const double dt = integrator.stable_time_step(particles).dt;
      integrator.step(particles, dt);
      t += dt;
      for (unsigned int d = 0; d < 2; ++d)
        {
          const double a = amplitude(d);
          if ((a < 0.0) != (a_old[d] < 0.0))
            crossings[d].push_back(t - dt * a / (a - a_old[d]));
          a_old[d] = a;
        }
      for (unsigned int i = 0; i < particles.n_real; ++i)
        max_xz = std::max(max_xz, std::abs(particles.deviator[i].xz));
    }
  for (unsigned int d = 0; d < 2; ++d)
    {
      ASSERT_EQ(crossings[d].size(), 2u) << "component " << d;
      const double ratio = 2.0 * (crossings[d][1] - crossings[d][0]) / period;
      std::cout << "3D shear wave, v_" << "xy"[d] << ": period / (L / c_s) = " << ratio << std::endl;
      EXPECT_NEAR(ratio, 1.0, 0.01);
    }
  // The stress the wave carries: at its peak S_xz = rho c_s v0 (the impedance times the speed).
  EXPECT_NEAR(max_xz / (std::sqrt(rho0 * shear) * v0), 1.0, 0.1);
}

// An elastic column (8 x 8 x 60 particles) inside four symmetry planes strikes a rigid wall
// at z = 0 at v0 = 10 m/s: uniaxial strain in 3D. Behind the elastic wave the stress is
// sigma_zz = -rho c_L v0 with c_L = sqrt(c0^2 + 4 G / (3 rho)), the lateral stress
// sigma_xx = sigma_yy = (K - 2 G / 3) / (K + 4 G / 3) sigma_zz (K = rho c0^2), the lateral
// velocities stay zero, and the wall's impulse is -sigma_zz A t along z alone (the symmetry
// planes' images are not the wall). Within 3 % at 0.8 of the wave's transit.
TEST(UniaxialStrain, ThreeDimensionalColumnOnAWallInsideSymmetryPlanes)
{
  const unsigned int m = 8, n = 60;
  const double       dx = 1e-5, v0 = 10.0;
  sph::ParticleData<3> particles;
  for (unsigned int a = 0; a < m; ++a)
    for (unsigned int b = 0; b < m; ++b)
      for (unsigned int c = 0; c < n; ++c)
        particles.add(sph::Vector<3>({(a + 0.5) * dx, (b + 0.5) * dx, (c + 0.5) * dx}),
                      sph::Vector<3>({0.0, 0.0, -v0}), rho0 * dx * dx * dx, rho0, 0.0, 0, 0);
  sph::Domain<3> domain;
  domain.lower = sph::Vector<3>({0.0, 0.0, 0.0});
  domain.upper = sph::Vector<3>({m * dx, m * dx, 2.0 * n * dx});
  for (unsigned int d = 0; d < 2; ++d)
    domain.type[d] = {sph::BoundaryType::symmetry, sph::BoundaryType::symmetry};
  domain.type[2] = {sph::BoundaryType::wall, sph::BoundaryType::free};
  ElasticSteel3D        steel(domain);
  sph::KickDriftKick<3> &integrator = steel.integrator;
  integrator.initialize(particles);

  const double c_l = std::sqrt(c0 * c0 + 4.0 * shear / (3.0 * rho0));
  const double end = 0.8 * n * dx / c_l;
  double       t   = 0.0;
  while (t < end)
    {
      const double dt = std::min(integrator.stable_time_step(particles).dt, end - t);
      integrator.step(particles, dt);
      t += dt;
    }
  // Behind the front (z < 0.5 c_L t, clear of the wall's first rows): the mean stresses.
  double szz = 0.0, sxx = 0.0, syy = 0.0, v_lateral = 0.0, count = 0.0;
  for (unsigned int i = 0; i < particles.n_real; ++i)
    {
      v_lateral = std::max({v_lateral, std::abs(particles.velocity[i][0]), std::abs(particles.velocity[i][1])});
      const double z = particles.position[i][2];
      if (z > 3.0 * dx && z < 0.5 * c_l * t)
        {
          szz += particles.deviator[i].zz - particles.pressure[i];
          sxx += particles.deviator[i].xx - particles.pressure[i];
          syy += particles.deviator[i].yy - particles.pressure[i];
          count += 1.0;
        }
    }
  ASSERT_GT(count, 0.0);
  szz /= count;
  sxx /= count;
  syy /= count;
  const double bulk = rho0 * c0 * c0, expected = -rho0 * c_l * v0;
  const double lateral = (bulk - 2.0 * shear / 3.0) / (bulk + 4.0 * shear / 3.0);
  std::cout << "3D uniaxial strain: sigma_zz / (-rho c_L v0) = " << szz / expected
            << ", sigma_xx / sigma_zz = " << sxx / szz << " (exact " << lateral << ")" << std::endl;
  EXPECT_NEAR(szz / expected, 1.0, 0.03);
  EXPECT_NEAR(sxx / szz, lateral, 0.03 * lateral);
  EXPECT_NEAR(syy / szz, lateral, 0.03 * lateral);
  EXPECT_LT(v_lateral, 1e-6 * v0);
  const sph::Vector<3> impulse = integrator.wall_impulse();
  const double         area    = m * dx * m * dx;
  std::cout << "wall impulse / (rho c_L v0 A t) = " << impulse[2] / (-expected * area * t) << std::endl;
  EXPECT_NEAR(impulse[2] / (-expected * area * t), 1.0, 0.03);
  EXPECT_LT(std::abs(impulse[0]) + std::abs(impulse[1]), 1e-6 * impulse[2]);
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
