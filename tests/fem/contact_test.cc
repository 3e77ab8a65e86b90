// The FE solid's contact (fem/contact.h, fem/solid.h): the penalty law on one node and segment,
// and two identical elastic bars that collide (DESIGN.md section 8): the contact stress
// rho c_d v0 / 2, the contact time 2 L / c_d and the exchange of the velocities.
#include <fem/contact.h>
#include <fem/solid.h>

#include "elastic_steel.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <array>

#include <cmath>

using namespace sphfem;
using namespace sphfem::fem;

namespace
{
  contact::Node node(const unsigned long id, const unsigned int body, const double x, const double y,
                     const double mass, const double vx = 0.0)
  {
    contact::Node n;
    n.id   = id;
    n.body = body;
    n.x    = {{x, y}};
    n.v    = {{vx, 0.0}};
    n.mass = mass;
    return n;
  }

  /// The top edge (edge 2) of cell `cell` of body 0, 10 um thick, from node ends[0] to
  /// ends[1]; `others` the cell's two other nodes.
  contact::Segment top_edge(const unsigned long cell, const std::array<unsigned long, 2> &ends,
                            const std::array<unsigned long, 2> &others)
  {
    contact::Segment s;
    s.cell      = cell;
    s.edge      = 2;
    s.ends      = ends;
    s.others    = others;
    s.body      = 0;
    s.thickness = 1e-5;
    return s;
  }
} // namespace

// A node 0.1 um inside a segment of another body (the segment's outward normal is +y): the
// force on it is k g along +y, k = f_s m* / dt0^2, the master's nodes take the reaction split
// by the projection, and the forces sum to zero.
TEST(Contact, PenaltyForceOnOneNode)
{
  // The top edge of a cell below y = 0, counter-clockwise from node 2 (1e-5, 0) to node 1
  // (0, 0): the outward normal (t_y, -t_x) / |t| is +y.
  std::vector<contact::Node> nodes{node(1, 0, 0.0, 0.0, 2.0), node(2, 0, 1e-5, 0.0, 2.0),
                                   node(3, 0, 0.0, -1e-5, 2.0), node(4, 0, 1e-5, -1e-5, 2.0),
                                   node(5, 1, 0.25e-5, -1e-7, 1.0)};
  const contact::Segment s = top_edge(0, {{2, 1}}, {{3, 4}});
  const contact::Parameters p{0.5, 0.0, 1e-9};
  // In contact at the last evaluation, with no allowance (one that had just arrived would be
  // allowed the penetration its approach does not explain: see below).
  const std::vector<double> in_contact(nodes.size(), 0.0);
  const auto                r = contact::node_to_segment(nodes, {s}, p, 1e-9, in_contact);
  ASSERT_EQ(r.n_contacts, 1u);
  // xi = 0.75 from node 2: the master point's mass 0.25 * 2 + 0.75 * 2 = 2, m* = 2 / 3.
  const double k = 0.5 * (2.0 / 3.0) / 1e-18;
  EXPECT_NEAR(r.force[4][1], k * 1e-7, 1e-9 * k * 1e-7);
  EXPECT_NEAR(r.force[4][0], 0.0, 1e-12 * k * 1e-7);
  EXPECT_NEAR(r.force[1][1], -0.25 * k * 1e-7, 1e-9 * k * 1e-7); // node 2 (xi = 0.75 from it: 0.25)
  EXPECT_NEAR(r.force[0][1], -0.75 * k * 1e-7, 1e-9 * k * 1e-7);
  double sum = 0.0;
  for (const auto &f : r.force)
    sum += f[1];
  EXPECT_NEAR(sum, 0.0, 1e-12 * k * 1e-7);
  EXPECT_NEAR(r.max_penetration, 1e-7, 1e-15);
  // Above the surface, or deeper than half the element: no contact.
  nodes[4].x[1] = 1e-8;
  EXPECT_EQ(contact::node_to_segment(nodes, {s}, p, 1e-9, in_contact).n_contacts, 0u);
  nodes[4].x[1] = -0.6e-5;
  EXPECT_EQ(contact::node_to_segment(nodes, {s}, p, 1e-9, in_contact).n_contacts, 0u);
  // A node that arrives 0.1 um deep at 10 m/s in a step of 1 ns is allowed 0.09 um of it: the
  // spring takes only the 0.01 um its approach explains (no energy out of nothing).
  nodes[4].x[1] = -1e-7;
  nodes[4].v[1] = -10.0;
  const auto arriving = contact::node_to_segment(nodes, {s}, p, 1e-9);
  EXPECT_NEAR(arriving.allowance[4], 0.9e-7, 1e-15);
  EXPECT_NEAR(arriving.force[4][1], k * 1e-8, 1e-6 * k * 1e-8);
  // It backs out to 0.05 um: the allowance follows it down; the spring is slack.
  nodes[4].x[1] = -0.5e-7;
  const auto backing = contact::node_to_segment(nodes, {s}, p, 1e-9, arriving.allowance);
  EXPECT_NEAR(backing.allowance[4], 0.5e-7, 1e-15);
  EXPECT_NEAR(backing.force[4][1], 0.0, 1e-12 * k * 1e-8);
  nodes[4].v[1] = 0.0;
  // Coulomb friction: sliding at 100 m/s along x (m* v / dt is above mu f_n), the tangential
  // force is mu f_n against it.
  nodes[4].x[1] = -1e-7;
  nodes[4].v[0] = 100.0;
  const contact::Parameters pf{0.5, 0.3, 1e-9};
  const auto                rf = contact::node_to_segment(nodes, {s}, pf, 1e-9, in_contact);
  EXPECT_NEAR(rf.force[4][0], -0.3 * k * 1e-7, 1e-9 * k * 1e-7);
  double sum_x = 0.0;
  for (const auto &f : rf.force)
    sum_x += f[0];
  EXPECT_NEAR(sum_x, 0.0, 1e-12 * k * 1e-7);
}

// The segment's cell's other two nodes are interior nodes of the mesh, not in the gathered
// surface: a slave whose id follows theirs (here the next id after both) is still a slave of
// the segment (it is no corner of the segment's cell), and takes the same force as the node of
// the first test.
TEST(Contact, CellNodesOffTheSurfaceExcludeNoOtherNode)
{
  std::vector<contact::Node> nodes{node(1, 0, 0.0, 0.0, 2.0), node(2, 0, 1e-5, 0.0, 2.0),
                                   node(7, 1, 0.25e-5, -1e-7, 1.0)};
  // The others are interior: not among the nodes; 7 is the next id after both.
  const contact::Segment s = top_edge(0, {{2, 1}}, {{5, 6}});
  const contact::Parameters p{0.5, 0.0, 1e-9};
  const std::vector<double> in_contact(nodes.size(), 0.0);
  const auto                r = contact::node_to_segment(nodes, {s}, p, 1e-9, in_contact);
  ASSERT_EQ(r.n_contacts, 1u);
  const double k = 0.5 * (2.0 / 3.0) / 1e-18;
  EXPECT_NEAR(r.force[2][1], k * 1e-7, 1e-9 * k * 1e-7);
}

// The search grid spans the segments: one segment flung 10 m away would need 1e11 buckets of
// twice the mean segment length, so the buckets grow until the grid fits. The contacts must
// not change: the node 0.1 um into the segment at the origin gets the force it gets alone, and
// a node 0.1 um into the far segment gets the same.
TEST(Contact, FarFlungSegmentChangesNoContact)
{
  std::vector<contact::Node> nodes{node(1, 0, 0.0, 0.0, 2.0),   node(2, 0, 1e-5, 0.0, 2.0),
                                   node(7, 1, 0.25e-5, -1e-7, 1.0), node(8, 0, 10.0, 10.0, 2.0),
                                   node(9, 0, 10.0 + 1e-5, 10.0, 2.0), node(10, 1, 10.0 + 0.25e-5, 10.0 - 1e-7, 1.0)};
  const contact::Segment near = top_edge(0, {{2, 1}}, {{5, 6}}), far = top_edge(1, {{9, 8}}, {{11, 12}});
  const contact::Parameters p{0.5, 0.0, 1e-9};
  const std::vector<double> in_contact(nodes.size(), 0.0);
  const auto                r = contact::node_to_segment(nodes, {near, far}, p, 1e-9, in_contact);
  ASSERT_EQ(r.n_contacts, 2u);
  const double k = 0.5 * (2.0 / 3.0) / 1e-18;
  EXPECT_NEAR(r.force[2][1], k * 1e-7, 1e-9 * k * 1e-7);
  EXPECT_NEAR(r.force[5][1], k * 1e-7, 1e-6 * k * 1e-7); // 1e-7 of 10 m: round-off 1e-9 relative
  EXPECT_NEAR(r.force[0][1] + r.force[1][1], -k * 1e-7, 1e-9 * k * 1e-7);
}

// Two identical steel bars, 10 mm long, roller sides (one-dimensional strain), one at
// v0 = 10 m/s onto the other at rest, in penalty contact: the contact stress is
// rho c_d v0 / 2 (c_d = 5856.4 m/s: 229.9 MPa), the contact lasts 2 L / c_d (3.415 us), and the
// bars exchange their velocities; momentum exact, the energy balance closed (contact energy
// booked).
TEST(Contact, TwoElasticBarsCollide)
{
  const double L = 0.01, H = 0.001, h = 0.125e-3, v0 = 10.0;
  const double rho = 7850.0, E = 200e9, nu = 0.3;
  const double K = E / (3.0 * (1.0 - 2.0 * nu)), G = E / (2.0 * (1.0 + nu));
  const double c_d = std::sqrt((K + 4.0 * G / 3.0) / rho);
  std::vector<BodyMesh> bodies(2);
  for (unsigned int b = 0; b < 2; ++b)
    {
      bodies[b].lower        = {{b * L, 0.0}};
      bodies[b].upper        = {{(b + 1) * L, H}};
      bodies[b].element_size = h;
      bodies[b].lower_faces  = {{FaceType::free, FaceType::roller}};
      bodies[b].upper_faces  = {{FaceType::free, FaceType::roller}};
    }
  const solid::Material steel = testing_support::elastic_steel(rho, E, nu);
  SolidParameters p;
  p.contact.enabled          = true;
  p.contact.stiffness_factor = 0.5;
  ExplicitSolid solid(MPI_COMM_WORLD, bodies, {steel, steel}, p);
  solid.set_initial_velocity([&](const dealii::Point<2> &, const unsigned int body) {
    return ExplicitSolid::Vector2({body == 0 ? v0 : 0.0, 0.0});
  });
  // A gauge in the middle of the struck bar: the node there (a node of the mesh, exactly).
  const unsigned int gauge = solid.add_probe(dealii::Point<2>(1.5 * L + 0.3 * h, 0.5 * H + 0.2 * h));
  EXPECT_NEAR(solid.probe_position(gauge)[0], 1.5 * L, 1e-12);
  EXPECT_NEAR(solid.probe_position(gauge)[1], 0.5 * H, 1e-12);
  const double sigma = rho * c_d * v0 / 2.0, t_contact = 2.0 * L / c_d;
  double       first = -1.0, last = -1.0, plateau = 0.0;
  unsigned int n_plateau = 0;
  while (solid.time() < 2.0 * t_contact)
    {
      solid.step(solid.stable_time_step().dt);
      const double stress = solid.contact_force_on(1)[0] / H; // on the struck bar, +x
      if (stress > 0.01 * sigma)
        {
          if (first < 0.0)
            first = solid.time();
          last = solid.time();
        }
      if (first >= 0.0 && solid.time() > first + 0.25 * t_contact && solid.time() < first + 0.75 * t_contact)
        {
          plateau += stress;
          ++n_plateau;
        }
    }
  ASSERT_GT(n_plateau, 10u);
  EXPECT_NEAR(plateau / n_plateau, sigma, 0.01 * sigma);
  EXPECT_NEAR(last - first, t_contact, 0.01 * t_contact);
  // The gauge moves with the struck bar (v0, the bar's ringing aside). It moved at v0 / 2 from
  // the compression front's arrival (L / (2 c_d) after contact) until the release from the
  // free end came back (1.5 L / c_d), at v0 since: u = v0 (t - L / c_d).
  EXPECT_NEAR(solid.probe(gauge)[2], v0, 0.05 * v0);
  EXPECT_NEAR(solid.probe(gauge)[0], v0 * (solid.time() - first - L / c_d), 0.01 * v0 * solid.time());
  // The velocities exchanged: each body's mean velocity.
  const auto cells = solid.cell_samples();
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    {
      double m[2] = {0, 0}, p_x[2] = {0, 0};
      for (const auto &c : cells)
        {
          m[c.body] += c.mass;
          p_x[c.body] += c.mass * c.velocity[0];
        }
      EXPECT_NEAR(p_x[0] / m[0], 0.0, 0.01 * v0);
      EXPECT_NEAR(p_x[1] / m[1], v0, 0.01 * v0);
    }
  const auto &e = solid.energy();
  EXPECT_LT(std::abs(e.balance()), 1e-3 * e.initial_total)
    << "kinetic " << e.kinetic << " internal " << e.internal << " contact " << e.contact
    << " hourglass " << e.hourglass << " viscous " << e.viscous << " initial " << e.initial_total
    << "; stress " << plateau / n_plateau / sigma << ", time " << (last - first) / t_contact;
  const auto &mom = solid.momentum();
  EXPECT_NEAR(mom.momentum[0], mom.initial[0], 1e-12 * mom.scale);
}
