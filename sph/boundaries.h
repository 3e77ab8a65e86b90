#pragma once
/**
 * @file sph/boundaries.h
 * Boundaries of the particle domain, per face of an axis-aligned box:
 *  - free:     nothing beyond the face (a free surface);
 *  - wall:     a free-slip reflecting wall, modelled by mirror (ghost) particles: position and the
 *              normal velocity component are reflected, all scalars copied. The Riemann contact
 *              with a mirror image has U* = 0, so the wall does no work;
 *  - periodic: both faces of the direction; handled by the neighbour search's minimum image;
 *  - axis:     the symmetry axis r = 0 of the r-z geometry (lower x face at x = 0): mirrored like a
 *              wall, so fields are extended across it with their symmetry (v_r, S_rz odd), but
 *              it is not a wall: the pair forces of its images are not part of the wall force;
 *  - symmetry: a symmetry plane of a half or quarter model: mirrored as a wall (free slip, the
 *              normal velocity and the shear stresses S_na odd across it), but, like the axis,
 *              not a wall: its images' forces are the other part's, not part of the wall force;
 *  - clamped:  a rigid no-slip face (a clamp, a built-in end): mirror images with the whole
 *              velocity reversed and the stress (pressure and deviator) copied unchanged, so the
 *              contact with a particle's own image has v* = 0 exactly, normal and tangential,
 *              and the face takes the particle's full traction (normal and shear) plus the
 *              impedance reaction. (A block of particles held at rest is no clamp: their
 *              stresses answer their neighbours' motion and the block yields like a soft body,
 *              the oscillating plate's period came out 22 % long with one.)
 */
#include <base/exact_sum.h>
#include <sph/neighbour_search.h>
#include <sph/particles.h>

#include <array>
#include <string>
#include <vector>

namespace sphfem::sph
{
  enum class BoundaryType
  {
    free,
    wall,
    periodic,
    axis,
    clamped,
    symmetry
  };

  /// Whether the face is modelled by mirror images (a wall, the axis, a symmetry plane).
  inline bool is_mirror(const BoundaryType type)
  {
    return type == BoundaryType::wall || type == BoundaryType::axis || type == BoundaryType::clamped ||
           type == BoundaryType::symmetry;
  }

  /// Whether the image `mask` (bit d: mirrored normal to d) flips the sign of the tensor
  /// component (a, b), a != b: exactly one of a, b is mirrored.
  inline bool mirror_flips(const unsigned int mask, const unsigned int a, const unsigned int b)
  {
    return (((mask >> a) ^ (mask >> b)) & 1u) != 0;
  }

  BoundaryType boundary_type_from_string(const std::string &name);

  template <int dim>
  struct Domain
  {
    Vector<dim>                              lower, upper;
    std::array<std::array<BoundaryType, 2>, dim> type{}; ///< [direction][0 = lower, 1 = upper]

    Periodicity<dim> periodicity() const;
    bool             has_walls() const;
  };

  /// A ghost particle: which real particle it images, and which directions it is mirrored in.
  struct GhostImage
  {
    unsigned int source;
    unsigned int mirror_mask; ///< bit d set: reflected across a wall normal to direction d
    bool         axis_only;   ///< across the r-z axis or symmetry planes alone (not a wall image)
    bool         clamped;     ///< across a clamped face: velocity reversed, stress unchanged
    unsigned int upper_mask = 0; ///< bit d set: the wall normal to d is the upper face
  };

  template <int dim>
  class WallGhosts
  {
  public:
    explicit WallGhosts(const Domain<dim> &domain)
      : domain(domain)
    {}

    /**
     * Appends mirror images of every particle of [0, n_sources) closer than `range` to a wall
     * (corner images included) and returns how many were made; n_sources = 0: the real ones
     * (on MPI the physics passes the real and the halo particles).
     */
    unsigned int create(ParticleData<dim> &particles, double range, unsigned int n_sources = 0);
    /// Appends the images of the last create() again, from the particles' present state (the
    /// same sources and walls: a Verlet list keeps its ghosts until it is rebuilt).
    unsigned int refresh(ParticleData<dim> &particles) const;

    /// The images made by the last create(), in order (ghost k is particle n_real + k).
    const std::vector<GhostImage> &images() const
    {
      return ghost_images;
    }

    /// Mirrors a vector or a gradient (row-vector) quantity as the image `mask` does.
    static Vector<dim> mirror(const Vector<dim> &v, unsigned int mask);
    /// Mirrors a rank-2 tensor: M A M with M the reflection.
    static Matrix<dim> mirror(const Matrix<dim> &a, unsigned int mask);
    /// The velocity gradient of an image: M A M for a slip image (v' = M v(M x)), -A M for a
    /// clamped one (v' = -v(M x)).
    static Matrix<dim> mirror_velocity_gradient(const Matrix<dim> &a, const GhostImage &image);

    /// Keeps real particles inside the walls: a particle that crossed one is reflected back.
    /// Returns the momentum this gave the particles (part of the walls' impulse), per
    /// direction as an exact sum.
    std::vector<base::ExactSum> enforce(ParticleData<dim> &particles) const;
    /// Wraps positions into the periodic box.
    void wrap(ParticleData<dim> &particles) const;

  private:
    Domain<dim>             domain;
    std::vector<GhostImage> ghost_images;
  };
} // namespace sphfem::sph
