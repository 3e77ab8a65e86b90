#pragma once
/**
 * @file sph/particles.h
 * Particle storage as a structure of arrays. Real particles occupy [0, n_real); ghost particles
 * (on MPI first the halo, copies of other ranks' particles; then mirror images across walls; then
 * interface particles) are appended behind them for the duration of one rate evaluation and
 * removed again by remove_ghosts(). Storage, neighbour search and physics are separate layers:
 * this file knows nothing of either.
 */
#include <materials/strength.h>

#include <deal.II/base/tensor.h>

#include <vector>

namespace sphfem::sph
{
  /// Reorders v so that new entry k is old entry order[k].
  template <typename T>
  void permute(std::vector<T> &v, const std::vector<unsigned int> &order)
  {
    std::vector<T> copy(order.size());
    for (unsigned int k = 0; k < order.size(); ++k)
      copy[k] = v[order[k]];
    v.swap(copy);
  }

  template <int dim>
  using Vector = dealii::Tensor<1, dim, double>;
  template <int dim>
  using Matrix = dealii::Tensor<2, dim, double>;

  template <int dim>
  struct ParticleData
  {
    // Primary state (integrated in time).
    std::vector<Vector<dim>> position;
    std::vector<Vector<dim>> velocity;
    std::vector<double>      density;         ///< kg/m^3
    std::vector<double>      internal_energy; ///< specific, J/kg
    std::vector<materials::Deviator> deviator;  ///< deviatoric stress S (Pa), zero for fluids
    std::vector<double>      plastic_strain;    ///< equivalent plastic strain
    std::vector<double>      temperature;       ///< K (strength models that soften with heat)
    std::vector<double>      damage;            ///< Johnson-Cook damage D in [0, 1]
    std::vector<unsigned char> failed;          ///< 1: failed (no deviatoric, no tensile stress)
    // Constants of each particle.
    std::vector<double>       mass;     ///< kg (per unit length/area in 1D/2D plane)
    std::vector<unsigned int> material; ///< index into the scene's material list
    std::vector<unsigned int> body;     ///< index into the scene's body list
    std::vector<unsigned int> id;       ///< stable identifier (ghosts carry their source's id)
    // Derived each evaluation.
    std::vector<double> smoothing_length; ///< h_i = eta (m_i / rho_i)^(1/dim)
    std::vector<double> pressure;
    std::vector<double> sound_speed;
    /// Volume in the plane of the particles: m / rho (plane), m / (rho max(r, h/4)) in r-z.
    std::vector<double> volume;

    unsigned int n_real = 0; ///< number of real (non-ghost) particles

    unsigned int size() const
    {
      return static_cast<unsigned int>(position.size());
    }

    /// Appends a real particle (only while there are no ghosts).
    void add(const Vector<dim> &x,
             const Vector<dim> &v,
             double             m,
             double             rho,
             double             e,
             unsigned int       material_id,
             unsigned int       body_id)
    {
      id.push_back(size());
      position.push_back(x);
      velocity.push_back(v);
      mass.push_back(m);
      density.push_back(rho);
      internal_energy.push_back(e);
      deviator.emplace_back();
      plastic_strain.push_back(0.0);
      temperature.push_back(0.0);
      damage.push_back(0.0);
      failed.push_back(0);
      material.push_back(material_id);
      body.push_back(body_id);
      smoothing_length.push_back(0.0);
      pressure.push_back(0.0);
      sound_speed.push_back(0.0);
      volume.push_back(m / rho);
      n_real = size();
    }

    /// Appends a copy of particle `source` (a ghost) and returns its index.
    unsigned int add_copy(const unsigned int source)
    {
      position.push_back(position[source]);
      velocity.push_back(velocity[source]);
      mass.push_back(mass[source]);
      density.push_back(density[source]);
      internal_energy.push_back(internal_energy[source]);
      deviator.push_back(deviator[source]);
      plastic_strain.push_back(plastic_strain[source]);
      temperature.push_back(temperature[source]);
      damage.push_back(damage[source]);
      failed.push_back(failed[source]);
      material.push_back(material[source]);
      body.push_back(body[source]);
      id.push_back(id[source]);
      smoothing_length.push_back(smoothing_length[source]);
      pressure.push_back(pressure[source]);
      sound_speed.push_back(sound_speed[source]);
      volume.push_back(volume[source]);
      return size() - 1;
    }

    /// Appends a particle whose state is prescribed from outside (an interface particle, after
    /// the ghosts): no mass, id -1 (the largest unsigned value). Returns its index.
    unsigned int add_prescribed(const Vector<dim> &x, const Vector<dim> &v, const double rho,
                                const double p, const double c, const double vol, const double h,
                                const materials::Deviator &s, const unsigned int material_id,
                                const unsigned int body_id)
    {
      position.push_back(x);
      velocity.push_back(v);
      mass.push_back(0.0);
      density.push_back(rho);
      internal_energy.push_back(0.0);
      deviator.push_back(s);
      plastic_strain.push_back(0.0);
      temperature.push_back(0.0);
      damage.push_back(0.0);
      failed.push_back(0);
      material.push_back(material_id);
      body.push_back(body_id);
      id.push_back(static_cast<unsigned int>(-1));
      smoothing_length.push_back(h);
      pressure.push_back(p);
      sound_speed.push_back(c);
      volume.push_back(vol);
      return size() - 1;
    }

    void remove_ghosts()
    {
      resize(n_real);
    }

    /// Reorders the real particles: new particle k is old particle order[k].
    void permute(const std::vector<unsigned int> &order)
    {
      sph::permute(position, order);
      sph::permute(velocity, order);
      sph::permute(density, order);
      sph::permute(internal_energy, order);
      sph::permute(deviator, order);
      sph::permute(plastic_strain, order);
      sph::permute(temperature, order);
      sph::permute(damage, order);
      sph::permute(failed, order);
      sph::permute(mass, order);
      sph::permute(material, order);
      sph::permute(body, order);
      sph::permute(id, order);
      sph::permute(smoothing_length, order);
      sph::permute(pressure, order);
      sph::permute(sound_speed, order);
      sph::permute(volume, order);
    }

  private:
    void resize(const unsigned int n)
    {
      position.resize(n);
      velocity.resize(n);
      density.resize(n);
      internal_energy.resize(n);
      deviator.resize(n);
      plastic_strain.resize(n);
      temperature.resize(n);
      damage.resize(n);
      failed.resize(n);
      mass.resize(n);
      material.resize(n);
      body.resize(n);
      id.resize(n);
      smoothing_length.resize(n);
      pressure.resize(n);
      sound_speed.resize(n);
      volume.resize(n);
    }
  };
} // namespace sphfem::sph
