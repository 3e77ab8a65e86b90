#pragma once
/**
 * @file coupling/particle_contact.h
 * Contact between SPH particles and the surfaces of the large-deformation FE solid (issue 20:
 * the particles that conversion makes meet the elements that remain), as a pure function of
 * the gathered surface and the particles, on fem/contact.h's node-to-segment penalty law.
 *
 * - Each particle is a slave node of radius r = sqrt(A) / 2 (A its area in the plane of the
 *   particles: m / rho, or m / (rho r) in r-z), so it touches a segment when its centre is r
 *   from it, as a converted element's particles touch the face they were cut from. With the
 *   materials' reference densities given, rho is no less than its material's: failed
 *   material that the particles spread thin (debris, density down to 1e-3 of the solid's) is
 *   fragments of solid, and a radius that followed it would grow without bound, touch faces
 *   tens of spacings away, and push the particle out by a penetration no approach made (the
 *   adaptive paper case at 2.5 um went unstable so: a failed particle at 2.6 kg/m^3, radius
 *   137 um, driven to 4.7 km/s). The mesh
 *   nodes only carry the segments (their contact among themselves is the solid's own).
 * - The force f_n = k max(0, -g - a), k = f_s m* / dt0^2 (m* the reduced mass of the particle
 *   and the segment point, dt0 the solid's initial step), on the particle +f_n n, on the
 *   segment's ends -(1 - xi) f_n n and -xi f_n n: the forces sum to zero, momentum is exact.
 *   Penetration that no approach explains is allowed (the allowance a of fem/contact.h, kept
 *   per particle id between evaluations), so the contact never releases energy it was not
 *   given; Coulomb friction optional.
 * - Ties (optional): a particle made by conversion next to elements that remain is tied to the
 *   face it was cut from, at the point it touches (segment, xi, its radius off the face): a
 *   spring k (x_bond - x_p) in every direction, k as above, so the face carries tension and
 *   shear as the element did, with the reaction split over the segment's ends as above. A tie
 *   breaks for good when the particle has failed (Johnson-Cook damage 1), its segment is no
 *   longer on the surface, or the particle is more than its radius from the bond point; a tied
 *   particle is no slave of the penalty contact while the tie holds.
 * - The caller evaluates the forces at the drifted positions of t_{n+1} and applies them on
 *   both sides in the second half kick of the step and the first of the next, as each
 *   integrator's own forces (sph::ParticleSystem::set_external_forces,
 *   fem::ExplicitSolid::set_external_forces), and books their work, which the two integrators
 *   return exactly (the kinetic energy the forces gave): momentum is exact, and the energy
 *   account closes with the contact's work. (Applied from t_n over the whole step instead,
 *   the spring would gain k dx^2 / 2 a step: the paper case gained 9 % of its energy so.)
 */
#include <fem/contact.h>
#include <sph/particles.h>

#include <deal.II/base/tensor.h>

#include <map>
#include <utility>
#include <vector>

namespace sphfem::coupling
{
  /// Where a particle is tied to the solid: its segment and the place on it (xi from ends[0]).
  struct Tie
  {
    unsigned long cell = 0, edge = 0;
    double        xi   = 0.0;
  };

  struct ParticleContact
  {
    std::vector<sph::Vector<2>>                                      particle_force; ///< per real particle
    std::vector<std::pair<unsigned long, dealii::Tensor<1, 2>>>     node_force;     ///< (vertex id, force), nonzero only
    std::map<unsigned int, double> allowance;    ///< particle id -> allowance (in contact)
    unsigned int                   n_contacts = 0, n_tied = 0, n_ties_broken = 0;
    double                         max_penetration = 0.0;
  };

  /**
   * The contact forces between the real particles and the solid's surface (`nodes` sorted by
   * id, `segments` by cell and edge: fem::ExplicitSolid::contact_surface()) at the present
   * configuration; `allowance` as the last evaluation returned it; `dt` the coming step. The
   * particle at index i gets particle_force[i]. `reference_density` per material (the
   * particles' material indices): the floor of the density in a particle's radius (empty:
   * none).
   */
  ParticleContact particle_contact(const std::vector<fem::contact::Node> &   nodes,
                                   const std::vector<fem::contact::Segment> &segments,
                                   const sph::ParticleData<2> &particles, bool axisymmetric,
                                   const fem::contact::Parameters &parameters, double dt,
                                   const std::map<unsigned int, double> &allowance,
                                   std::map<unsigned int, Tie> *ties = nullptr,
                                   const std::vector<double> &reference_density = {});

  /**
   * Ties the particles of ids `fresh` (just made by conversion) each to a surface segment of
   * its own body whose face it touches: the projection inside the segment and the centre
   * within half its radius of its radius from the face, the nearest such. `body_of_segment`
   * maps a segment's body (the solid's block) to the particles' body numbers (empty: the
   * same). Adds the ties to `ties`; returns how many it made.
   */
  unsigned int tie_particles(const std::vector<fem::contact::Node> &   nodes,
                             const std::vector<fem::contact::Segment> &segments,
                             const sph::ParticleData<2> &particles, bool axisymmetric,
                             const std::vector<unsigned int> &fresh, std::map<unsigned int, Tie> &ties,
                             const std::vector<unsigned int> &body_of_segment = {});
} // namespace sphfem::coupling
