// Axisymmetric (r-z) Riemann-SPH (DESIGN.md section 5): a uniformly expanding cylinder,
// v_r = rate * r, v_z = 0, in an elastic solid at its reference density. The exact rates are
//   drho/dt = -2 rate rho,   d_thth = v_r / r = rate,
//   dS_thth/dt = 2 G (rate - 2 rate / 3) = 2 G rate / 3,   dS_rr/dt = 2 G rate / 3,
//   dS_zz/dt = -4 G rate / 3,
// and the hoop stress rate d(sigma_thth)/dt = -dp/dt + dS_thth/dt = (2 K + 2 G / 3) rate.
// They must hold within 1 % at every particle (the ones next to the axis included) that is
// more than two kernel radii from the outer free surface. z is periodic.
#include <sph/kernel.h>
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sphfem;

namespace
{
  constexpr double rho0 = 7900.0, c0 = 4570.0, shear = 80e9, rate = 1e4;

  struct Cylinder
  {
    sph::ParticleData<2>                    particles;
    sph::Domain<2>                          domain;
    std::vector<materials::EquationOfState> eos{
      materials::EquationOfState(materials::MieGruneisen{rho0, c0, 1.49, 1.93})};
    std::vector<materials::StrengthModel> strength;
    double                                dx = 1e-5, radius = 0.0;

    Cylinder(const unsigned int n_r, const unsigned int n_z)
    {
      radius = n_r * dx;
      for (unsigned int a = 0; a < n_r; ++a)
        for (unsigned int b = 0; b < n_z; ++b)
          {
            const double r = (a + 0.5) * dx;
            particles.add(sph::Vector<2>({r, (b + 0.5) * dx}), sph::Vector<2>({rate * r, 0.0}),
                          rho0 * r * dx * dx, rho0, 0.0, 0, 0);
          }
      domain.lower   = sph::Vector<2>({0.0, 0.0});
      domain.upper   = sph::Vector<2>({2.0 * radius, n_z * dx});
      domain.type[0] = {sph::BoundaryType::axis, sph::BoundaryType::free};
      domain.type[1] = {sph::BoundaryType::periodic, sph::BoundaryType::periodic};
      materials::StrengthModel elastic;
      elastic.kind          = materials::StrengthModel::Kind::elastic;
      elastic.shear_modulus = shear;
      strength.push_back(elastic);
    }
  };

  void check_expanding_cylinder(const double eta, const sph::Reconstruction reconstruction)
  {
    Cylinder              cyl(24, 12);
    sph::SchemeParameters scheme;
    scheme.axisymmetric     = true;
    scheme.smoothing_factor = eta;
    scheme.reconstruction   = reconstruction;
    sph::RiemannHydro<2> hydro(scheme, cyl.eos, cyl.domain, cyl.strength);
    sph::Rates<2>        rates;
    hydro.compute_rates(cyl.particles, rates);

    const double bulk       = rho0 * c0 * c0; // dp/drho at the reference state, times rho
    const double hoop_exact = (2.0 * bulk + 2.0 * shear / 3.0) * rate;
    const auto & p          = cyl.particles;
    unsigned int n_checked = 0, n_axis = 0;
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        const double r = p.position[i][0];
        if (r > cyl.radius - 2.0 * sph::CubicSpline<2>::support * p.smoothing_length[i])
          continue;
        ++n_checked;
        n_axis += r < cyl.dx;
        SCOPED_TRACE("eta " + std::to_string(eta) + ", particle at r = " + std::to_string(r / cyl.dx) +
                     " dx");
        EXPECT_NEAR(rates.density_rate[i] / (-2.0 * rate * rho0), 1.0, 0.01);
        EXPECT_NEAR(rates.hoop_strain_rate[i] / rate, 1.0, 1e-12);
        const auto &l = rates.velocity_gradient[i];
        const auto  s = materials::jaumann_rate(p.deviator[i], l[0][0], l[0][1], l[1][0], l[1][1],
                                               rates.hoop_strain_rate[i], shear);
        EXPECT_NEAR(s.zz / (2.0 * shear * rate / 3.0), 1.0, 0.01);
        EXPECT_NEAR(s.xx / (2.0 * shear * rate / 3.0), 1.0, 0.01);
        EXPECT_NEAR(s.yy / (-4.0 * shear * rate / 3.0), 1.0, 0.01);
        const double dp_dt = c0 * c0 * rates.density_rate[i]; // EOS slope at the reference state
        EXPECT_NEAR((-dp_dt + s.zz) / hoop_exact, 1.0, 0.01);
        // At rest in r (the state is uniform) no net force but the inertia of the expansion: 0.
        EXPECT_NEAR(rates.force[i][1] / (p.mass[i] * rate * rate * r), 0.0, 1e-6);
      }
    EXPECT_GT(n_checked, 100u);
    EXPECT_EQ(n_axis, 12u); // the first row, next to the axis, is among them
  }
} // namespace

TEST(Axisymmetric, ExpandingCylinderRatesSecondOrder)
{
  check_expanding_cylinder(1.5, sph::Reconstruction::second_order);
}

TEST(Axisymmetric, ExpandingCylinderRatesFirstOrderWideKernel)
{
  check_expanding_cylinder(2.0, sph::Reconstruction::first_order);
}

// A cylinder at rest under uniform pressure: the pair forces (with the contact radius) and
// the hoop force A p balance up to the lattice error of the kernel sums, sum_j V_j g d e_r e_r
// = 1 (measured on a square lattice: 0.2 % off at eta = 1.5 and 1.1 % at eta = 2 when the
// particles are compressed by 1 %; the same error a planar pressure gradient has): the residual
// must stay below 1.2 % of A p, and the particles next to the axis must see exactly the
// residual of the interior (the axis images are exact).
TEST(Axisymmetric, UniformPressureIsInEquilibriumNextToTheAxis)
{
  for (const double eta : {1.5, 2.0})
    {
      Cylinder cyl(24, 12);
      for (unsigned int i = 0; i < cyl.particles.n_real; ++i)
        {
          cyl.particles.velocity[i] = sph::Vector<2>();
          cyl.particles.density[i]  = 1.01 * rho0; // compressed: p = 1.7 GPa
        }
      sph::SchemeParameters scheme;
      scheme.axisymmetric     = true;
      scheme.smoothing_factor = eta;
      sph::RiemannHydro<2> hydro(scheme, cyl.eos, cyl.domain, cyl.strength);
      sph::Rates<2>        rates;
      hydro.compute_rates(cyl.particles, rates);
      const auto & p        = cyl.particles;
      double       interior = 0.0; // the residual at r = 10.5 dx
      for (unsigned int i = 0; i < p.n_real; ++i)
        if (std::abs(p.position[i][0] / cyl.dx - 10.5) < 1e-9)
          interior = rates.force[i][0] / (p.volume[i] * p.pressure[i]);
      EXPECT_LT(std::abs(interior), 0.012);
      for (unsigned int i = 0; i < p.n_real; ++i)
        {
          const double r = p.position[i][0];
          if (r > cyl.radius - 2.0 * sph::CubicSpline<2>::support * p.smoothing_length[i])
            continue;
          const double scale = p.volume[i] * p.pressure[i];
          EXPECT_NEAR(rates.force[i][0] / scale, interior, 1e-9) << "r = " << r / cyl.dx << " dx";
          EXPECT_NEAR(rates.force[i][1] / scale, 0.0, 1e-9);
        }
    }
}
