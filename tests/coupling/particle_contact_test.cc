// Contact between particles and the FE solid's surface (coupling/particle_contact.h): a
// particle touches a segment at its radius sqrt(A) / 2, the penalty force k (r - d) along the
// outward normal with the reaction split over the segment's ends (the forces sum to zero), the
// mesh nodes only carry the segments, and an allowance is kept per particle id.
#include <coupling/particle_contact.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sphfem;
using namespace sphfem::fem;

namespace
{
  contact::Node node(const unsigned long id, const double x, const double y, const double mass)
  {
    contact::Node n;
    n.id   = id;
    n.x    = {{x, y}};
    n.mass = mass;
    return n;
  }

  /// The top edge of a cell below y = 0 (outward normal +y), from (1e-5, 0) to (0, 0).
  void surface(std::vector<contact::Node> &nodes, std::vector<contact::Segment> &segments)
  {
    nodes = {node(1, 0.0, 0.0, 2.0), node(2, 1e-5, 0.0, 2.0), node(3, 0.0, -1e-5, 2.0), node(4, 1e-5, -1e-5, 2.0)};
    contact::Segment s;
    s.cell      = 0;
    s.edge      = 2;
    s.ends      = {{2, 1}};
    s.others    = {{3, 4}};
    s.thickness = 1e-5;
    segments    = {s};
  }
} // namespace

// A particle of area 1e-10 m^2 (radius 5 um) with its centre 4.9 um above the segment at
// xi = 0.75 from node 2 penetrates 0.1 um: f = k 0.1 um along +y, k = f_s m* / dt0^2 with the
// reduced mass of the particle (1) and the segment point (2): 2/3.
TEST(ParticleContact, PenaltyForceAtTheParticlesRadius)
{
  std::vector<contact::Node>    nodes;
  std::vector<contact::Segment> segments;
  surface(nodes, segments);
  sph::ParticleData<2> p;
  p.add(sph::Vector<2>({0.25e-5, 4.9e-6}), sph::Vector<2>(), 1.0, 1e10, 0.0, 0, 1); // area m / rho = 1e-10
  p.id.back() = 17;
  const contact::Parameters cp{0.5, 0.0, 1e-9};
  // Already in contact at the last evaluation with no allowance.
  const auto r = coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {{17u, 0.0}});
  ASSERT_EQ(r.n_contacts, 1u);
  const double k = 0.5 * (2.0 / 3.0) / 1e-18, f = k * 1e-7;
  EXPECT_NEAR(r.particle_force[0][1], f, 1e-6 * f);
  EXPECT_NEAR(r.particle_force[0][0], 0.0, 1e-12 * f);
  EXPECT_NEAR(r.max_penetration, 1e-7, 1e-13);
  ASSERT_EQ(r.node_force.size(), 2u);
  double sum = r.particle_force[0][1];
  for (const auto &[id, g] : r.node_force)
    {
      // Node 2 (xi = 0.75 from it) takes a quarter, node 1 three quarters.
      EXPECT_NEAR(g[1], -(id == 2 ? 0.25 : 0.75) * f, 1e-6 * f);
      sum += g[1];
    }
  EXPECT_NEAR(sum, 0.0, 1e-12 * f);
  ASSERT_EQ(r.allowance.count(17), 1u);
  EXPECT_NEAR(r.allowance.at(17), 0.0, 1e-15);
  // At 5.1 um (0.1 um short of touching): no force. In r-z the same particle at r = 2.5 um with
  // mass per radian m r has the same area.
  p.position[0][1] = 5.1e-6;
  EXPECT_EQ(coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {}).n_contacts, 0u);
  p.position[0][1] = 4.9e-6;
  p.mass[0]        = 0.25e-5;
  const auto rz    = coupling::particle_contact(nodes, segments, p, true, cp, 1e-9, {{17u, 0.0}});
  EXPECT_NEAR(rz.max_penetration, 1e-7, 1e-13);
}

// A particle that arrives 0.1 um deep at 10 m/s in a step of 1 ns is allowed the 0.09 um its
// approach does not explain; a mesh node inside the segment (a node of the solid) gets nothing
// (its contact is the solid's own).
// Failed material that the particles spread thin keeps the radius of its material's
// reference density: the particle of the first test expanded to 1/100 of it (1e8 kg/m^3 for
// 1e10; radius 50 um by its density) with its centre 48 um above the segment touches it when
// the radius follows the density (2 um deep: a radius that grows as the particle thins pushes
// it out by a penetration no approach made), and not with the reference densities given;
// at 4.9 um it touches by the reference radius (5 um), 0.1 um deep, as before.
TEST(ParticleContact, ThinnedParticleKeepsItsMaterialsRadius)
{
  std::vector<contact::Node>    nodes;
  std::vector<contact::Segment> segments;
  surface(nodes, segments);
  sph::ParticleData<2> p;
  p.add(sph::Vector<2>({0.25e-5, 48e-6}), sph::Vector<2>(), 1.0, 1e8, 0.0, 0, 1);
  p.id.back() = 17;
  const contact::Parameters cp{0.5, 0.0, 1e-9};
  const std::vector<double> reference{1e10}; // material 0
  const auto by_density = coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {{17u, 0.0}});
  ASSERT_EQ(by_density.n_contacts, 1u);
  EXPECT_NEAR(by_density.max_penetration, 2e-6, 1e-12);
  EXPECT_EQ(coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {{17u, 0.0}}, nullptr, reference)
              .n_contacts,
            0u);
  p.position[0] = sph::Vector<2>({0.25e-5, 4.9e-6});
  const auto near = coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {{17u, 0.0}}, nullptr, reference);
  ASSERT_EQ(near.n_contacts, 1u);
  EXPECT_NEAR(near.max_penetration, 1e-7, 1e-13);
  const double k = 0.5 * (2.0 / 3.0) / 1e-18;
  EXPECT_NEAR(near.particle_force[0][1], k * 1e-7, 1e-6 * k * 1e-7);
}

TEST(ParticleContact, AllowanceAndMeshNodesAreNoSlaves)
{
  std::vector<contact::Node>    nodes;
  std::vector<contact::Segment> segments;
  surface(nodes, segments);
  nodes.push_back(node(5, 0.5e-5, -1e-7, 1.0)); // a mesh node just behind the surface
  sph::ParticleData<2> p;
  p.add(sph::Vector<2>({0.25e-5, 4.9e-6}), sph::Vector<2>({0.0, -10.0}), 1.0, 1e10, 0.0, 0, 1);
  const contact::Parameters cp{0.5, 0.0, 1e-9};
  const auto                r = coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {});
  ASSERT_EQ(r.n_contacts, 1u);
  EXPECT_NEAR(r.allowance.at(0), 0.9e-7, 1e-15);
  const double k = 0.5 * (2.0 / 3.0) / 1e-18;
  EXPECT_NEAR(r.particle_force[0][1], k * 1e-8, 1e-6 * k * 1e-8);
  for (const auto &[id, g] : r.node_force)
    EXPECT_NE(id, 5u);
}

// A particle made on the face (its centre at its radius above the segment at xi = 0.25 from
// node 2) is tied there: pulled 0.2 um away (up) and 0.1 um sideways it gets the spring force
// k (x_bond - x) back in both directions, the ends the opposite split 0.75 / 0.25; moved more
// than its radius away, or failed, the tie breaks and nothing is left.
TEST(ParticleContact, TiedParticleCarriesTensionAndShearUntilItBreaks)
{
  std::vector<contact::Node>    nodes;
  std::vector<contact::Segment> segments;
  surface(nodes, segments);
  sph::ParticleData<2> p;
  p.add(sph::Vector<2>({0.75e-5, 5e-6}), sph::Vector<2>(), 1.0, 1e10, 0.0, 0, 1); // radius 5 um
  p.id.back() = 3;
  std::map<unsigned int, coupling::Tie> ties;
  // Only to a face of its own body: the segment's block 0 is body 2 here, then body 1.
  ASSERT_EQ(coupling::tie_particles(nodes, segments, p, false, {3u}, ties, {2u}), 0u);
  EXPECT_TRUE(ties.empty());
  ASSERT_EQ(coupling::tie_particles(nodes, segments, p, false, {3u}, ties, {1u}), 1u);
  ASSERT_EQ(ties.count(3), 1u);
  EXPECT_NEAR(ties.at(3).xi, 0.25, 1e-12); // from node 2 at x = 1e-5 towards node 1 at 0
  const contact::Parameters cp{0.5, 0.0, 1e-9};
  p.position[0] = sph::Vector<2>({0.75e-5 + 1e-7, 5e-6 + 2e-7});
  auto r = coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {}, &ties);
  EXPECT_EQ(r.n_tied, 1u);
  EXPECT_EQ(r.n_contacts, 0u);
  const double m_master = 0.75 * 2.0 + 0.25 * 2.0, k = 0.5 * (m_master / (1.0 + m_master)) / 1e-18;
  EXPECT_NEAR(r.particle_force[0][0], -k * 1e-7, 1e-6 * k * 1e-7);
  EXPECT_NEAR(r.particle_force[0][1], -k * 2e-7, 1e-6 * k * 2e-7);
  double sum[2] = {r.particle_force[0][0], r.particle_force[0][1]};
  for (const auto &[id, f] : r.node_force)
    {
      EXPECT_NEAR(f[1], (id == 2 ? 0.75 : 0.25) * k * 2e-7, 1e-6 * k * 2e-7);
      sum[0] += f[0];
      sum[1] += f[1];
    }
  EXPECT_NEAR(sum[0], 0.0, 1e-12 * k * 2e-7);
  EXPECT_NEAR(sum[1], 0.0, 1e-12 * k * 2e-7);
  // 6 um away from the bond point (more than the radius): broken for good.
  p.position[0][1] = 5e-6 + 6e-6;
  r = coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {}, &ties);
  EXPECT_EQ(r.n_ties_broken, 1u);
  EXPECT_TRUE(ties.empty());
  EXPECT_NEAR(r.particle_force[0][1], 0.0, 1e-30);
  // A failed particle's tie breaks at once.
  ASSERT_EQ(coupling::tie_particles(nodes, segments, p, false, {3u}, ties, {1u}), 0u); // too far to tie
  p.position[0][1] = 5e-6;
  ASSERT_EQ(coupling::tie_particles(nodes, segments, p, false, {3u}, ties, {1u}), 1u);
  p.failed[0] = 1;
  r = coupling::particle_contact(nodes, segments, p, false, cp, 1e-9, {}, &ties);
  EXPECT_EQ(r.n_ties_broken, 1u);
  EXPECT_EQ(r.n_tied, 0u);
}
