#pragma once
/**
 * @file app/scene_parameters.h
 * A scene as the program reads it: what the scene describes (scene/scene.h: dimension, mode,
 * geometry, domain, materials, bodies) and the entries of every module, each declared and
 * checked beside the code that uses it:
 *
 *   Time, Output       run/parameters.h        (the run loop)
 *   SPH                sph/parameters.h        (the particle scheme)
 *   FEM                fem/parameters.h        (the finite elements)
 *   Hybrid             coupling/parameters.h   (the SPH zone and the interface layer)
 *   Analysis           analysis/parameters.h   (the reference solution)
 *
 * A new module adds its Entries here (a member and one line in modules()).
 */
#include <analysis/parameters.h>
#include <coupling/parameters.h>
#include <fem/parameters.h>
#include <run/parameters.h>
#include <scene/scene.h>
#include <sph/parameters.h>

#include <iosfwd>
#include <string>
#include <vector>

namespace sphfem::app
{
  struct SceneParameters : scene::Scene
  {
    run::Parameters            run;
    sph::Parameters            sph;
    fem::Parameters            fem;
    coupling::HybridParameters hybrid;
    analysis::Parameters       analysis;

    /// Reads and checks a scene; throws base::InputError with FILE:LINE: ENTRY: reason.
    /// `max_points`: the most lattice points the bodies may span (scene::Scene::max_points; 0:
    /// what the memory available holds).
    static SceneParameters read(const std::string &file, const std::vector<std::string> &overrides,
                                double max_points = 0.0);
    /// Writes a complete default scene, every entry documented.
    static void print_defaults(std::ostream &out);

  private:
    /// Every module's entries, in the order of the scene file.
    std::vector<scene::Entries *> modules();
  };
} // namespace sphfem::app
