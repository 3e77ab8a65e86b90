// Strength models as pure functions: radial return (perfect plasticity and Johnson-Cook
// hardening), the Jaumann rate, Johnson-Cook flow stress and fracture strain, against
// hand-computed single-point values and paths.
#include <materials/strength.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sphfem::materials;

namespace
{
  /// The deviator of a uniaxial stress q along x: von Mises stress q.
  Deviator uniaxial(const double q)
  {
    return {2.0 * q / 3.0, -q / 3.0, -q / 3.0, 0.0};
  }

  /// Perfect plasticity at Y = 1 GPa, G = 80 GPa, with the Johnson-Cook fracture constants of
  /// 4340 steel: the point of the plastic-correction tests.
  StrengthModel fracturing_point()
  {
    StrengthModel model;
    model.kind          = StrengthModel::Kind::perfectly_plastic;
    model.shear_modulus = 80e9;
    model.yield_stress  = 1e9;
    model.failure       = StrengthModel::Failure::johnson_cook;
    model.fracture      = {0.05, 3.44, -2.12, 0.002, 0.61, 1.0};
    return model;
  }
} // namespace

TEST(RadialReturn, ScalesTheTrialStressOntoTheYieldSurface)
{
  const double g = 27.6e9, y = 0.3e9;
  // Elastic: inside the surface nothing changes.
  const auto inside = radial_return(uniaxial(0.2e9), y, g);
  EXPECT_NEAR(inside.stress.xx, uniaxial(0.2e9).xx, 1e-6);
  EXPECT_NEAR(inside.plastic_strain_increment, 0.0, 1e-18);
  // Plastic: a general trial deviator (with shear) returns to sigma_eq = Y, same direction,
  // d eps_p = (q - Y) / (3 G).
  const Deviator trial{0.5e9, -0.1e9, -0.4e9, 0.2e9};
  const double   q   = trial.von_mises();
  const auto     ret = radial_return(trial, y, g);
  EXPECT_NEAR(ret.stress.von_mises(), y, 1e-12 * y);
  EXPECT_NEAR(ret.stress.xy / ret.stress.xx, trial.xy / trial.xx, 1e-14);
  EXPECT_NEAR(ret.stress.zz / ret.stress.yy, trial.zz / trial.yy, 1e-14);
  EXPECT_NEAR(ret.plastic_strain_increment, (q - y) / (3.0 * g), 1e-15);
  EXPECT_NEAR(ret.plastic_work, y * (q - y) / (3.0 * g), 1e-6);
}

// Uniaxial strain (a plate-impact state) in aluminium: K = rho0 c0^2 = 2785 * 5328^2,
// G = 27.6 GPa, Y = 0.3 GPa (DESIGN.md section 4). By hand: the deviator reaches the surface at
// eps = Y / (2 G), where sigma_xx = (K + 4G/3) Y / (2G) = 0.62967 GPa, the Hugoniot elastic limit
// of DESIGN.md section 8 (0.630 GPa); beyond it sigma_xx - sigma_yy = Y exactly.
TEST(RadialReturn, UniaxialStrainPathReachesTheHugoniotElasticLimit)
{
  const double k = 2785.0 * 5328.0 * 5328.0, g = 27.6e9, y = 0.3e9;
  const double eps_yield = y / (2.0 * g);
  const unsigned int n   = 100;
  const double       de  = -eps_yield / n; // compression
  StrengthState      point;
  double             eps = 0.0;
  for (unsigned int step = 1; step <= 3 * n; ++step)
    {
      eps += de;
      // Deviatoric strain increment of uniaxial strain: de (2/3, -1/3, -1/3).
      Deviator trial = point.stress;
      trial.xx += 2.0 * g * (2.0 / 3.0) * de;
      trial.yy += 2.0 * g * (-1.0 / 3.0) * de;
      trial.zz += 2.0 * g * (-1.0 / 3.0) * de;
      const auto ret = radial_return(trial, y, g);
      point.stress   = ret.stress;
      point.plastic_strain += ret.plastic_strain_increment;
      const double pressure = -k * eps;
      const double sxx = -pressure + point.stress.xx, syy = -pressure + point.stress.yy;
      if (step == n)
        {
          EXPECT_NEAR(-sxx, 0.6296707686956521e9, 1e-9 * 0.63e9);
          EXPECT_NEAR(point.plastic_strain, 0.0, 1e-15);
        }
      if (step > n)
        {
          EXPECT_NEAR(syy - sxx, y, 1e-9 * y);
          // Plastic strain grows with the deviatoric strain beyond the limit: 2/3 |d eps| per step.
          EXPECT_NEAR(point.plastic_strain, (2.0 / 3.0) * (step - n) * std::abs(de), 1e-12);
        }
    }
}

// OFHC copper (DESIGN.md section 4: A 90 MPa, B 292 MPa, n 0.31, C 0.025, m 1.09, T_m 1356 K,
// room 293 K). By hand at eps_p = 0.1, rate 1000/s, T = 500 K: T* = 207/1063 = 0.194732,
// sigma_y = (90 + 292 * 0.1^0.31)(1 + 0.025 ln 1000)(1 - T*^1.09) MPa = 227.330 MPa.
TEST(JohnsonCook, FlowStressAtAHandComputedPoint)
{
  const JohnsonCook copper;
  EXPECT_NEAR(copper.homologous(500.0), 207.0 / 1063.0, 1e-15);
  // The hand value has six digits (227.330 MPa: +-0.5 kPa); the formula written out here,
  // with the library's pow and log, to round-off.
  const double by_formula = (90e6 + 292e6 * std::pow(0.1, 0.31)) * (1.0 + 0.025 * std::log(1000.0)) *
                            (1.0 - std::pow(207.0 / 1063.0, 1.09));
  EXPECT_NEAR(copper.yield_stress(0.1, 1000.0, 500.0), 227.330e6, 0.5e3);
  EXPECT_NEAR(copper.yield_stress(0.1, 1000.0, 500.0), by_formula, 1e-12 * by_formula);
  // Below the reference rate, at room temperature and without plastic strain: A.
  EXPECT_NEAR(copper.yield_stress(0.0, 0.01, 293.0), 90e6, 1e-6);
  // At the melt temperature the material has no strength.
  EXPECT_NEAR(copper.yield_stress(0.5, 1e4, 1356.0), 0.0, 1e-6);
  // The hardening slope is the derivative (central difference, relative 1e-6).
  const double h = 1e-7;
  EXPECT_NEAR(copper.hardening(0.1, 1000.0, 500.0),
              (copper.yield_stress(0.1 + h, 1000.0, 500.0) - copper.yield_stress(0.1 - h, 1000.0, 500.0)) /
                (2.0 * h),
              1e-6 * copper.hardening(0.1, 1000.0, 500.0));
}

// Hardening return: the result satisfies consistency q_trial - 3 G d = sigma_y(eps_p + d) and
// lies on the hardened surface; a uniaxial-stress path reproduces the flow curve.
TEST(JohnsonCook, ReturnMappingIsConsistentAndFollowsTheFlowCurve)
{
  const JohnsonCook copper;
  const double      g     = 46e9;
  const Deviator    trial = uniaxial(600e6);
  const auto        ret   = radial_return(trial, copper, g, 0.05, 1000.0, 400.0);
  const double      y     = copper.yield_stress(0.05 + ret.plastic_strain_increment, 1000.0, 400.0);
  EXPECT_NEAR(ret.stress.von_mises(), y, 1e-10 * y);
  EXPECT_NEAR(trial.von_mises() - 3.0 * g * ret.plastic_strain_increment, y, 1e-9 * y);
  EXPECT_GT(ret.plastic_strain_increment, 0.0);

  // Uniaxial stress loading in small steps of deviatoric strain: once plastic, the stress is
  // the flow stress at the accumulated plastic strain.
  StrengthState point;
  for (unsigned int step = 0; step < 2000; ++step)
    {
      const double de    = 1e-4; // equivalent (uniaxial) strain increment
      Deviator     trial2 = point.stress;
      trial2.xx += 2.0 * g * (2.0 / 3.0) * de;
      trial2.yy += 2.0 * g * (-1.0 / 3.0) * de;
      trial2.zz += 2.0 * g * (-1.0 / 3.0) * de;
      const auto r = radial_return(trial2, copper, g, point.plastic_strain, 1.0, 293.0);
      point.stress = r.stress;
      point.plastic_strain += r.plastic_strain_increment;
    }
  EXPECT_GT(point.plastic_strain, 0.1);
  EXPECT_NEAR(point.stress.von_mises(), copper.yield_stress(point.plastic_strain, 1.0, 293.0),
              1e-9 * point.stress.von_mises());
}

// By hand: eps_f(s* = 1/3, rate* = 1, T* = 0) = 0.54 + 4.89 exp(-3.03 / 3) = 2.32103; the rate
// and temperature factors multiply.
TEST(JohnsonCookFracture, FailureStrainAtHandComputedPoints)
{
  const JohnsonCookFracture copper;
  EXPECT_NEAR(copper.failure_strain(1.0 / 3.0, 1.0, 0.0), 2.321030810104749, 1e-12);
  EXPECT_NEAR(copper.failure_strain(1.0 / 3.0, std::exp(1.0), 0.5),
              2.321030810104749 * 1.014 * 1.56, 1e-12);
}

// The power rate form (1 + rate*)^C of Borvik et al. (2001) for Weldox 460 E (A 490 MPa,
// B 807 MPa, n 0.73, C 0.0114, rate0 5e-4 1/s): by hand at eps_p = 0.1, 1000 1/s, room
// temperature, (490 + 807 * 0.1^0.73)(1 + 2e6)^0.0114 MPa = 755.43 MPa; unlike the logarithmic
// form it raises the flow stress below the reference rate too; the fracture law's D4 term
// takes the same form: (0.0705 + 1.732 exp(-0.54 / 3))(1 + 2e6)^-0.015 = 1.22046.
TEST(JohnsonCook, PowerRateFormOfBorvikAtHandComputedPoints)
{
  JohnsonCook weldox{490e6, 807e6, 0.73, 0.0114, 0.94, 5e-4, 293.0, 1800.0};
  weldox.rate_form = RateForm::power;
  EXPECT_NEAR(weldox.yield_stress(0.1, 1000.0, 293.0), 755.43e6, 0.005e6);
  const double by_formula = (490e6 + 807e6 * std::pow(0.1, 0.73)) * std::pow(1.0 + 2e6, 0.0114);
  EXPECT_NEAR(weldox.yield_stress(0.1, 1000.0, 293.0), by_formula, 1e-12 * by_formula);
  EXPECT_NEAR(weldox.yield_stress(0.0, 2.5e-4, 293.0), 490e6 * std::pow(1.5, 0.0114), 1e-3);
  EXPECT_NEAR(weldox.yield_stress(0.0, 0.0, 293.0), 490e6, 1e-6);
  // The logarithmic form at the same point, for contrast: 1 + C ln(2e6) = 1.16540.
  weldox.rate_form = RateForm::logarithmic;
  EXPECT_NEAR(weldox.yield_stress(0.0, 1000.0, 293.0), 490e6 * (1.0 + 0.0114 * std::log(2e6)), 1e-6);
  EXPECT_NEAR(weldox.yield_stress(0.0, 2.5e-4, 293.0), 490e6, 1e-6);

  JohnsonCookFracture fracture{0.0705, 1.732, -0.54, -0.015, 0.0, 5e-4};
  fracture.rate_form = RateForm::power;
  EXPECT_NEAR(fracture.failure_strain(1.0 / 3.0, 1000.0, 0.0), 1.22046, 0.5e-5);
  EXPECT_NEAR(fracture.failure_strain(1.0 / 3.0, 1000.0, 0.0),
              (0.0705 + 1.732 * std::exp(-0.18)) * std::pow(1.0 + 2e6, -0.015), 1e-13);
}

// Pure stretching: dS/dt = 2 G D' (xx: 4/3 G rate, yy and zz: -2/3 G rate); a rigid rotation
// turns the deviator with the body (J2 kept; a quarter turn swaps xx and yy; at 45 degrees the
// stress is pure shear).
TEST(Jaumann, StretchingAndRigidRotation)
{
  const double g    = 80e9;
  const auto   rate = jaumann_rate({}, 1.0, 0.0, 0.0, 0.0, 0.0, g);
  EXPECT_NEAR(rate.xx, 4.0 / 3.0 * g, 1e-3);
  EXPECT_NEAR(rate.yy, -2.0 / 3.0 * g, 1e-3);
  EXPECT_NEAR(rate.zz, -2.0 / 3.0 * g, 1e-3);
  // r-z: a hoop rate of strain enters the trace.
  const auto hoop = jaumann_rate({}, 0.0, 0.0, 0.0, 0.0, 1.0, g);
  EXPECT_NEAR(hoop.zz, 4.0 / 3.0 * g, 1e-3);

  const double omega = 2.0, s0 = 1e8;
  Deviator     s{s0, -s0, 0.0, 0.0};
  auto f = [&](const Deviator &x) { return jaumann_rate(x, 0.0, omega, -omega, 0.0, 0.0, g); };
  auto add = [](const Deviator &a, const Deviator &b, const double h) {
    return Deviator{a.xx + h * b.xx, a.yy + h * b.yy, a.zz + h * b.zz, a.xy + h * b.xy};
  };
  const unsigned int n  = 400;
  const double       dt = (M_PI / 4.0) / omega / n; // an eighth of a turn
  for (unsigned int turn = 1; turn <= 2; ++turn)
    {
      for (unsigned int k = 0; k < n; ++k)
        {
          const Deviator k1 = f(s), k2 = f(add(s, k1, dt / 2)), k3 = f(add(s, k2, dt / 2)),
                         k4 = f(add(s, k3, dt));
          s = add(s, Deviator{k1.xx + 2 * k2.xx + 2 * k3.xx + k4.xx, k1.yy + 2 * k2.yy + 2 * k3.yy + k4.yy,
                              k1.zz + 2 * k2.zz + 2 * k3.zz + k4.zz, k1.xy + 2 * k2.xy + 2 * k3.xy + k4.xy},
                  dt / 6.0);
        }
      EXPECT_NEAR(s.j2(), s0 * s0, 1e-9 * s0 * s0);
      if (turn == 1)
        {
          // v = (omega y, -omega x) turns the body clockwise: after 45 degrees the tension
          // axis (first along x) lies along (1, -1), R S R^T has S_xy = -s0 and S_xx = 0.
          EXPECT_NEAR(s.xx, 0.0, 1e-8 * s0);
          EXPECT_NEAR(s.xy, -s0, 1e-8 * s0);
        }
      else // 90 degrees: xx and yy swapped
        {
          EXPECT_NEAR(s.xx, -s0, 1e-8 * s0);
          EXPECT_NEAR(s.yy, s0, 1e-8 * s0);
          EXPECT_NEAR(s.xy, 0.0, 1e-8 * s0);
        }
    }
}

// The point update a particle or quadrature point makes at the end of a step: plastic strain,
// adiabatic heating chi Y d eps_p / (rho c_p) and Johnson-Cook damage d eps_p / eps_f, by hand.
TEST(PlasticCorrection, HeatingAndDamageOfOneStep)
{
  StrengthModel model  = fracturing_point();
  model.specific_heat  = 477.0;
  model.taylor_quinney = 0.9;
  const double   rho = 7900.0, pressure = 1e9;
  const Deviator trial = uniaxial(1.6e9);
  const auto     u     = plastic_correction(model, trial, 0.0, 1.0, 293.0, pressure, rho);
  const double   d_eps = (1.6e9 - 1e9) / (3.0 * 80e9); // 2.5e-3
  EXPECT_NEAR(u.plastic_strain_increment, d_eps, 1e-15);
  EXPECT_NEAR(u.stress.von_mises(), 1e9, 1e-3);
  EXPECT_NEAR(u.temperature_increment, 0.9 * 1e9 * d_eps / (rho * 477.0), 1e-12); // 0.597 K
  // Triaxiality -p / sigma_eq = -1: eps_f = 0.05 + 3.44 exp(2.12) at rate* = 1, T* = 0.
  const double eps_f = 0.05 + 3.44 * std::exp(2.12);
  EXPECT_NEAR(u.damage_increment, d_eps / eps_f, 1e-15);
  EXPECT_FALSE(has_failed(model, 0.5, 0.99));
  EXPECT_TRUE(has_failed(model, 0.5, 1.0));
  model.failure        = StrengthModel::Failure::plastic_strain;
  model.failure_strain = 0.3;
  EXPECT_FALSE(has_failed(model, 0.29, 5.0));
  EXPECT_TRUE(has_failed(model, 0.3, 0.0));
  // Elastic models leave the trial stress alone.
  model.kind = StrengthModel::Kind::elastic;
  const auto e = plastic_correction(model, trial, 0.0, 1.0, 293.0, pressure, rho);
  EXPECT_NEAR(e.stress.von_mises(), 1.6e9, 1e-3);
  EXPECT_NEAR(e.plastic_strain_increment, 0.0, 1e-300);
}

// The crack-band regularization: a point half the failure length in size fails at twice the
// failure strain (its damage grows half as fast), one twice the size at half; sizes equal to the
// length, unknown sizes (0) and a length of 0 leave the law as it is.
TEST(PlasticCorrection, CrackBandScalesTheFailureStrainWithTheSize)
{
  StrengthModel  model = fracturing_point();
  const Deviator trial = uniaxial(1.6e9);
  const double   plain = plastic_correction(model, trial, 0.0, 1.0, 293.0, 1e9, 7900.0).damage_increment;
  model.failure_length = 1e-5;
  auto damage = [&](const double size) {
    return plastic_correction(model, trial, 0.0, 1.0, 293.0, 1e9, 7900.0, size).damage_increment;
  };
  EXPECT_NEAR(damage(0.5e-5) / plain, 0.5, 1e-12);
  EXPECT_NEAR(damage(2e-5) / plain, 2.0, 1e-12);
  EXPECT_NEAR(damage(1e-5) / plain, 1.0, 1e-12);
  EXPECT_NEAR(damage(0.0) / plain, 1.0, 1e-12);
  model.failure        = StrengthModel::Failure::plastic_strain;
  model.failure_strain = 0.3;
  EXPECT_FALSE(has_failed(model, 0.59, 0.0, 0.5e-5));
  EXPECT_TRUE(has_failed(model, 0.6, 0.0, 0.5e-5));
  EXPECT_TRUE(has_failed(model, 0.15, 0.0, 2e-5));
  EXPECT_FALSE(has_failed(model, 0.29, 0.0, 1e-5));
  model.failure_length = 0.0;
  EXPECT_TRUE(has_failed(model, 0.3, 0.0, 0.5e-5));
}

// Coupled damage (Borvik et al. 2001): the stored deviator is 1 - D_C D times the effective one.
// One step from a damaged point: the effective trial returns to the undamaged yield surface with
// the undamaged plastic strain and damage increments, the deviator comes back at
// 1 - D_C (D + dD), and the heating is that of the coupled stress; without coupling the same
// call is the plain law.
TEST(PlasticCorrection, CoupledDamageScalesTheDeviator)
{
  StrengthModel model = fracturing_point();
  model.specific_heat = 477.0;
  const double rho = 7900.0, pressure = 1e9, damage = 0.5;
  const auto   plain = plastic_correction(model, uniaxial(1.6e9), 0.0, 1.0, 293.0, pressure, rho);
  EXPECT_NEAR(damage_factor(model, damage), 1.0, 1e-15);
  model.coupled_damage = 0.3;
  const double factor  = 1.0 - 0.3 * damage; // 0.85
  EXPECT_NEAR(damage_factor(model, damage), factor, 1e-15);
  EXPECT_NEAR(damage_factor(model, 1.0), 0.7, 1e-15);
  const auto u = plastic_correction(model, uniaxial(factor * 1.6e9), 0.0, 1.0, 293.0, pressure,
                                    rho, 0.0, damage);
  EXPECT_NEAR(u.plastic_strain_increment, 2.5e-3, 1e-15);
  EXPECT_NEAR(u.damage_increment, plain.damage_increment, 1e-15);
  EXPECT_NEAR(u.stress.von_mises(), (1.0 - 0.3 * (damage + plain.damage_increment)) * 1e9, 1e-3);
  EXPECT_NEAR(u.temperature_increment, factor * plain.temperature_increment, 1e-12);
  // An elastic trial inside the shrunken surface (0.85 GPa): unchanged.
  const auto e =
    plastic_correction(model, uniaxial(0.8e9), 0.0, 1.0, 293.0, pressure, rho, 0.0, damage);
  EXPECT_NEAR(e.stress.von_mises(), 0.8e9, 1e-3);
  EXPECT_NEAR(e.plastic_strain_increment, 0.0, 1e-300);
  // Failure stays at D = 1 (the Johnson-Cook fracture strain).
  EXPECT_FALSE(has_failed(model, 0.5, 0.999));
  EXPECT_TRUE(has_failed(model, 0.5, 1.0));
}

// A shear path at constant rate through softening to failure, integrated as the solvers do
// (the stored deviator's elastic rate 2 G (1 - D_C D) D', then the correction): with a constant
// fracture strain eps_f (D2 = 0) and perfect plasticity the damage is eps_p / eps_f and the
// shear stress (1 - D_C D) Y / sqrt(3), exactly, down to (1 - D_C) Y / sqrt(3) where the point
// fails, at eps_p = eps_f.
TEST(PlasticCorrection, CoupledDamageSoftensAShearPathToFracture)
{
  StrengthModel model;
  model.kind           = StrengthModel::Kind::perfectly_plastic;
  model.shear_modulus  = 80e9;
  model.yield_stress   = 1e9;
  model.failure        = StrengthModel::Failure::johnson_cook;
  model.fracture       = {0.2, 0.0, 0.0, 0.0, 0.0, 1.0}; // eps_f = 0.2
  model.coupled_damage = 0.3;
  const double rate = 1e4, dt = 1e-9; // engineering shear rate 2 d_xy: 1e-5 a step
  Deviator     s;
  double       eps_p = 0.0, damage = 0.0, largest_error = 0.0, eps_p_at_failure = 0.0;
  Deviator     before_failure;
  for (unsigned int step = 0; step < 100000; ++step)
    {
      Deviator trial = s;
      trial.xy += 2.0 * model.shear_modulus * damage_factor(model, damage) * 0.5 * rate * dt;
      const auto u = plastic_correction(model, trial, eps_p, rate, 293.0, 0.0, 7850.0, 0.0, damage);
      s = u.stress;
      eps_p += u.plastic_strain_increment;
      damage = std::min(1.0, damage + u.damage_increment);
      if (u.plastic_strain_increment > 0.0)
        largest_error =
          std::max(largest_error, std::abs(s.xy - (1.0 - 0.3 * damage) * 1e9 / std::sqrt(3.0)));
      if (has_failed(model, eps_p, damage))
        {
          eps_p_at_failure = eps_p;
          break;
        }
      before_failure = s;
    }
  EXPECT_NEAR(damage, std::min(eps_p / 0.2, 1.0), 1e-12);
  EXPECT_LT(largest_error, 1e-6 * 1e9);
  EXPECT_NEAR(eps_p_at_failure, 0.2, 1e-5); // within one step's increment (5.8e-6)
  EXPECT_NEAR(before_failure.xy, 0.7 * 1e9 / std::sqrt(3.0), 1e-4 * 1e9);
}

TEST(EquivalentStrainRate, UniaxialAndShear)
{
  // Incompressible uniaxial extension d = (1, -1/2, -1/2): equivalent rate 1.
  EXPECT_NEAR(equivalent_strain_rate(1.0, -0.5, -0.5, 0.0), 1.0, 1e-15);
  // Simple shear with d_xy = g / 2: sqrt(2/3 * 2 (g/2)^2) = g / sqrt(3).
  EXPECT_NEAR(equivalent_strain_rate(0.0, 0.0, 0.0, 0.5), 1.0 / std::sqrt(3.0), 1e-15);
  // A pure volume change has no deviatoric rate.
  EXPECT_NEAR(equivalent_strain_rate(2.0, 2.0, 2.0, 0.0), 0.0, 1e-15);
}

// Linear isotropic hardening: the return lands on Y + H (eps_p + d) with the increment of the
// linear consistency condition d = (q - Y - H eps_p) / (3 G + H); inside the surface nothing
// changes.
TEST(RadialReturn, LinearHardeningIsConsistent)
{
  const double        g = 43e9, y = 400e6, h = 100e6, eps_p = 0.2;
  const Deviator      trial{600e6, -200e6, -400e6, 150e6};
  const double        q = trial.von_mises();
  const ReturnMapping r = radial_return(trial, y, h, g, eps_p);
  const double        d = (q - y - h * eps_p) / (3.0 * g + h);
  EXPECT_NEAR(r.plastic_strain_increment, d, 1e-15);
  EXPECT_NEAR(r.stress.von_mises(), y + h * (eps_p + d), 1e-9 * y);
  EXPECT_NEAR(q - 3.0 * g * d, r.stress.von_mises(), 1e-9 * y);
  EXPECT_NEAR(r.stress.xx / r.stress.yy, trial.xx / trial.yy, 1e-14); // radial
  const ReturnMapping inside = radial_return(trial.scaled(0.4), y, h, g, eps_p);
  EXPECT_NEAR(inside.plastic_strain_increment, 0.0, 0.0);
  EXPECT_NEAR(inside.stress.xy, 0.4 * trial.xy, 0.0);
}

// The Hughes-Winget rotation is an exact rotation: by 2 atan(w dt / 2), invariants kept to
// round-off, and to first order the Jaumann rate's W S - S W.
TEST(Jaumann, HughesWingetRotationIsExact)
{
  const Deviator s{100e6, -30e6, -70e6, 40e6};
  const double   l_xy = 2.0, l_yx = -2.0, dt = 0.1; // w = 2 1/s, w dt = 0.2
  const Deviator r     = rotate_deviator(s, l_xy, l_yx, dt);
  EXPECT_NEAR(r.j2(), s.j2(), 1e-12 * s.j2());
  EXPECT_NEAR(r.zz, s.zz, 0.0);
  const double a = 2.0 * std::atan(0.1); // Q = [[c, sn], [-sn, c]]
  const double c = std::cos(a), sn = std::sin(a);
  EXPECT_NEAR(r.xx, c * c * s.xx + 2 * c * sn * s.xy + sn * sn * s.yy, 1e-6);
  EXPECT_NEAR(r.xy, c * sn * (s.yy - s.xx) + (c * c - sn * sn) * s.xy, 1e-6);
  const Deviator tiny = rotate_deviator(s, 1e-6 * l_xy, 1e-6 * l_yx, dt);
  const Deviator rate = jaumann_rate(s, 0.0, 1e-6 * l_xy, 1e-6 * l_yx, 0.0, 0.0, 1.0);
  EXPECT_NEAR((tiny.xx - s.xx) / dt, rate.xx, 1e-6 * std::abs(rate.xx)); // second order: (w dt)^2 S / dt
  EXPECT_NEAR((tiny.xy - s.xy) / dt, rate.xy, 1e-6 * std::abs(rate.xy));
}

// The 3D Jaumann rate: for an in-plane velocity gradient it is the 2D rate; a rigid spin
// L = W = omega [n]x about an oblique axis n turns the deviator with the body, S(t) = R S0 R^T
// with R = exp(W t) (Rodrigues), all six components, so J2 is kept; a shear rate l_xz gives
// S_xz' = G l_xz. Integrated by RK4 over a quarter turn (400 steps), against the exact rotation
// to 1e-9 of |S0|.
TEST(Jaumann, ThreeDimensionalRateAndRigidSpinAboutAnObliqueAxis)
{
  const double   g = 80e9;
  const Deviator s{3e8, -1e8, -2e8, 0.5e8, 0.0, 0.0};
  const double   l2[3][3] = {{0.3, 1.1, 0.0}, {-0.7, -0.2, 0.0}, {0.0, 0.0, 0.0}};
  const Deviator a = jaumann_rate(s, l2, g), b = jaumann_rate(s, 0.3, 1.1, -0.7, -0.2, 0.0, g);
  for (const auto &[x, y] : {std::pair{a.xx, b.xx}, {a.yy, b.yy}, {a.zz, b.zz}, {a.xy, b.xy}})
    EXPECT_NEAR(x, y, 1e-9 * std::abs(b.xx));
  EXPECT_NEAR(a.xz, 0.0, 1e-6);
  EXPECT_NEAR(a.yz, 0.0, 1e-6);
  const double shear[3][3] = {{0.0, 0.0, 2.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  EXPECT_NEAR(jaumann_rate(Deviator(), shear, g).xz, 2.0 * g, 1e-3);
  EXPECT_NEAR(jaumann_rate(Deviator(), shear, g).yz, 0.0, 1e-3);

  // The spin about n = (1, 2, 2) / 3 at omega.
  const double n[3] = {1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0}, omega = 2.0;
  const double k[3][3] = {{0.0, -n[2], n[1]}, {n[2], 0.0, -n[0]}, {-n[1], n[0], 0.0}};
  double       w[3][3];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      w[i][j] = omega * k[i][j];
  const Deviator s0{3e8, -1e8, -2e8, 0.5e8, -0.8e8, 1.2e8};
  auto           f   = [&](const Deviator &x) { return jaumann_rate(x, w, g); };
  auto           add = [](const Deviator &x, const Deviator &y, const double h) {
    return Deviator{x.xx + h * y.xx, x.yy + h * y.yy, x.zz + h * y.zz,
                    x.xy + h * y.xy, x.xz + h * y.xz, x.yz + h * y.yz};
  };
  const unsigned int steps = 400;
  const double       theta = M_PI / 2.0, dt = theta / omega / steps;
  Deviator           x     = s0;
  for (unsigned int m = 0; m < steps; ++m)
    {
      const Deviator k1 = f(x), k2 = f(add(x, k1, dt / 2)), k3 = f(add(x, k2, dt / 2)), k4 = f(add(x, k3, dt));
      x = add(add(add(add(x, k1, dt / 6), k2, dt / 3), k3, dt / 3), k4, dt / 6);
    }
  // R = I + sin(theta) K + (1 - cos(theta)) K^2
  double r[3][3];
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      {
        double k2 = 0.0;
        for (unsigned int c = 0; c < 3; ++c)
          k2 += k[i][c] * k[c][j];
        r[i][j] = (i == j ? 1.0 : 0.0) + std::sin(theta) * k[i][j] + (1.0 - std::cos(theta)) * k2;
      }
  const double scale = std::sqrt(2.0 * s0.j2());
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = i; j < 3; ++j)
      {
        double exact = 0.0;
        for (unsigned int p = 0; p < 3; ++p)
          for (unsigned int q = 0; q < 3; ++q)
            exact += r[i][p] * s0(p, q) * r[j][q];
        EXPECT_NEAR(x(i, j), exact, 1e-9 * scale) << "component " << i << j;
      }
  EXPECT_NEAR(x.j2(), s0.j2(), 1e-9 * s0.j2());
  // The rotated deviator is not the old one: the test sees the turn.
  EXPECT_GT(std::abs(x.xz - s0.xz), 0.1 * scale);
}

// The 3D equivalent strain rate: its shear parts count as d_xy does, and it is the 2D one for
// d_xz = d_yz = 0.
TEST(EquivalentStrainRate, ThreeDimensionalShear)
{
  EXPECT_NEAR(equivalent_strain_rate(0.0, 0.0, 0.0, 0.0, 0.5, 0.0), 1.0 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(equivalent_strain_rate(0.0, 0.0, 0.0, 0.0, 0.0, 0.5), 1.0 / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(equivalent_strain_rate(1.0, -0.3, 0.2, 0.4, 0.0, 0.0),
              equivalent_strain_rate(1.0, -0.3, 0.2, 0.4), 1e-15);
}
