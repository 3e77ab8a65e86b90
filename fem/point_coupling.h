#pragma once
/**
 * @file fem/point_coupling.h
 * What a coupling adapter (coupling/interface_layer.h) needs of a finite-element solution, and
 * nothing of how it is computed: the interpolation at a reference point X, the displacement,
 * velocity, strain and material there, and point forces that act with the next step. The
 * explicit elastodynamics engine (fem/elastodynamics.h) implements it; an FE solver that is to
 * join the hybrid implements it too.
 */
#include <materials/elastic.h>

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <vector>

namespace sphfem::fem
{
  struct Material
  {
    double                   density = 1.0;
    materials::LinearElastic elastic;
  };

  /**
   * Point interpolation for couplings and gauges: the DoFs whose shape functions are nonzero at
   * a reference point X (one cell that contains it), their components, values N_a(X) and
   * gradients. Gathers (displacement, velocity, strain at X) and the scatter of a point force
   * (F_a = N_a(X) f) use the same entries, so the scatter is the exact transpose of the gather.
   * On MPI the interpolation is the same on every rank, whichever rank owns the cell: the
   * solver keeps the values of every coupled DoF on every rank (see interpolation_at()).
   */
  struct PointInterpolation
  {
    dealii::Point<2>                  x;
    unsigned int                      body = 0;
    std::vector<unsigned int>         dofs; ///< the solver's indices of its coupled DoFs
    std::vector<unsigned char>        components;
    std::vector<double>               values;
    std::vector<dealii::Tensor<1, 2>> gradients;
  };

  class PointCoupling
  {
  public:
    using Vector2 = dealii::Tensor<1, 2>;
    virtual ~PointCoupling() = default;

    /// The interpolation at X, the same on every rank, whose DoFs join the coupled ones (their
    /// values then follow every step on every rank). Collective on MPI: every rank asks for
    /// the same points in the same order. Throws std::runtime_error (on every rank) if no cell
    /// holds X.
    virtual PointInterpolation interpolation_at(const dealii::Point<2> &x) = 0;
    /// u(X) at the present time t_{n+1} (after the last step).
    virtual Vector2 displacement_at(const PointInterpolation &point) const = 0;
    /// v(X) predicted to t_{n+1}: v^{n+1/2} + (dt_n / 2) a^n with a^n from the last kick (what
    /// the SPH integrator predicts for its own particles).
    virtual Vector2 predicted_velocity_at(const PointInterpolation &point) const = 0;
    /// Strain (xx, yy, gamma_xy, zz) at X from u^{n+1}.
    virtual materials::PlaneComponents strain_at(const PointInterpolation &point) const = 0;
    virtual const Material &material_of(const PointInterpolation &point) const = 0;
    /// Adds f to the coupling force F_a += N_a(X) f, applied with the next step.
    virtual void add_point_force(const PointInterpolation &point, const Vector2 &f) = 0;
    /// Zeroes the coupling force.
    virtual void clear_point_forces() = 0;
  };
} // namespace sphfem::fem
