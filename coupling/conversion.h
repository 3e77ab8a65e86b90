#pragma once
/**
 * @file coupling/conversion.h
 * Element-to-particle conversion (issue 20): an element that left the large-deformation solid
 * (fem::ConvertedElement, fem/solid.h) becomes n x n SPH particles that carry what it had.
 *
 * Placement: the particles sit at the centres of the n x n sub-squares of the reference square,
 * xi_i = -1 + (2 i + 1) / n, mapped by the element's bilinear map, x_p = sum_k N_k(xi_p) x_k.
 *
 * Mass: a particle belongs to the element's material point nearest to it in the reference square
 * (the centre for the one-point element; the quadrant's Gauss point for the full one, ties to the
 * lower point index), and a point's mass m_q is shared among its particles in proportion to
 * their sub-square's area, |det J(xi_p)| (times the radius r_p in r-z, where masses are per
 * radian and the particles' m = rho r A). So sum_p m_p = sum_q m_q (round-off), the particles'
 * density is the point's (each particle's volume m_p / rho_q is its share of the point's volume),
 * and its specific internal energy, deviator, plastic strain, temperature, damage and failure
 * are the point's: sum_p m_p e_p = sum_q m_q e_q, the element's internal energy, to round-off.
 *
 * Momentum: the corners gave up the mass node_mass_k with their velocities v_k, the momentum
 * P = sum_k node_mass_k v_k. The particles take the element's velocity field at their places,
 * v_p = sum_k N_k(xi_p) v_k (a rigid motion or any linear field is carried exactly), plus one
 * uniform correction dv = (P - sum_p m_p sum_k N_k(xi_p) v_k) / sum_p m_p, so that
 * sum_p m_p v_p = P to round-off. dv vanishes for a parallelogram in the plane (the sums of the
 * N_k over the symmetric sub-square centres are n^2 / 4 each); it is the distortion's and, in
 * r-z, the radius weighting's correction.
 *
 * Energy: the internal energy goes over to round-off. The kinetic energy does not: the lumped
 * corners' sum_k node_mass_k |v_k|^2 / 2 and the particles' sum_p m_p |v_p|^2 / 2 are two
 * discretisations of the same motion (for a rigid rotation the lumped corners hold the mass at
 * the element's corners, the particles nearer its centre). The difference, the cost of the
 * change of discretisation, is returned (`kinetic_cost`, >= 0 for an element in the plane: the
 * particle velocities are averages of the corners') for the energy account.
 */
#include <fem/solid.h>
#include <sph/particles.h>

#include <deal.II/base/tensor.h>

namespace sphfem::coupling
{
  /// What one conversion moved: the element's figures and its particles'.
  struct ConversionBalance
  {
    double               element_mass = 0.0, particle_mass = 0.0;
    dealii::Tensor<1, 2> element_momentum, particle_momentum;
    double               element_kinetic = 0.0, particle_kinetic = 0.0;
    double               element_internal = 0.0, particle_internal = 0.0;
    unsigned int         n_particles = 0;
    /// The kinetic energy the change of discretisation costs: element - particles (J, or
    /// J/rad in r-z).
    double kinetic_cost() const
    {
      return element_kinetic - particle_kinetic;
    }
    ConversionBalance &operator+=(const ConversionBalance &b);
  };

  /**
   * Appends the n x n particles of `element` to `particles` (real particles; call while there
   * are no ghosts), with the SPH package's `material` and the scene's `body`, ids `first_id`,
   * `first_id` + 1, ... (row by row in eta, then xi). `axisymmetric`: x[0] is the radius and
   * masses are per radian. Returns what it moved. Throws std::invalid_argument for n = 0 or an
   * element without its points.
   */
  ConversionBalance convert_element(const fem::ConvertedElement &element, unsigned int n,
                                    bool axisymmetric, unsigned int material, unsigned int body,
                                    unsigned int first_id, sph::ParticleData<2> &particles);
} // namespace sphfem::coupling
