#include <base/patterns.h>
#include <run/parameters.h>

namespace sphfem::run
{
  using namespace base::patterns;

  void TimeParameters::declare(base::ParameterRegistry &r)
  {
    r.add("End time", end_time, "Simulated end time (s), > 0.", any_double);
    r.add("Max steps", max_steps, "Stop with an error after this many steps (-).",
          Integer(1));
    r.add("Minimum step ratio", minimum_step_ratio,
          "Stop with a diagnosis, the failed state kept as for a NaN, when the stable step "
          "falls below this fraction of the run's first stable step (-), in [0, 1); 0: never. "
          "A step that collapses by orders of magnitude is a run gone unstable (as LS-DYNA's "
          "DTMIN), and it would crawl on for hours before a value overflows.",
          Double(0.0, 1.0));
  }

  void OutputParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Snapshot interval", snapshot_interval,
          "Simulated time between particle snapshots (s), >= 0; 0 writes the first and the "
          "last state only.",
          non_negative);
    r.add("Write snapshots", write_snapshots, "Write ParaView snapshots (.pvd + .vtu).", Bool());
    r.add("Progress interval", progress_interval,
          "Wall-clock seconds between progress lines on the terminal (s), >= 0.", non_negative);
    r.add("Picture times", picture_times,
          "Simulated times of PNG pictures of the particles and the deformed mesh (s), "
          "comma-separated; a snapshot (and for the finite elements mesh_NNNNN.vtu) is written "
          "at each and tools/render.py draws them into pictures/ (one PNG per time and the "
          "sequence in one); in 3D they are sections through the impact axis (the plane y = 0, "
          "mirrored about x = 0 where that is a symmetry plane). Empty: no pictures.",
          List(Double(0.0), 0, 100, ","));
    r.add("Picture field", picture_field,
          "The field that colours the pictures: density, pressure, speed, von_mises, "
          "plastic_strain, temperature, damage or body.",
          Selection("density|pressure|speed|von_mises|plastic_strain|temperature|damage|body"));
    r.add("Checkpoint interval", checkpoint_interval,
          "Simulated time between HDF5 checkpoints checkpoint_NNNNN.h5 (s), >= 0; a run "
          "continues from one with 'sphfem SCENE --restart FILE'. 0: only the final state "
          "(checkpoint_final.h5) and the one SIGINT / SIGTERM write.",
          non_negative);
    r.add("History every", history_every,
          "Steps between the rows of history.csv (SPH: time, energies, energy error, each "
          "body's mean velocity; hybrid: time, SPH and FE energies, traction work, energy "
          "error) (-), >= 1.",
          Integer(1));
  }

  void Parameters::declare(base::ParameterRegistry &r, const scene::Scene &)
  {
    r.enter_subsection("Time");
    time.declare(r);
    r.leave_subsection();
    r.enter_subsection("Output");
    output.declare(r);
    r.leave_subsection();
  }

  void Parameters::check_settings(const scene::Scene &scene, const base::SceneFile &file) const
  {
    file.require_positive("Time/End time", time.end_time);
    for (const double t : output.picture_times)
      if (t > time.end_time)
        file.fail("Output/Picture times", "a picture time is after 'Time/End time'");
    if (!output.picture_times.empty() && scene.dimension == 1)
      file.fail("Output/Picture times", "pictures are drawn for 2D and 3D scenes");
  }
} // namespace sphfem::run
