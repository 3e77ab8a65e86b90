#include <base/scene.h>
#include <fem/scene_engine.h>

#include <deal.II/base/mpi.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace sphfem::fem
{
  namespace
  {
    BodyMesh body_mesh(const scene::Scene &scene, const Parameters &parameters, const unsigned int k)
    {
      const auto &b       = scene.bodies[k];
      const auto &meshing = parameters.bodies[k];
      BodyMesh    mesh;
      if (b.shape == "mesh")
        {
          mesh.kind = BodyMesh::Kind::gmsh;
          mesh.file = meshing.mesh_file[0] == '/' ? meshing.mesh_file :
                                                      scene.scene_directory() + "/" + meshing.mesh_file;
          for (const auto &[tag, condition] : mesh_boundary_conditions(meshing))
            mesh.gmsh_faces[tag] = face_type_from_string(condition);
          return mesh;
        }
      mesh.element_size = b.spacing;
      for (unsigned int d = 0; d < 2; ++d)
        {
          mesh.lower[d]         = b.lower_corner[d];
          mesh.upper[d]         = b.upper_corner[d];
          mesh.grading[d]       = meshing.grading[d];
          mesh.fine_at_upper[d] = meshing.fine_end[d] == "upper";
          mesh.fine_length[d]   = meshing.fine_length[d];
          mesh.lower_faces[d]   = face_type_from_string(b.lower_faces[d]);
          mesh.upper_faces[d]   = face_type_from_string(b.upper_faces[d]);
        }
      return mesh;
    }
  } // namespace

  std::vector<Block> body_blocks(const scene::Scene &scene, const Parameters &parameters)
  {
    std::vector<Block> blocks;
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      blocks.push_back({body_mesh(scene, parameters, b), b});
    return blocks;
  }

  std::unique_ptr<ExplicitElastodynamics>
  make_engine(const scene::Scene &scene, const Parameters &parameters, const std::vector<Block> &blocks,
              std::function<double(const dealii::Point<2> &, unsigned int)> stiffness_weight)
  {
    std::vector<BodyMesh> meshes;
    std::vector<Material> block_materials;
    for (const auto &block : blocks)
      {
        const auto &body = scene.bodies[block.body];
        meshes.push_back(block.mesh);
        block_materials.push_back({body.density, materials::elastic_constants(scene.material_of(body))});
      }
    SolverParameters solver;
    solver.geometry         = scene.axisymmetric() ? Geometry::axisymmetric : Geometry::plane_strain;
    solver.degree           = parameters.fem.degree;
    solver.cfl              = parameters.fem.cfl;
    solver.mass_damping     = parameters.fem.mass_damping;
    solver.stiffness_weight = std::move(stiffness_weight);
    std::unique_ptr<ExplicitElastodynamics> engine;
    try
      {
        engine = std::make_unique<ExplicitElastodynamics>(MPI_COMM_WORLD, meshes, block_materials, solver);
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(scene.scene_file + ": Bodies: " + e.what());
      }
    // Initial velocity ('Velocity function' or the constant 'Velocity') and tractions.
    for (unsigned int k = 0; k < blocks.size(); ++k)
      engine->set_traction(k, scene::parse_vector_function(scene.bodies[blocks[k].body].traction, true));
    engine->set_initial_velocity(initial_velocity(scene, blocks));
    return engine;
  }

  std::function<dealii::Tensor<1, 2>(const dealii::Point<2> &, unsigned int)>
  initial_velocity(const scene::Scene &scene, const std::vector<Block> &blocks)
  {
    std::vector<std::shared_ptr<dealii::FunctionParser<2>>> velocity(scene.bodies.size());
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      if (!scene.bodies[b].velocity_function.empty())
        velocity[b] = scene::parse_vector_function(scene.bodies[b].velocity_function, false);
    return [&scene, blocks, velocity](const dealii::Point<2> &x, const unsigned int k) {
      const unsigned int   b = blocks[k].body;
      dealii::Tensor<1, 2> v;
      for (unsigned int d = 0; d < 2; ++d)
        v[d] = velocity[b] ? velocity[b]->value(x, d) : scene.bodies[b].velocity[d];
      return v;
    };
  }

  std::string scheme_name(const Parameters &parameters)
  {
    return "Q" + std::to_string(parameters.fem.degree) + "/lumped-mass/central-difference";
  }

  std::string check_engine(const ExplicitElastodynamics &engine, const scene::Scene &scene,
                           const std::vector<Block> &blocks, const std::string &prefix)
  {
    const auto problem = engine.check_state();
    if (!problem.quantity.empty())
      {
        std::ostringstream s;
        s << prefix << problem.what << " (body '" << scene.bodies[blocks[problem.body].body].name
          << "') at x = (" << problem.x[0] << ", " << problem.x[1] << ") " << problem.quantity;
        return s.str();
      }
    const auto &e = engine.energy();
    if (!std::isfinite(e.kinetic + e.strain))
      return "the FE energy is not finite (NaN or Inf)";
    return "";
  }

  void inject_nan(ExplicitElastodynamics &solver)
  {
    auto state = solver.state();
    state.displacement = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.displacement, 0);
    state.velocity     = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.velocity, 0);
    state.previous_velocity =
      dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.previous_velocity, 0);
    state.point_force = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.point_force, 0);
    state.displacement[state.displacement.size() / 2] = std::nan("");
    solver.restore(state);
  }

  void register_engine(base::StateRegistry &registry, ExplicitElastodynamics &engine,
                       ExplicitElastodynamics::State &s)
  {
    registry.before_writing([&engine, &s]() { s = engine.state(); });
    registry.add("fem/n_ranks", s.n_ranks);
    registry.add("fem/n_steps", s.n_steps);
    registry.add("fem/canonical_order", s.canonical);
    registry.add("fem/displacement", s.displacement);
    registry.add("fem/velocity", s.velocity);
    registry.add("fem/previous_velocity", s.previous_velocity);
    registry.add("fem/point_force", s.point_force);
    registry.add("fem/accounts", s.accounts);
    registry.add("fem/snapshot_times", s.snapshot_times);
    registry.add("fem/snapshot_files", s.snapshot_files);
    registry.after_reading([&engine, &s]() { engine.restore(s); });
  }

  void add_to_checksum(base::Checksum &hash, const ExplicitElastodynamics::State &s)
  {
    hash.add(s.displacement);
    hash.add(s.velocity);
    hash.add(s.previous_velocity);
  }

  /// The FE cells as an ASCII VTU of quadrilaterals with the cell fields the pictures use.
  std::string mesh_text(const ExplicitElastodynamics &fem)
  {
    return mesh_text(fem.cell_pictures());
  }

  std::string mesh_text(std::vector<CellPicture> cells)
  {
    using Cell = CellPicture;
    // Every rank's cells on rank 0, 17 numbers a cell.
    constexpr unsigned int n = 17;
    if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      {
        std::vector<double> mine;
        for (const auto &c : cells)
          {
            for (const auto &x : c.corners)
              mine.insert(mine.end(), {x[0], x[1]});
            mine.insert(mine.end(), {c.stress[0], c.stress[1], c.stress[2], c.stress[3],
                                     c.velocity[0], c.velocity[1], c.density, double(c.body),
                                     c.plastic_strain});
          }
        const auto all = dealii::Utilities::MPI::gather(MPI_COMM_WORLD, mine, 0);
        if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
          return "";
        cells.clear();
        for (const auto &part : all)
          for (std::size_t k = 0; k + n <= part.size(); k += n)
            {
              Cell c;
              for (unsigned int v = 0; v < 4; ++v)
                c.corners[v] = dealii::Point<2>(part[k + 2 * v], part[k + 2 * v + 1]);
              c.stress   = {{part[k + 8], part[k + 9], part[k + 10], part[k + 11]}};
              c.velocity = dealii::Tensor<1, 2>({part[k + 12], part[k + 13]});
              c.density  = part[k + 14];
              c.body     = static_cast<unsigned int>(part[k + 15]);
              c.plastic_strain = part[k + 16];
              cells.push_back(c);
            }
      }
    std::ostringstream out;
    out << std::setprecision(10);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">\n"
        << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << 4 * cells.size()
        << "\" NumberOfCells=\"" << cells.size() << "\">\n<Points>\n"
        << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const auto &c : cells)
      for (const auto &x : c.corners)
        out << x[0] << " " << x[1] << " 0\n";
    out << "</DataArray>\n</Points>\n<Cells>\n"
        << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < 4 * cells.size(); ++k)
      out << k << (k % 4 == 3 ? "\n" : " ");
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < cells.size(); ++k)
      out << 4 * (k + 1) << "\n";
    out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < cells.size(); ++k)
      out << "9\n";
    out << "</DataArray>\n</Cells>\n<CellData>\n";
    auto field = [&](const std::string &name, const auto &value) {
      out << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
      for (const auto &c : cells)
        out << value(c) << "\n";
      out << "</DataArray>\n";
    };
    field("density", [](const Cell &c) { return c.density; });
    field("pressure", [](const Cell &c) { return -(c.stress[0] + c.stress[1] + c.stress[3]) / 3.0; });
    field("von_mises", [](const Cell &c) { return materials::LinearElastic::von_mises(c.stress); });
    field("speed", [](const Cell &c) { return c.velocity.norm(); });
    field("plastic_strain", [](const Cell &c) { return c.plastic_strain; });
    field("body", [](const Cell &c) { return double(c.body); });
    out << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    return out.str();
  }
} // namespace sphfem::fem
