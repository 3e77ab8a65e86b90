// Unit tests of the SPH-FEM interface layer (coupling/interface_layer.h, DESIGN.md section 7):
// the gather reproduces a linear FE field at the interface particles, the scatter is its
// transpose (momentum and power), and the coupled system passes the patch test: a uniform strain
// across the interface is an equilibrium of both the SPH particles and the FE nodes.
#include <coupling/interface_layer.h>
#include <fem/elastodynamics.h>
#include <materials/eos.h>
#include <sph/riemann_hydro.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>

using namespace sphfem;
using dealii::Point;

namespace
{
  constexpr double spacing = 1e-3, density = 7850.0, eta = 1.5;
  const auto       elastic = materials::LinearElastic::from_young_poisson(200e9, 0.3);

  /// A strip: FE for x < 20 spacings (roller sides), SPH particles for 20..40 spacings,
  /// periodic across (8 spacings), under the uniform strain eps_xx = strain.
  struct Strip
  {
    std::unique_ptr<fem::ExplicitElastodynamics> fem;
    std::unique_ptr<coupling::InterfaceLayer>    layer;
    sph::ParticleData<2>                         particles;
    std::unique_ptr<sph::RiemannHydro<2>>        hydro;
    sph::Rates<2>                                rates;
    std::vector<double>                          weights;
    double                                       sigma_xx = 0.0;

    /// `own_stress`: the interface particles keep their own stress; `own_weights`: the layer's
    /// elements take InterfaceLayer::own_stress_weights() instead of stiffness_weights().
    explicit Strip(const double strain, const bool weighted = true, const bool own_stress = false,
                   const bool own_weights = false)
    {
      const double  face = 20 * spacing, height = 8 * spacing;
      fem::BodyMesh mesh;
      mesh.lower        = {{0.0, 0.0}};
      mesh.upper        = {{face, height}};
      mesh.element_size = spacing;
      mesh.lower_faces  = {{fem::FaceType::free, fem::FaceType::fixed_y}};
      mesh.upper_faces  = {{fem::FaceType::free, fem::FaceType::fixed_y}};
      fem::SolverParameters parameters;
      weights = own_weights ? coupling::InterfaceLayer::own_stress_weights(eta, 3) :
                             coupling::InterfaceLayer::stiffness_weights(eta);
      if (weighted)
        parameters.stiffness_weight = [this, face](const Point<2> &x, unsigned int) {
          const unsigned int k = static_cast<unsigned int>(std::floor((face - x[0]) / spacing));
          return k < weights.size() ? weights[k] : 1.0;
        };
      fem = std::make_unique<fem::ExplicitElastodynamics>(MPI_COMM_WORLD, std::vector<fem::BodyMesh>{mesh},
                                                          std::vector<fem::Material>{{density, elastic}},
                                                          parameters);
      fem->set_displacement([strain](const Point<2> &x) {
        return dealii::Tensor<1, 2>({strain * x[0], 0.0});
      });

      std::vector<coupling::InterfaceLayer::Site> sites;
      for (unsigned int row = 0; row < 3; ++row)
        for (unsigned int k = 0; k < 8; ++k)
          sites.push_back({Point<2>(face - (row + 0.5) * spacing, (k + 0.5) * spacing),
                           spacing * spacing, eta * spacing, 0, 0,
                           Point<2>(face - (row + 0.5) * spacing, (k + 0.5) * spacing)});
      layer = std::make_unique<coupling::InterfaceLayer>(
        *fem, sites,
        own_stress ? coupling::InterfaceLayer::StressSource::own :
                     coupling::InterfaceLayer::StressSource::finite_element);

      // The SPH part in the same state: p = -K eps, S from the uniaxial strain.
      const double bulk = elastic.bulk_modulus(), mu = elastic.mu;
      const auto   s    = elastic.stress({{strain, 0.0, 0.0, 0.0}});
      sigma_xx          = s[0];
      const double p    = -(s[0] + s[1] + s[3]) / 3.0;
      for (unsigned int i = 0; i < 20; ++i)
        for (unsigned int k = 0; k < 8; ++k)
          {
            const double X = face + (i + 0.5) * spacing;
            particles.add(sph::Vector<2>({X * (1.0 + strain), (k + 0.5) * spacing}),
                          sph::Vector<2>(), density * spacing * spacing,
                          density / (1.0 + strain), 0.0, 0, 0);
            particles.deviator.back().xx = s[0] + p;
            particles.deviator.back().yy = s[1] + p;
            particles.deviator.back().zz = s[3] + p;
          }
      sph::Domain<2> domain;
      domain.lower   = sph::Vector<2>({-1.0, 0.0});
      domain.upper   = sph::Vector<2>({1.0, height});
      domain.type[1] = {{sph::BoundaryType::periodic, sph::BoundaryType::periodic}};
      materials::StrengthModel strength;
      strength.kind          = materials::StrengthModel::Kind::elastic;
      strength.shear_modulus = mu;
      sph::SchemeParameters scheme;
      scheme.smoothing_factor = eta;
      hydro                   = std::make_unique<sph::RiemannHydro<2>>(
        scheme,
        std::vector<materials::EquationOfState>{materials::EquationOfState(
          materials::MieGruneisen{density, std::sqrt(bulk / density), 0.0, 0.0})},
        domain, std::vector<materials::StrengthModel>{strength});
      hydro->set_interface(&layer->particles());
      hydro->compute_rates(particles, rates);
      layer->apply_forces(*fem, 0.0);
    }

    /// The largest x residuals of the patch test: of the FE nodes (internal force against the
    /// returned point forces, away from the strip's far end) and of the SPH particles (away
    /// from the SPH block's free end).
    std::array<double, 2> residuals()
    {
      const auto   nodes    = fem->internal_force();
      const auto  &f        = fem->point_forces();
      double       worst_fe = 0.0, worst_sph = 0.0;
      for (unsigned int r = 0; r < nodes.size(); ++r)
        if (nodes[r].component == 0 && nodes[r].x[0] > 1.5 * spacing)
          worst_fe = std::max(worst_fe, std::abs(f[r] - nodes[r].value));
      for (unsigned int i = 0; i < particles.n_real; ++i)
        if (particles.position[i][0] < 35e-3)
          worst_sph = std::max(worst_sph, std::abs(rates.force[i][0]));
      return {{worst_fe, worst_sph}};
    }
  };
} // namespace

TEST(InterfaceLayer, GatherReproducesALinearField)
{
  const double strain = 1e-4;
  Strip        strip(strain);
  const auto  &layer = strip.layer->particles();
  for (unsigned int k = 0; k < layer.size(); ++k)
    {
      // x = X (1 + eps) exactly (Q1 interpolates a linear field), rho = rho0 / (1 + eps).
      const double X = 20e-3 - (k / 8 + 0.5) * spacing;
      EXPECT_NEAR(layer.position[k][0], X * (1.0 + strain), 1e-15);
      EXPECT_NEAR(layer.density[k], density / (1.0 + strain), 1e-9);
      EXPECT_NEAR(layer.deviator[k].xx - layer.pressure[k], strip.sigma_xx, 1e-6 * std::abs(strip.sigma_xx));
      EXPECT_NEAR(layer.sound_speed[k], elastic.longitudinal_speed(density / (1.0 + strain)), 1e-6);
    }
}

TEST(InterfaceLayer, ScatterIsTheTransposeOfTheGather)
{
  // Total force: the FE nodes receive exactly the sum of the forces on the interface
  // particles (partition of unity), which is minus what the real particles got.
  Strip        strip(1e-4);
  const auto  &f = strip.fem->point_forces();
  const auto   nodes = strip.fem->internal_force();
  double       fe_sum[2] = {0, 0};
  for (unsigned int r = 0; r < f.size(); ++r)
    fe_sum[nodes[r].component] += f[r];
  const auto   total = strip.layer->total_force();
  double       real_sum[2] = {0, 0}, scale = 0;
  for (unsigned int i = 0; i < strip.particles.n_real; ++i)
    for (unsigned int d = 0; d < 2; ++d)
      {
        real_sum[d] += strip.rates.force[i][d];
        scale += std::abs(strip.rates.force[i][d]);
      }
  for (unsigned int d = 0; d < 2; ++d)
    {
      EXPECT_NEAR(fe_sum[d], total[d], 1e-12 * std::abs(strip.sigma_xx) * 8e-3);
      EXPECT_NEAR(total[d] + real_sum[d], 0.0, 1e-12 * std::abs(strip.sigma_xx) * 8e-3);
    }
  // The pairs carry the stress across the face: |sum f| = |sigma_xx| x height within the
  // lattice kernel-sum error (0.67 % measured at eta 1.5; tolerance 1 %).
  EXPECT_NEAR(std::abs(total[0]), std::abs(strip.sigma_xx) * 8e-3, 1e-2 * std::abs(strip.sigma_xx) * 8e-3);
}

TEST(InterfaceLayer, UniformStrainIsAnEquilibrium)
{
  // The patch test of the coupled system: with the layer's stiffness fractions the residual
  // forces of the FE nodes near the face and of the SPH particles next to it are a small
  // fraction of the stress force sigma_xx x spacing (per unit thickness) of one row; without
  // them the FE face unloads (the residual is of the order of the stress force itself).
  for (const bool weighted : {true, false})
    {
      Strip strip(1e-4, weighted);
      const auto [worst_fe, worst_sph] = strip.residuals();
      const double unit                = std::abs(strip.sigma_xx) * spacing;
      std::cout << (weighted ? "weighted" : "unweighted") << ": FE residual " << worst_fe / unit
                << ", SPH residual " << worst_sph / unit << " of sigma_xx x spacing" << std::endl;
      if (weighted)
        {
          EXPECT_LT(worst_fe / unit, 0.02);
          EXPECT_LT(worst_sph / unit, 0.02);
        }
      else
        EXPECT_GT(worst_fe / unit, 0.1);
    }
}

TEST(InterfaceLayer, OwnStressWeightsBalanceTheLayerEdge)
{
  // With their own stress the interface rows are part of the SPH body, which ends at the
  // layer's edge: the weights rise from w_0 (what the missing pairs leave the first element row)
  // to 1 beyond the layer, in steps of half the edge forces of the rows on either side.
  for (const double e : {1.2, 1.5})
    {
      const unsigned int n_rows = static_cast<unsigned int>(std::floor(2.0 * e + 0.5));
      const auto         w      = coupling::InterfaceLayer::own_stress_weights(e, n_rows);
      ASSERT_EQ(w.size(), n_rows);
      for (unsigned int k = 0; k < n_rows; ++k)
        {
          EXPECT_GE(w[k], 0.0) << e;
          EXPECT_LT(w[k], 1.0) << e;
          if (k > 0)
            {
              EXPECT_GT(w[k], w[k - 1]) << e;
            }
        }
      // The last step to 1 is half the last row's edge force; the steps sum to 1.
      EXPECT_GT(w.back(), 0.5) << e;
    }
  // eta = 1.5: the first row's support (3 spacings) ends inside the layer (3 rows): w_0 = 0.
  EXPECT_NEAR(coupling::InterfaceLayer::own_stress_weights(1.5, 3)[0], 0.0, 1e-12);
}

TEST(InterfaceLayer, UniformStrainIsAnEquilibriumWithOwnStress)
{
  // The patch test with the interface particles' own stress (starting from the FE's) and the
  // pairs between them carrying force: the FE nodes (with the weights of the SPH body's edge)
  // and the SPH particles next to the interface balance to a small fraction of sigma_xx x
  // spacing; with the fe weights instead the layer's stress is counted twice.
  for (const bool own_weights : {true, false})
    {
      Strip strip(1e-4, true, true, own_weights);
      const auto [worst_fe, worst_sph] = strip.residuals();
      const double unit                = std::abs(strip.sigma_xx) * spacing;
      std::cout << (own_weights ? "own-stress weights" : "fe weights") << ": FE residual "
                << worst_fe / unit << ", SPH residual " << worst_sph / unit
                << " of sigma_xx x spacing" << std::endl;
      EXPECT_LT(worst_sph / unit, 0.02);
      if (own_weights)
        EXPECT_LT(worst_fe / unit, 0.02);
      else
        EXPECT_GT(worst_fe / unit, 0.1);
    }
}
