#include <app/scene_parameters.h>

#include <ostream>

namespace sphfem::app
{
  std::vector<scene::Entries *> SceneParameters::modules()
  {
    return {&run, &sph, &fem, &hybrid, &analysis};
  }

  SceneParameters SceneParameters::read(const std::string &file, const std::vector<std::string> &overrides,
                                        const double max_points)
  {
    SceneParameters scene;
    scene.max_points = max_points;
    scene.scene::Scene::read(file, overrides, scene.modules());
    return scene;
  }

  void SceneParameters::print_defaults(std::ostream &out)
  {
    SceneParameters scene;
    scene.scene::Scene::print_defaults(out, scene.modules());
  }
} // namespace sphfem::app
