// Equations of state: ideal gas, Mie-Grüneisen on Hugoniot points (DESIGN.md §4, §8).
#include <materials/eos.h>

#include <gtest/gtest.h>

using namespace sphfem::materials;

TEST(IdealGas, PressureEnergyAndSoundSpeed)
{
  const IdealGas gas{1.4};
  EXPECT_NEAR(gas.pressure(1.0, 2.5), 1.0, 1e-14);
  EXPECT_NEAR(gas.internal_energy(0.125, 0.1), 2.0, 1e-14);
  EXPECT_NEAR(gas.sound_speed(1.0, 2.5), std::sqrt(1.4), 1e-14);
}

TEST(MieGruneisen, HugoniotPointsFromShockVelocityRelation)
{
  // A shock with particle velocity u_p in material at rest: U_s = c0 + s u_p, rho = rho0 U_s/(U_s - u_p),
  // p = rho0 U_s u_p, e = u_p^2 / 2. The EOS evaluated there must give p.
  for (const auto &m : {MieGruneisen{7900, 4570, 1.49, 1.93}, MieGruneisen{2785, 5328, 1.338, 2.0},
                        MieGruneisen{8930, 3940, 1.489, 2.02}})
    for (const double up : {50.0, 360.0, 400.0, 1000.0, 2000.0})
      {
        const double us  = m.c0 + m.s * up;
        const double rho = m.rho0 * us / (us - up);
        const double p   = m.rho0 * us * up;
        EXPECT_NEAR(m.hugoniot_pressure(rho) / p, 1.0, 1e-12);
        EXPECT_NEAR(m.hugoniot_energy(rho) / (0.5 * up * up), 1.0, 1e-12);
        EXPECT_NEAR(m.pressure(rho, 0.5 * up * up) / p, 1.0, 1e-12);
        EXPECT_NEAR(m.internal_energy(rho, p) / (0.5 * up * up), 1.0, 1e-10);
      }
}

TEST(MieGruneisen, PublishedReferenceStates)
{
  // Aluminium at u_p = 400 m/s: 6.53 GPa, steel (Howell & Ball) at 360 m/s: 14.6 GPa.
  const MieGruneisen al{2785, 5328, 1.338, 2.0}, steel{7900, 4600, 1.49, 2.17};
  auto state = [](const MieGruneisen &m, double up) {
    const double us = m.c0 + m.s * up;
    return m.pressure(m.rho0 * us / (us - up), 0.5 * up * up);
  };
  EXPECT_NEAR(state(al, 400) / 1e9, 6.53, 0.01);
  EXPECT_NEAR(state(steel, 360) / 1e9, 14.6, 0.03);
}

TEST(MieGruneisen, SoundSpeedIsTheIsentropicDerivative)
{
  // c^2 = dp/drho at constant entropy: de = p/rho^2 drho along an isentrope.
  const MieGruneisen m{7900, 4570, 1.49, 1.93};
  for (const double rho : {7500.0, 7900.0, 8500.0, 9500.0})
    {
      const double e = 1e4, drho = 1e-3;
      const double p = m.pressure(rho, e);
      const double dp = m.pressure(rho + drho, e + p / (rho * rho) * drho) -
                        m.pressure(rho - drho, e - p / (rho * rho) * drho);
      const double c2 = dp / (2 * drho);
      EXPECT_NEAR(m.sound_speed(rho, e) / std::sqrt(c2), 1.0, 1e-6);
    }
  EXPECT_NEAR(m.sound_speed(7900, 0.0), 4570.0, 1e-9);
}

TEST(EquationOfState, DispatchesToTheModel)
{
  const EquationOfState gas(IdealGas{1.4}), steel(MieGruneisen{});
  EXPECT_EQ(gas.name(), "ideal-gas");
  EXPECT_EQ(steel.name(), "mie-gruneisen");
  EXPECT_NEAR(gas.pressure(2.0, 1.0), 0.8, 1e-14);
  EXPECT_NEAR(steel.pressure(7900, 0.0), 0.0, 1e-6);
}

TEST(ShockLaw, IdealGasLawSatisfiesRankineHugoniot)
{
  // Upstream (rho0, p0) at rest, velocity jump du, shock speed W from the law: mass and momentum
  // give rho1, p1; the energy jump must equal the Hugoniot value (p1 + p0)/2 (1/rho0 - 1/rho1).
  const IdealGas gas{1.4};
  for (const double du : {0.01, 0.5, 3.0, 50.0})
    {
      const double rho0 = 0.125, p0 = 0.1, c0 = gas.sound_speed(rho0, gas.internal_energy(rho0, p0));
      const double w    = gas.shock_law()(c0, du);
      const double rho1 = rho0 * w / (w - du), p1 = p0 + rho0 * w * du;
      const double de   = gas.internal_energy(rho1, p1) - gas.internal_energy(rho0, p0);
      EXPECT_NEAR(de / (0.5 * (p1 + p0) * (1.0 / rho0 - 1.0 / rho1)), 1.0, 1e-12);
    }
  EXPECT_NEAR(gas.shock_law()(0.0, 2.0), 0.5 * (1.4 + 1.0) * 2.0, 1e-14); // strong-shock limit
  EXPECT_NEAR(gas.shock_law()(1.3, 0.0), 1.3, 1e-14);                     // acoustic limit
}

TEST(ShockLaw, MieGruneisenIsTheLinearHugoniotAndDispatches)
{
  const MieGruneisen steel{7900, 4570, 1.49, 1.93};
  EXPECT_NEAR(steel.shock_law()(steel.c0, 360.0), 4570.0 + 1.49 * 360.0, 1e-9);
  EXPECT_NEAR(EquationOfState(steel).shock_law()(steel.c0, 360.0), 4570.0 + 1.49 * 360.0, 1e-9);
  EXPECT_NEAR(EquationOfState(IdealGas{5.0 / 3.0}).shock_law()(0.0, 1.0), 4.0 / 3.0, 1e-14);
}
