#pragma once
/**
 * @file fem/contact.h
 * Node-to-segment penalty contact between the surfaces of the FE solid (DESIGN.md section 10),
 * as a pure function of the gathered surfaces, so that the solid (fem/solid.h) can compute it
 * redundantly and identically on every MPI rank and the tests can drive it directly.
 *
 * - Surfaces: the segments are the element edges that face no live element (the bodies' outer
 *   edges, and the edges that erosion exposes); the nodes are every node on a segment plus the
 *   free nodes (all of whose elements have eroded). Every node is a slave of every segment it
 *   is not a corner of the segment's own element: each body is slave and master of every other
 *   body and of itself (symmetric two-pass contact; self-contact of eroded surfaces included).
 * - Gap: a slave node s whose projection on a segment (a, b) falls inside it (xi in [0, 1], to a round-off tolerance of 1e-6) has
 *   the gap g = (x_s - x_a) . n, n the segment's outward normal (the element's nodes are
 *   counter-clockwise, so n = (t_y, -t_x) / |t|). It penetrates when -d < g < 0, d = half the
 *   element's thickness normal to the segment (deeper nodes belong to the other side of the
 *   body). Of several penetrated segments the nearest (smallest |g|) acts.
 * - Normal force: f_n = k (-g), k = f_s m* / dt0^2, m* = m_s m_m / (m_s + m_m) the reduced mass
 *   of the slave and the master point (m_m = (1 - xi) m_a + xi m_b), dt0 the solid's initial
 *   stable step: LS-DYNA's "soft constraint" stiffness, stable for f_s below about 1 and
 *   independent of the material (a pressure p penetrates about p / (f_s rho c^2) element
 *   lengths). The slave gets +f_n n, the master's nodes -(1 - xi) f_n n and -xi f_n n: the
 *   forces sum to zero (momentum is exact).
 * - Penetration that no step's approach explains (a node that meets a surface it is already
 *   deep behind: an eroded element opened the surface over it, or it came round a corner) is
 *   not pushed out at once, which would release k g^2 / 2 of energy that never went in: each
 *   node in contact carries an allowance a, the penetration the spring ignores,
 *   f_n = k max(0, -g - a). A node that enters contact gets a = max(0, -g - |v_n| dt) (v_n its
 *   normal approach velocity); while it stays in contact, a = min(a, -g) (the allowance
 *   shrinks as the node backs out; it never grows), so the contact never does work it was not
 *   given. A node out of contact loses its allowance.
 * - Coulomb friction (optional): f_t = min(mu f_n, m* |v_t| / dt) against the relative
 *   tangential velocity v_t, split over the nodes as the normal force.
 * - Particles as nodes (coupling/particle_contact.h): a node with a radius r touches a segment
 *   when its centre is r from it, g = (x_s - x_a) . n - r; nodes that are no slaves only carry
 *   the segments.
 * - Determinism: nodes are taken in the order of their id, segments in the order of (cell,
 *   edge); the search grid is built from the same data on every rank, so every rank computes
 *   the same forces to the last bit.
 */
#include <array>
#include <vector>

namespace sphfem::fem::contact
{
  struct Node
  {
    unsigned long         id   = 0; ///< canonical (the coarse mesh's vertex index)
    unsigned int          body = 0;
    std::array<double, 2> x{{0.0, 0.0}}, v{{0.0, 0.0}};
    double                mass = 0.0; ///< lumped (per radian in r-z)
    /// A particle as a node (coupling/particle_contact.h): it touches a surface at this
    /// distance from its centre (the gap is measured from there); 0 for a mesh node.
    double radius = 0.0;
    /// false: only a segment's end (its mass and reaction), never a slave (the particle
    /// contact's mesh nodes, whose contact among themselves is the solid's own)
    bool slave = true;
  };

  struct Segment
  {
    unsigned long                cell = 0, edge = 0;
    std::array<unsigned long, 2> ends{{0, 0}};  ///< node ids, counter-clockwise in the cell
    std::array<unsigned long, 2> others{{0, 0}}; ///< the cell's two other nodes
    unsigned int                 body      = 0;
    double                       thickness = 0.0; ///< min(cell area / edge length, sqrt(area)) (m)
  };

  struct Parameters
  {
    double stiffness_factor = 0.5; ///< f_s
    double friction         = 0.0; ///< mu
    double initial_dt       = 0.0; ///< dt0 (s)
  };

  struct Result
  {
    std::vector<std::array<double, 2>> force; ///< per node, in the order given
    /// per node: the allowance after this evaluation; negative for a node not in contact
    std::vector<double>                allowance;
    unsigned int                       n_contacts = 0;
    double                             max_penetration = 0.0; ///< (m)
  };

  /// The contact forces on `nodes` (sorted by id, unique) from `segments` (sorted by cell, edge;
  /// their ends must be among the nodes). `dt` is the present step (the approach of a node
  /// entering contact, friction's limit); `allowance` per node as the last evaluation returned
  /// it (negative: not in contact then; empty: no node was).
  Result node_to_segment(const std::vector<Node> &nodes, const std::vector<Segment> &segments,
                         const Parameters &parameters, double dt,
                         const std::vector<double> &allowance = {});
} // namespace sphfem::fem::contact
