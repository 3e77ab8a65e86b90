#include <fem/mesh.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace sphfem::fem
{
  using namespace dealii;

  FaceType face_type_from_string(const std::string &name)
  {
    static const std::map<std::string, FaceType> types = {
      {"free", FaceType::free},       {"fixed", FaceType::fixed},
      {"roller", FaceType::roller},   {"fixed-x", FaceType::fixed_x},
      {"fixed-y", FaceType::fixed_y}, {"wall", FaceType::wall},
      {"traction", FaceType::traction}};
    const auto it = types.find(name);
    if (it == types.end())
      throw std::invalid_argument("unknown face condition '" + name +
                                  "' (free|fixed|roller|fixed-x|fixed-y|wall|traction)");
    return it->second;
  }

  std::vector<double> graded_steps(const double length, const double h_min, const double ratio,
                                   const bool fine_at_upper, const double fine_length)
  {
    std::vector<double> steps;
    if (ratio <= 1.0 + 1e-12)
      {
        const unsigned int n = std::max(1u, static_cast<unsigned int>(std::lround(length / h_min)));
        steps.assign(n, length / n);
        return steps;
      }
    // The uniform region at the fine end, then the graded rest from h_min * ratio on.
    const long n_fine = fine_length > 0.0 ?
                          std::min(std::lround(fine_length / h_min), static_cast<long>(length / h_min)) :
                          0;
    if (n_fine > 0)
      {
        const double rest = length - n_fine * h_min;
        std::vector<double> graded;
        if (rest > 1e-9 * length)
          graded = graded_steps(rest, h_min * ratio, ratio, false);
        if (!graded.empty() && graded.front() < 0.5 * h_min) // a sliver: the fine region takes it
          graded.clear();
        steps.assign(n_fine, h_min);
        if (graded.empty())
          steps.back() += rest;
        steps.insert(steps.end(), graded.begin(), graded.end());
        if (fine_at_upper)
          std::reverse(steps.begin(), steps.end());
        return steps;
      }
    double sum = 0.0, h = h_min;
    while (sum + h < length * (1.0 - 1e-9))
      {
        steps.push_back(h);
        sum += h;
        h *= ratio;
      }
    // The remainder joins the last element if it is small, else it becomes one.
    const double rest = length - sum;
    if (steps.empty() || rest > 0.5 * steps.back())
      steps.push_back(rest);
    else
      steps.back() += rest;
    double total = 0.0;
    for (const double s : steps)
      total += s;
    for (double &s : steps)
      s *= length / total;
    if (fine_at_upper)
      std::reverse(steps.begin(), steps.end());
    return steps;
  }

  namespace
  {
    /// The first cell centre of `of` that lies inside a cell of `in` (NaN if none), found
    /// through a bucket grid over `in`'s cells.
    Point<2> first_centre_inside(const Triangulation<2> &of, const Triangulation<2> &in)
    {
      const auto box_of = [](const auto &cell) {
        Point<2> lo = cell->vertex(0), hi = lo;
        for (const auto v : cell->vertex_indices())
          for (unsigned int d = 0; d < 2; ++d)
            {
              lo[d] = std::min(lo[d], cell->vertex(v)[d]);
              hi[d] = std::max(hi[d], cell->vertex(v)[d]);
            }
        return std::make_pair(lo, hi);
      };
      Point<2> lo = in.get_vertices()[0], hi = lo;
      for (const auto &v : in.get_vertices())
        for (unsigned int d = 0; d < 2; ++d)
          {
            lo[d] = std::min(lo[d], v[d]);
            hi[d] = std::max(hi[d], v[d]);
          }
      const unsigned int n = std::max(1u, static_cast<unsigned int>(std::sqrt(in.n_active_cells())));
      std::vector<std::vector<Triangulation<2>::active_cell_iterator>> buckets(n * n);
      const auto bucket = [&](const Point<2> &p, const unsigned int d) {
        const double f = (p[d] - lo[d]) / std::max(hi[d] - lo[d], 1e-300);
        return std::min(n - 1, static_cast<unsigned int>(std::max(0.0, f * n)));
      };
      for (const auto &cell : in.active_cell_iterators())
        {
          const auto [l, h] = box_of(cell);
          for (unsigned int i = bucket(l, 0); i <= bucket(h, 0); ++i)
            for (unsigned int j = bucket(l, 1); j <= bucket(h, 1); ++j)
              buckets[i * n + j].push_back(cell);
        }
      for (const auto &cell : of.active_cell_iterators())
        {
          const Point<2> c = cell->center();
          if (c[0] <= lo[0] || c[0] >= hi[0] || c[1] <= lo[1] || c[1] >= hi[1])
            continue;
          for (const auto &other : buckets[bucket(c, 0) * n + bucket(c, 1)])
            if (other->point_inside(c))
              return c;
        }
      return Point<2>(std::nan(""), std::nan(""));
    }
  } // namespace

  std::vector<FaceCondition>
  build_mesh(const std::vector<BodyMesh> &bodies, Triangulation<2> &triangulation, const bool weld)
  {
    std::vector<FaceCondition>                                 conditions;
    std::vector<std::unique_ptr<Triangulation<2>>>             blocks;
    std::vector<std::vector<std::pair<Point<2>, unsigned int>>> face_ids(bodies.size());
    double                                                     scale = 0.0;

    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const BodyMesh &body  = bodies[b];
        auto            block = std::make_unique<Triangulation<2>>();
        std::map<unsigned int, unsigned int> local_to_global;
        if (body.kind == BodyMesh::Kind::box)
          {
            std::vector<std::vector<double>> steps(2);
            for (unsigned int d = 0; d < 2; ++d)
              steps[d] = graded_steps(body.upper[d] - body.lower[d], body.element_size,
                                      body.grading[d], body.fine_at_upper[d], body.fine_length[d]);
            GridGenerator::subdivided_hyper_rectangle(*block, steps, Point<2>(body.lower[0], body.lower[1]),
                                                      Point<2>(body.upper[0], body.upper[1]),
                                                      /*colorize=*/true);
            // colorize: boundary id 2 d + s for the face of direction d, side s (0 lower, 1 upper)
            for (unsigned int face = 0; face < 4; ++face)
              {
                FaceCondition c;
                c.body      = b;
                c.direction = face / 2;
                c.side      = face % 2 == 0 ? -1 : +1;
                c.type      = face % 2 == 0 ? body.lower_faces[c.direction] :
                                              body.upper_faces[c.direction];
                c.position  = face % 2 == 0 ? body.lower[c.direction] : body.upper[c.direction];
                local_to_global[face] = conditions.size();
                conditions.push_back(c);
              }
          }
        else
          {
            std::ifstream in(body.file);
            if (!in)
              throw std::runtime_error("cannot open mesh file '" + body.file + "'");
            GridIn<2> grid_in;
            grid_in.attach_triangulation(*block);
            try
              {
                grid_in.read_msh(in);
              }
            catch (const std::exception &e)
              {
                throw std::runtime_error("cannot read Gmsh mesh '" + body.file +
                                         "': " + std::string(e.what()).substr(0, 200));
              }
            for (const auto &face : block->active_face_iterators())
              if (face->at_boundary() && !local_to_global.count(face->boundary_id()))
                {
                  FaceCondition c;
                  c.body              = b;
                  const auto it       = body.gmsh_faces.find(face->boundary_id());
                  c.type              = it == body.gmsh_faces.end() ? FaceType::free : it->second;
                  local_to_global[face->boundary_id()] = conditions.size();
                  conditions.push_back(c);
                }
            for (const auto &[tag, type] : body.gmsh_faces)
              if (!local_to_global.count(tag))
                throw std::runtime_error("mesh file '" + body.file + "' has no boundary tagged " +
                                         std::to_string(tag));
          }
        for (const auto &cell : block->active_cell_iterators())
          {
            cell->set_material_id(b);
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                face_ids[b].emplace_back(cell->face(f)->center(),
                                         local_to_global.at(cell->face(f)->boundary_id()));
          }
        // The bounding box's diagonal (GridTools::diameter is quadratic in the vertex count).
        Point<2> lo = block->get_vertices()[0], hi = lo;
        for (const auto &v : block->get_vertices())
          for (unsigned int d = 0; d < 2; ++d)
            {
              lo[d] = std::min(lo[d], v[d]);
              hi[d] = std::max(hi[d], v[d]);
            }
        scale = std::max(scale, lo.distance(hi));
        blocks.push_back(std::move(block));
      }

    // Blocks may not overlap. Boxes the scene reader has compared already (scene::shapes_overlap);
    // a Gmsh block is compared here: no cell centre of one block inside a cell of the other.
    for (unsigned int a = 0; a < blocks.size(); ++a)
      for (unsigned int b = 0; b < blocks.size(); ++b)
        if (a != b && (bodies[a].kind == BodyMesh::Kind::gmsh || bodies[b].kind == BodyMesh::Kind::gmsh))
          {
            const Point<2> inside = first_centre_inside(*blocks[b], *blocks[a]);
            if (std::isfinite(inside[0]))
              throw std::runtime_error("the meshes of FE bodies " + std::to_string(b) + " and " +
                                       std::to_string(a) + " (in the scene's order, from 0) overlap "
                                       "(a cell centre of the first at (" +
                                       std::to_string(inside[0]) + ", " + std::to_string(inside[1]) +
                                       ") lies in the second)");
          }

    if (blocks.size() == 1)
      triangulation.copy_triangulation(*blocks[0]);
    else if (!weld)
      {
        // Every block keeps its own vertices: bodies that touch stay apart (for contact).
        std::vector<Point<2>>    vertices;
        std::vector<CellData<2>> cells;
        for (const auto &block : blocks)
          {
            const unsigned int offset = vertices.size();
            vertices.insert(vertices.end(), block->get_vertices().begin(), block->get_vertices().end());
            for (const auto &cell : block->active_cell_iterators())
              {
                CellData<2> data;
                for (const auto v : cell->vertex_indices())
                  data.vertices[v] = offset + cell->vertex_index(v);
                data.material_id = cell->material_id();
                cells.push_back(data);
              }
          }
        triangulation.create_triangulation(vertices, cells, SubCellData());
      }
    else
      {
        std::vector<const Triangulation<2> *> pointers;
        for (const auto &b : blocks)
          pointers.push_back(b.get());
        GridGenerator::merge_triangulations(pointers, triangulation, 1e-10 * scale);
      }

    // Boundary ids do not survive the merge: give each boundary face the id its block had.
    for (const auto &cell : triangulation.active_cell_iterators())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          {
            const Point<2> c     = cell->face(f)->center();
            unsigned int   found = numbers::invalid_unsigned_int;
            for (const auto &[center, id] : face_ids[cell->material_id()])
              if (center.distance(c) < 1e-8 * scale)
                {
                  found = id;
                  break;
                }
            if (found == numbers::invalid_unsigned_int)
              // A face of two merged blocks that touch only partly; it is free.
              {
                FaceCondition free_face;
                free_face.body = cell->material_id();
                found          = conditions.size();
                conditions.push_back(free_face);
              }
            cell->face(f)->set_boundary_id(found);
          }
    return conditions;
  }

  bool constrains(const FaceCondition &c, const unsigned int component)
  {
    return c.type == FaceType::fixed ||
           (c.type == FaceType::roller && component == static_cast<unsigned>(c.direction)) ||
           (c.type == FaceType::fixed_x && component == 0) ||
           (c.type == FaceType::fixed_y && component == 1);
  }

  bool is_wall_component(const FaceCondition &c, const unsigned int component)
  {
    return c.type == FaceType::wall && component == static_cast<unsigned>(c.direction);
  }

  FaceConstraints face_constraints(
    const dealii::DoFHandler<2> &dof_handler, const dealii::Utilities::MPI::Partitioner &partitioner,
    const std::vector<FaceCondition> &conditions,
    const std::function<void(const dealii::DoFHandler<2>::active_cell_iterator &, unsigned int,
                             const FaceCondition &)> &traction_face)
  {
    FaceConstraints                              out;
    const auto &                                 fe      = dof_handler.get_fe();
    const unsigned int                           n_owned = partitioner.locally_owned_size();
    std::vector<dealii::types::global_dof_index> face_dofs(fe.n_dofs_per_face());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        for (const auto f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            {
              const FaceCondition &c = conditions.at(cell->face(f)->boundary_id());
              if (c.type == FaceType::free)
                continue;
              if ((c.type == FaceType::roller || c.type == FaceType::wall) && c.direction < 0)
                throw std::runtime_error("roller and wall conditions need a box face (not a Gmsh boundary)");
              if (c.type == FaceType::traction)
                {
                  if (traction_face)
                    traction_face(cell, f, c);
                  continue;
                }
              cell->face(f)->get_dof_indices(face_dofs);
              for (unsigned int i = 0; i < face_dofs.size(); ++i)
                {
                  const unsigned int l    = partitioner.global_to_local(face_dofs[i]);
                  const unsigned int comp = fe.face_system_to_component_index(i).first;
                  if (l >= n_owned)
                    continue;
                  if (constrains(c, comp))
                    out.fixed.insert(l);
                  if (is_wall_component(c, comp))
                    out.walls[l] = &c;
                }
            }
    return out;
  }
} // namespace sphfem::fem
