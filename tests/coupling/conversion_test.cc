// Element-to-particle conversion (coupling/conversion.h, fem/solid.h's Erosion::convert):
// one element into n x n particles (mass, momentum and internal energy to round-off, a linear
// velocity field carried exactly, the kinetic energy's cost of the change of discretisation
// against its closed form for a rigid rotation), and a moving, spinning, stressed block whose
// compressed ends convert while it flies: what leaves the solid is what the particles get
// (mass and momentum to 1e-12, energy as booked), and a restart across conversions continues
// bit for bit.
#include <base/checksum.h>
#include <coupling/conversion.h>
#include <fem/solid.h>

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace sphfem;

namespace
{
  using Vector2 = dealii::Tensor<1, 2>;

  /// An element with the given corners, velocities v(x) at the corners, one stressed point
  /// (or four), the lumped masses as the solid gives them (m_q N_k(xi_q)).
  fem::ConvertedElement element(const std::array<dealii::Point<2>, 4> &corners,
                                const std::function<Vector2(const dealii::Point<2> &)> &v,
                                const unsigned int n_qp, const bool rz)
  {
    fem::ConvertedElement e;
    e.index  = 7;
    e.body   = 1;
    e.corner = corners;
    std::array<double, 4> x, y;
    for (unsigned int k = 0; k < 4; ++k)
      {
        e.velocity[k] = v(corners[k]);
        x[k]          = corners[k][0];
        y[k]          = corners[k][1];
      }
    for (unsigned int q = 0; q < n_qp; ++q)
      {
        const double xi = n_qp == 1 ? 0.0 : fem::solid::gauss_xi[q], eta = n_qp == 1 ? 0.0 : fem::solid::gauss_eta[q];
        const auto   p  = fem::solid::quad_point(x, y, xi, eta);
        const double volume = (n_qp == 1 ? 4.0 : 1.0) * p.det_j * (rz ? p.x : 1.0);
        fem::solid::PointState s;
        s.density        = 7800.0 + 10.0 * q;
        s.energy         = 1.0e4 * (1 + q);
        s.stress         = {1e8, -4e7, -6e7, 3e7 * (q + 1)};
        s.plastic_strain = 0.1 * q;
        s.temperature    = 400.0 + q;
        s.damage         = 0.2;
        e.points.push_back(s);
        e.point_mass.push_back(s.density * volume);
        for (unsigned int k = 0; k < 4; ++k)
          e.node_mass[k] += s.density * volume * p.n[k];
      }
    return e;
  }

  void expect_conserved(const coupling::ConversionBalance &b, const double momentum_scale)
  {
    EXPECT_NEAR(b.particle_mass, b.element_mass, 1e-14 * b.element_mass);
    for (unsigned int d = 0; d < 2; ++d)
      EXPECT_NEAR(b.particle_momentum[d], b.element_momentum[d], 1e-13 * momentum_scale);
    EXPECT_NEAR(b.particle_internal, b.element_internal, 1e-14 * b.element_internal);
  }
} // namespace

// A parallelogram in the plane with an affine velocity field (translation, spin, stretch):
// every particle has the field's velocity at its place (no correction), and carries the
// point's state; mass, momentum and internal energy to round-off, and the cost is >= 0.
TEST(Conversion, ParallelogramCarriesAnAffineFieldExactly)
{
  const std::array<dealii::Point<2>, 4> corners{
    {dealii::Point<2>(0.0, 0.0), dealii::Point<2>(2e-3, 0.5e-3), dealii::Point<2>(2.7e-3, 2.5e-3),
     dealii::Point<2>(0.7e-3, 2e-3)}};
  const auto field = [](const dealii::Point<2> &x) {
    return Vector2({300.0 - 2e4 * x[1] + 5e3 * x[0], -50.0 + 2e4 * x[0] - 1e3 * x[1]});
  };
  for (const unsigned int n : {1u, 2u, 3u, 4u})
    {
      const auto           e = element(corners, field, 1, false);
      sph::ParticleData<2> particles;
      const auto           b = coupling::convert_element(e, n, false, 2, 3, 100, particles);
      ASSERT_EQ(particles.size(), n * n);
      ASSERT_EQ(b.n_particles, n * n);
      expect_conserved(b, b.element_mass * 400.0);
      EXPECT_GE(b.kinetic_cost(), -1e-14 * b.element_kinetic);
      for (unsigned int p = 0; p < particles.size(); ++p)
        {
          const Vector2 v = field(dealii::Point<2>(particles.position[p][0], particles.position[p][1]));
          for (unsigned int d = 0; d < 2; ++d)
            EXPECT_NEAR(particles.velocity[p][d], v[d], 1e-12 * 400.0);
          EXPECT_EQ(particles.id[p], 100 + p);
          EXPECT_EQ(particles.material[p], 2u);
          EXPECT_EQ(particles.body[p], 3u);
          EXPECT_NEAR(particles.density[p], 7800.0, 1e-12);
          EXPECT_NEAR(particles.internal_energy[p], 1e4, 1e-12);
          EXPECT_NEAR(particles.deviator[p].xy, 3e7, 1e-6);
          EXPECT_NEAR(particles.deviator[p].zz, -6e7, 1e-6);
          EXPECT_NEAR(particles.temperature[p], 400.0, 1e-12);
          EXPECT_NEAR(particles.damage[p], 0.2, 1e-15);
          // The parallelogram's sub-squares are equal: equal masses.
          EXPECT_NEAR(particles.mass[p], b.element_mass / (n * n), 1e-14 * b.element_mass);
        }
    }
}

// A square of side a spinning at omega about its centre: the lumped corners hold
// I = M a^2 / 2, the n x n particles I = M a^2 (1 - 1/n^2) / 6, and the cost is the
// difference of omega^2 I / 2.
TEST(Conversion, RigidRotationCostsTheInertiaDifference)
{
  const double a = 1e-3, omega = 1e5;
  const std::array<dealii::Point<2>, 4> corners{{dealii::Point<2>(-a / 2, -a / 2), dealii::Point<2>(a / 2, -a / 2),
                                                 dealii::Point<2>(a / 2, a / 2), dealii::Point<2>(-a / 2, a / 2)}};
  const auto spin = [&](const dealii::Point<2> &x) { return Vector2({-omega * x[1], omega * x[0]}); };
  for (const unsigned int n : {1u, 2u, 5u})
    {
      const auto           e = element(corners, spin, 1, false);
      sph::ParticleData<2> particles;
      const auto           b = coupling::convert_element(e, n, false, 0, 0, 0, particles);
      const double         M = b.element_mass;
      EXPECT_NEAR(b.element_kinetic, 0.5 * omega * omega * M * a * a / 2.0, 1e-13 * b.element_kinetic);
      const double particle = 0.5 * omega * omega * M * a * a * (1.0 - 1.0 / (n * n)) / 6.0;
      EXPECT_NEAR(b.particle_kinetic, particle, 1e-12 * b.element_kinetic);
      EXPECT_NEAR(b.kinetic_cost(), b.element_kinetic - particle, 1e-12 * b.element_kinetic);
      expect_conserved(b, M * omega * a);
    }
}

// A distorted element (plane and r-z, one point and four): the masses follow the sub-squares'
// areas (and radii), the momentum correction restores the corners' momentum to round-off; the
// full element's particles take their quadrant's point (energy, stress, plastic strain).
TEST(Conversion, DistortedElementsConserveMassMomentumAndInternalEnergy)
{
  const std::array<dealii::Point<2>, 4> corners{
    {dealii::Point<2>(1e-3, 0.0), dealii::Point<2>(3.5e-3, 0.3e-3), dealii::Point<2>(3.0e-3, 2.1e-3),
     dealii::Point<2>(0.8e-3, 1.4e-3)}};
  // A field that is not linear: the correction is needed.
  const auto field = [](const dealii::Point<2> &x) {
    return Vector2({200.0 + 4e7 * x[0] * x[1], -700.0 + 3e4 * x[0] - 1e8 * x[1] * x[1]});
  };
  for (const bool rz : {false, true})
    for (const unsigned int n_qp : {1u, 4u})
      for (const unsigned int n : {2u, 3u, 4u})
        {
          SCOPED_TRACE(std::string(rz ? "r-z" : "plane") + ", points " + std::to_string(n_qp) + ", n " + std::to_string(n));
          const auto           e = element(corners, field, n_qp, rz);
          sph::ParticleData<2> particles;
          const auto           b = coupling::convert_element(e, n, rz, 0, 0, 0, particles);
          expect_conserved(b, b.element_mass * 1000.0);
          double per_point[4] = {0.0, 0.0, 0.0, 0.0}, energy = 0.0;
          for (unsigned int p = 0; p < particles.size(); ++p)
            {
              // The point a particle took: its energy says which (1e4 (1 + q)).
              const unsigned int q = static_cast<unsigned int>(std::lround(particles.internal_energy[p] / 1e4)) - 1;
              ASSERT_LT(q, n_qp);
              per_point[q] += particles.mass[p];
              energy += particles.mass[p] * particles.internal_energy[p];
              EXPECT_NEAR(particles.plastic_strain[p], 0.1 * q, 1e-15);
              EXPECT_NEAR(particles.deviator[p].xy, 3e7 * (q + 1), 1e-6);
              EXPECT_NEAR(particles.density[p], 7800.0 + 10.0 * q, 1e-12);
            }
          for (unsigned int q = 0; q < n_qp; ++q)
            EXPECT_NEAR(per_point[q], e.point_mass[q], 1e-14 * b.element_mass);
          EXPECT_NEAR(energy, b.element_internal, 1e-14 * b.element_internal);
          // In the plane the particles' velocities are averages of the corners': no gain.
          if (!rz)
            {
              EXPECT_GE(b.kinetic_cost(), -1e-14 * b.element_kinetic);
            }
        }
  fem::ConvertedElement bad = element(corners, field, 4, false);
  sph::ParticleData<2>  particles;
  EXPECT_THROW(coupling::convert_element(bad, 1, false, 0, 0, 0, particles), std::invalid_argument);
  EXPECT_THROW(coupling::convert_element(bad, 0, false, 0, 0, 0, particles), std::invalid_argument);
}

namespace
{
  /// A steel block 8 x 2 mm (0.25 mm elements, free) flying at 150 m/s, spinning at 2e4 rad/s,
  /// and squeezed along x harder towards its ends (v_x = 150 - 2e4 (x - x_c) |x - x_c| / L): its
  /// ends' elements reach 'pressure' first and convert (with 0.2 GPa: 96 of the 256 elements,
  /// in steps 3 to 35). Elastic-plastic (linear hardening). `convert` false: they erode.
  std::unique_ptr<fem::ExplicitSolid> flying_block(const double pressure, const unsigned int n_qp,
                                                   const bool convert = true, const double buffer = 0.0)
  {
    fem::BodyMesh body;
    body.lower        = {{0.0, 0.0}};
    body.upper        = {{8e-3, 2e-3}};
    body.element_size = 0.25e-3;
    const double rho = 7850.0, K = 160e9, G = 80e9;
    fem::solid::Material steel;
    steel.density                = rho;
    steel.eos                    = materials::EquationOfState(materials::MieGruneisen{rho, std::sqrt(K / rho), 0.0, 0.0});
    steel.strength.kind          = materials::StrengthModel::Kind::linear_hardening;
    steel.strength.shear_modulus = G;
    steel.strength.yield_stress  = 0.4e9;
    steel.strength.hardening_modulus = 2e9;
    fem::SolidParameters p;
    p.integration      = n_qp == 1 ? fem::SolidParameters::Integration::one_point : fem::SolidParameters::Integration::full;
    p.erosion.enabled  = true;
    p.erosion.pressure = pressure;
    p.erosion.convert  = convert;
    p.erosion.buffer   = buffer;
    auto solid = std::make_unique<fem::ExplicitSolid>(MPI_COMM_WORLD, std::vector<fem::BodyMesh>{body},
                                                      std::vector<fem::solid::Material>{steel}, p);
    solid->set_initial_velocity([](const dealii::Point<2> &x, unsigned int) {
      const double s = x[0] - 4e-3, w = 2e4; // spin: 2e4 rad/s about the centre
      return Vector2({150.0 - 2e4 * s * std::abs(s) / 8e-3 - w * (x[1] - 1e-3), 20.0 + w * s});
    });
    return solid;
  }

  double solid_mass(const fem::ExplicitSolid &solid)
  {
    double m = 0.0;
    for (const auto &c : solid.cell_samples())
      m += c.mass;
    return m;
  }

  std::string state_hash(const fem::ExplicitSolid &solid)
  {
    const auto     s = solid.state();
    base::Checksum h;
    h.add(s.position);
    h.add(s.velocity);
    h.add(s.force);
    h.add(s.points);
    h.add(s.accounts);
    return h.hex();
  }
} // namespace

// The block's ends convert over 300 steps. At every step that converts: the particles made of
// the records have the mass, momentum and energy (kinetic + internal + the booked cost) the
// solid booked as converted, to 1e-12; the solid's mass falls by what converted, its momentum
// with the converted momentum stays the initial one (no walls) to 1e-12 of its scale. The
// first conversion leaves the energy balance where the same block without conversion has it
// in that step (to 1e-12 of the energy: the hand-over books exactly what left); over the run
// the balance stays at the scheme's error, 1e-4 (eroding the same elements instead leaves
// their nodes' kinetic energy without the forces' last half kick: 1.7e-4 here).
TEST(Conversion, FlyingBlockHandsItsEndsToParticles)
{
  for (const unsigned int n_qp : {1u, 4u})
    {
      SCOPED_TRACE("points " + std::to_string(n_qp));
      auto         solid = flying_block(0.2e9, n_qp);
      auto         plain = flying_block(0.0, n_qp, false);
      const double M     = solid_mass(*solid);
      const double E0    = solid->energy().initial_total;
      const double P0    = solid->momentum().scale;
      sph::ParticleData<2>        particles;
      coupling::ConversionBalance all;
      unsigned int                n_steps_converting = 0;
      double                      booked = 0.0;
      Vector2                     booked_momentum;
      for (unsigned int step = 0; step < 300; ++step)
        {
          const double converted_before = solid->energy().converted;
          const Vector2 momentum_before = solid->momentum().converted;
          solid->step(solid->stable_time_step().dt);
          plain->step(plain->stable_time_step().dt);
          if (solid->converted().empty())
            continue;
          if (++n_steps_converting == 1)
            {
              EXPECT_NEAR(solid->energy().balance(), plain->energy().balance(), 1e-12 * E0);
            }
          coupling::ConversionBalance b;
          for (const auto &e : solid->converted())
            b += coupling::convert_element(e, 2, false, 0, 0, particles.size(), particles);
          all += b;
          // What the solid booked in this step is what the elements carried, and what the
          // particles have with the cost.
          const double step_booked = solid->energy().converted - converted_before;
          EXPECT_NEAR(step_booked, b.element_kinetic + b.element_internal, 1e-12 * E0);
          EXPECT_NEAR(step_booked, b.particle_kinetic + b.particle_internal + b.kinetic_cost(), 1e-12 * E0);
          const Vector2 step_momentum = solid->momentum().converted - momentum_before;
          for (unsigned int d = 0; d < 2; ++d)
            {
              EXPECT_NEAR(step_momentum[d], b.particle_momentum[d], 1e-12 * P0);
              EXPECT_NEAR(solid->momentum().momentum[d] + solid->momentum().converted[d],
                          solid->momentum().initial[d], 1e-12 * P0);
            }
          booked = solid->energy().converted;
          booked_momentum = solid->momentum().converted;
        }
      ASSERT_GT(n_steps_converting, 3u);
      ASSERT_GT(solid->n_converted(), 8u);
      ASSERT_LT(solid->n_converted(), 200u); // of 256: not all
      EXPECT_EQ(particles.size(), 4 * solid->n_converted());
      EXPECT_NEAR(all.particle_mass, solid->converted_mass(), 1e-12 * M);
      EXPECT_NEAR(solid_mass(*solid) + solid->converted_mass(), M, 1e-12 * M);
      EXPECT_NEAR(booked, all.particle_kinetic + all.particle_internal + all.kinetic_cost(), 1e-12 * E0);
      for (unsigned int d = 0; d < 2; ++d)
        EXPECT_NEAR(booked_momentum[d], all.particle_momentum[d], 1e-12 * P0);
      // The cost is a small part of what moved.
      EXPECT_GT(all.kinetic_cost(), 0.0);
      EXPECT_LT(all.kinetic_cost(), 0.05 * all.element_kinetic);
      EXPECT_LT(std::abs(solid->energy().balance()), 1e-4 * E0);
    }
}

// A restart across conversions: 10 steps (three conversions), the state, a new solid restored
// from it, 50 more (three more conversions); against 60 steps at once: the same state to the last bit (the lumped masses rebuilt from
// the remaining cells), and the same conversions.
TEST(Conversion, RestartAcrossConversionsIsBitForBit)
{
  auto         whole = flying_block(0.2e9, 1);
  unsigned int converted_late = 0;
  for (unsigned int step = 0; step < 60; ++step)
    {
      whole->step(whole->stable_time_step().dt);
      if (step >= 10)
        converted_late += whole->converted().size();
    }
  auto first = flying_block(0.2e9, 1);
  for (unsigned int step = 0; step < 10; ++step)
    first->step(first->stable_time_step().dt);
  ASSERT_GT(first->n_converted(), 0u);
  ASSERT_GT(converted_late, 0u);
  const auto saved  = first->state();
  auto       second = flying_block(0.2e9, 1);
  second->restore(saved);
  unsigned int converted_after = 0;
  for (unsigned int step = 0; step < 50; ++step)
    {
      second->step(second->stable_time_step().dt);
      converted_after += second->converted().size();
    }
  EXPECT_EQ(converted_after, converted_late);
  EXPECT_EQ(second->n_converted(), whole->n_converted());
  EXPECT_EQ(state_hash(*second), state_hash(*whole));
}

namespace
{
  dealii::Point<2> centre(const fem::ConvertedElement &e)
  {
    return dealii::Point<2>(0.25 * (e.corner[0][0] + e.corner[1][0] + e.corner[2][0] + e.corner[3][0]),
                            0.25 * (e.corner[0][1] + e.corner[1][1] + e.corner[2][1] + e.corner[3][1]));
  }
} // namespace

// The conversion buffer (Erosion::buffer, Hybrid/Conversion buffer): the flying block's ends
// with a buffer of 0.6 mm (2.4 elements). Until the first conversion the run is the run
// without (the same bits); in that step the buffered solid converts the elements that meet the
// criterion (the same ones as without) and every live element whose centre lies within 0.6 mm
// of one of theirs, and no other: what remains is more than 0.6 mm from every converting
// element (measured: 40 elements meet the criterion in step 4, 108 convert). Over 120 steps
// each conversion hands over what it booked (mass and momentum to 1e-12, energy as booked),
// and the balance stays at the scheme's error, 1e-4 (measured 1.4e-5; 152 of 256 converted).
TEST(Conversion, BufferTakesTheLiveElementsWithinItsReach)
{
  const double reach = 0.6e-3;
  auto         plain = flying_block(0.2e9, 1);
  auto         wide  = flying_block(0.2e9, 1, true, reach);
  const double M = solid_mass(*wide), E0 = wide->energy().initial_total, P0 = wide->momentum().scale;
  unsigned int step = 0;
  while (plain->converted().empty() && step < 100)
    {
      ASSERT_EQ(state_hash(*plain), state_hash(*wide)) << "step " << step;
      const double dt = plain->stable_time_step().dt;
      plain->step(dt);
      wide->step(dt);
      ++step;
    }
  ASSERT_FALSE(plain->converted().empty());
  std::set<unsigned int> seeds;
  for (const auto &e : plain->converted())
    seeds.insert(e.index);
  const auto near_a_seed = [&](const dealii::Point<2> &x) {
    for (const auto &s : plain->converted())
      if (x.distance(centre(s)) <= reach)
        return true;
    return false;
  };
  unsigned int n_seeds_converted = 0;
  for (const auto &e : wide->converted())
    {
      if (seeds.count(e.index))
        ++n_seeds_converted;
      else
        EXPECT_TRUE(near_a_seed(centre(e))) << "cell " << e.index;
    }
  EXPECT_EQ(n_seeds_converted, seeds.size());
  EXPECT_GT(wide->converted().size(), 2 * seeds.size());
  for (const auto &c : wide->cell_samples())
    {
      if (!c.eroded)
        {
          EXPECT_FALSE(near_a_seed(c.centre)) << "a live cell at " << c.centre;
        }
    }

  // The hand-over of every conversion, over the next steps.
  sph::ParticleData<2>        particles;
  coupling::ConversionBalance all;
  for (const auto &e : wide->converted())
    all += coupling::convert_element(e, 1, false, 0, 0, particles.size(), particles);
  for (; step < 120; ++step)
    {
      const double  converted_before = wide->energy().converted;
      const Vector2 momentum_before  = wide->momentum().converted;
      wide->step(wide->stable_time_step().dt);
      if (wide->converted().empty())
        continue;
      coupling::ConversionBalance b;
      for (const auto &e : wide->converted())
        b += coupling::convert_element(e, 1, false, 0, 0, particles.size(), particles);
      all += b;
      EXPECT_NEAR(wide->energy().converted - converted_before, b.particle_kinetic + b.particle_internal + b.kinetic_cost(),
                  1e-12 * E0);
      for (unsigned int d = 0; d < 2; ++d)
        EXPECT_NEAR(wide->momentum().converted[d] - momentum_before[d], b.particle_momentum[d], 1e-12 * P0);
    }
  EXPECT_GT(wide->n_converted(), plain->n_converted());
  EXPECT_NEAR(all.particle_mass, wide->converted_mass(), 1e-12 * M);
  EXPECT_NEAR(solid_mass(*wide) + wide->converted_mass(), M, 1e-12 * M);
  for (unsigned int d = 0; d < 2; ++d)
    EXPECT_NEAR(wide->momentum().momentum[d] + wide->momentum().converted[d], wide->momentum().initial[d], 1e-12 * P0);
  EXPECT_LT(std::abs(wide->energy().balance()), 1e-4 * E0);
}
