#include <base/parallel.h>

#include <fem/dof_order.h>
#include <fem/solid.h>

#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/grid/tria.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace sphfem::fem
{
  using namespace dealii;

  namespace
  {
    using solid::gauss_eta;
    using solid::gauss_xi;

    /// Hourglass base vector of the counter-clockwise nodes.
    constexpr std::array<double, 4> hourglass_base{{1.0, -1.0, 1.0, -1.0}};

    /// Every rank's `mine`, concatenated in rank order, on every rank (plain MPI: deal.II's
    /// all_gather serialises and compresses, which costs more than the contact itself).
    std::vector<double> all_gather_doubles(const std::vector<double> &mine, MPI_Comm communicator)
    {
      int n_ranks = 1;
      MPI_Comm_size(communicator, &n_ranks);
      if (n_ranks == 1)
        return mine;
      const int        n = static_cast<int>(mine.size());
      std::vector<int> counts(n_ranks), offsets(n_ranks, 0);
      MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, communicator);
      for (int r = 1; r < n_ranks; ++r)
        offsets[r] = offsets[r - 1] + counts[r - 1];
      std::vector<double> all(offsets.back() + counts.back());
      MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE,
                     communicator);
      return all;
    }
  } // namespace

  ExplicitSolid::ExplicitSolid(MPI_Comm communicator, const std::vector<BodyMesh> &bodies,
                               const std::vector<solid::Material> &materials,
                               const SolidParameters &parameters)
    : communicator(communicator)
    , materials(materials)
    , parameters(parameters)
    , triangulation(communicator)
    , fe(FE_Q<2>(1), 2)
    , dof_handler(triangulation)
    , n_qp(parameters.integration == SolidParameters::Integration::full ? 4 : 1)
    , n_bodies(bodies.size())
  {
    AssertThrow(materials.size() == bodies.size(), ExcMessage("one material per body is needed"));
    setup(bodies);
  }

  ExplicitSolid::~ExplicitSolid()
  {
    dof_handler.clear();
  }

  void ExplicitSolid::setup(const std::vector<BodyMesh> &bodies)
  {
    Triangulation<2> coarse;
    conditions = build_mesh(bodies, coarse, !parameters.contact.enabled);
    for (const auto &c : conditions)
      if (c.type == FaceType::traction)
        throw std::runtime_error("the large-deformation solid has no traction faces yet "
                                 "(body " + std::to_string(c.body) + ")");
    if (axisymmetric())
      for (const auto &cell : coarse.active_cell_iterators())
        for (const auto v : cell->vertex_indices())
          if (cell->vertex(v)[0] < -1e-12 * cell->diameter())
            throw std::runtime_error("axisymmetric mesh has a vertex at r = " +
                                     std::to_string(cell->vertex(v)[0]) + " < 0");
    triangulation.copy_triangulation(coarse);
    dof_handler.distribute_dofs(fe);
    IndexSet relevant;
    DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
    partitioner = std::make_shared<Utilities::MPI::Partitioner>(dof_handler.locally_owned_dofs(),
                                                                 relevant, communicator);
    n_owned = partitioner->locally_owned_size();
    n_local = n_owned + partitioner->n_ghost_indices();
    position.reinit(partitioner);
    velocity.reinit(partitioner);
    reference.assign(n_local, Point<2>());
    dof_body.assign(n_local, 0);

    // Nodes (the vertices, to the last bit the same on every partition) and cells: this rank's
    // first, then its ghost cells. A ghost cell is computed here too (from the same data, to
    // the same bits as on its owner), so that every owned node sums the forces of all its
    // cells here, in the order of their global index: the result does not depend on the
    // partition (no floating-point sum across ranks enters the motion).
    const unsigned int                   ccw[4] = {0, 1, 3, 2};
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    double                               scale = 0.0;
    std::vector<Cell>                    ghost_cells;
    std::vector<DofKey>                  keys(n_owned);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          scale = std::max(scale, cell->diameter());
          cell->get_dof_indices(dofs);
          for (unsigned int v = 0; v < 4; ++v)
            for (unsigned int c = 0; c < 2; ++c)
              {
                const unsigned int l = partitioner->global_to_local(dofs[fe.component_to_system_index(c, v)]);
                reference[l]         = cell->vertex(v);
                position.local_element(l) = cell->vertex(v)[c];
                dof_body[l]          = cell->material_id();
                if (l < n_owned)
                  keys[l] = {{double(cell->vertex_index(v)), double(c), 0.0, 0.0}};
              }
          Cell e;
          for (unsigned int k = 0; k < 4; ++k)
            for (unsigned int c = 0; c < 2; ++c)
              e.dofs[2 * k + c] = partitioner->global_to_local(dofs[fe.component_to_system_index(c, ccw[k])]);
          e.body  = cell->material_id();
          e.index = cell->id().get_coarse_cell_id();
          for (unsigned int k = 0; k < 4; ++k) // its longest edge
            e.size = std::max(e.size, cell->vertex(ccw[k]).distance(cell->vertex(ccw[(k + 1) % 4])));
          for (unsigned int k = 0; k < 4; ++k)
            e.vertex[k] = cell->vertex_index(ccw[k]);
          (cell->is_locally_owned() ? cells : ghost_cells).push_back(e);
        }
    n_owned_cells = cells.size();
    cells.insert(cells.end(), ghost_cells.begin(), ghost_cells.end());
    {
      bool unique = false;
      state_index = canonical_places(keys, communicator, unique);
      AssertThrow(unique, ExcInternalError()); // every (vertex, component) has one DoF
    }

    // Each owned DoF's entries of the cell forces, in the order of the cells' global index.
    {
      std::vector<std::vector<std::pair<unsigned int, unsigned int>>> entries(n_owned);
      for (unsigned int c = 0; c < cells.size(); ++c)
        for (unsigned int i = 0; i < 8; ++i)
          if (cells[c].dofs[i] < n_owned)
            entries[cells[c].dofs[i]].emplace_back(cells[c].index, 8 * c + i);
      gather_start.assign(1, 0);
      gather_entry.clear();
      for (auto &list : entries)
        {
          std::sort(list.begin(), list.end());
          for (const auto &e : list)
            gather_entry.push_back(e.second);
          gather_start.push_back(gather_entry.size());
        }
    }
    cell_force.assign(8 * cells.size(), 0.0);
    force.assign(n_owned, 0.0);

    // Contact and erosion: the cell across each edge (edge k runs from corner k to k + 1), and
    // each owned node's edges and cells. An owned node's cells are all here (owned or ghost),
    // so its edges' partners are known here.
    {
      std::map<std::pair<unsigned int, unsigned int>, std::vector<unsigned int>> by_edge;
      for (unsigned int c = 0; c < cells.size(); ++c)
        for (unsigned int k = 0; k < 4; ++k)
          {
            const unsigned int a = cells[c].vertex[k], b = cells[c].vertex[(k + 1) % 4];
            by_edge[{std::min(a, b), std::max(a, b)}].push_back(c);
          }
      edge_partner.assign(4 * cells.size(), -1);
      for (unsigned int c = 0; c < cells.size(); ++c)
        for (unsigned int k = 0; k < 4; ++k)
          {
            const unsigned int a = cells[c].vertex[k], b = cells[c].vertex[(k + 1) % 4];
            for (const unsigned int other : by_edge[{std::min(a, b), std::max(a, b)}])
              if (other != c)
                edge_partner[4 * c + k] = other;
          }
      std::map<unsigned int, OwnedNode> nodes;
      for (unsigned int c = 0; c < cells.size(); ++c)
        for (unsigned int k = 0; k < 4; ++k)
          if (cells[c].dofs[2 * k] < n_owned)
            {
              auto &n = nodes[cells[c].vertex[k]];
              n.id    = cells[c].vertex[k];
              n.x     = cells[c].dofs[2 * k];
              n.y     = cells[c].dofs[2 * k + 1];
              n.cells.push_back(c);
              n.edges.emplace_back(c, k);
              n.edges.emplace_back(c, (k + 3) % 4);
            }
      owned_nodes.clear();
      for (auto &[id, n] : nodes)
        owned_nodes.push_back(std::move(n));
    }
    eroded.assign(cells.size(), 0);
    contact_force.assign(n_owned, 0.0);

    // Points: reference state, mass (per radian in r-z), lumped nodal mass.
    points.clear();
    point_mass.clear();
    point_volume.clear();
    for (unsigned int c = 0; c < cells.size(); ++c)
      {
        const auto &          e = cells[c];
        std::array<double, 4> x, y;
        for (unsigned int k = 0; k < 4; ++k)
          {
            x[k] = position.local_element(e.dofs[2 * k]);
            y[k] = position.local_element(e.dofs[2 * k + 1]);
          }
        if (0.5 * ((x[2] - x[0]) * (y[3] - y[1]) - (x[3] - x[1]) * (y[2] - y[0])) <= 0.0)
          throw std::runtime_error("a cell of body " + std::to_string(e.body) +
                                   " is not counter-clockwise or has no area");
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            const auto   p = n_qp == 1 ? solid::quad_point(x, y, 0.0, 0.0) :
                                         solid::quad_point(x, y, gauss_xi[q], gauss_eta[q]);
            const double volume = (n_qp == 1 ? 4.0 : 1.0) * p.det_j * (axisymmetric() ? p.x : 1.0);
            const auto & m      = materials[e.body];
            points.push_back(solid::initial_state(m));
            point_mass.push_back(m.density * volume);
            point_volume.push_back(volume);
            for (unsigned int k = 0; k < 4; ++k)
              for (unsigned int d = 0; d < 2; ++d)
                cell_force[8 * c + 2 * k + d] += m.density * volume * p.n[k];
          }
      }
    assemble_forces();
    mass.assign(n_owned, 0.0);
    inverse_mass.assign(n_owned, 0.0);
    for (unsigned int l = 0; l < n_owned; ++l)
      {
        mass[l]         = force[l];
        inverse_mass[l] = mass[l] > 0.0 ? 1.0 / mass[l] : 0.0;
      }
    std::fill(force.begin(), force.end(), 0.0);

    // Boundary conditions on the owned DoFs (traction faces were refused above).
    const FaceConstraints    faces     = face_constraints(dof_handler, *partitioner, conditions);
    std::set<unsigned int>   fixed_set = faces.fixed;
    if (axisymmetric())
      {
        std::vector<bool> is_x(n_local, false);
        for (const auto &e : cells)
          for (unsigned int k = 0; k < 4; ++k)
            is_x[e.dofs[2 * k]] = true;
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (!cell->is_artificial())
            {
              cell->get_dof_indices(dofs);
              for (unsigned int v = 0; v < 4; ++v)
                is_x[partitioner->global_to_local(dofs[fe.component_to_system_index(0, v)])] = true;
            }
        for (unsigned int l = 0; l < n_owned; ++l)
          if (is_x[l] && std::abs(reference[l][0]) < 1e-10 * scale)
            fixed_set.insert(l);
      }
    constrained.assign(fixed_set.begin(), fixed_set.end());
    wall_dofs.clear();
    for (const auto &[l, c] : faces.walls)
      if (!fixed_set.count(l))
        wall_dofs.push_back(WallDof{l, c->body, c->side, c->position});
    wall_impulse.assign(n_bodies, 0.0);
    in_contact.assign(wall_dofs.size(), false);

    // The stable step of the initial state; the contact stiffness and the erosion's time-step
    // criterion refer to it.
    position.update_ghost_values();
    velocity.update_ghost_values();
    // Subcycling's sets; a cell at a rigid wall is never fast (the wall acts in the outer kicks).
    fast_cell.assign(cells.size(), 0);
    next_fast_cell.assign(cells.size(), 0);
    substep_inverted.assign(cells.size(), 0);
    fast_dof.assign(n_local, 0);
    fast_force.assign(n_owned, 0.0);
    step_start.assign(n_local, 0.0);
    mean_velocity.assign(n_local, 0.0);
    wall_cell.assign(cells.size(), 0);
    {
      std::vector<char> at_wall(n_local, 0);
      for (const auto &w : wall_dofs)
        at_wall[w.local] = 1;
      for (unsigned int c = 0; c < cells.size(); ++c)
        for (const unsigned int d : cells[c].dofs)
          wall_cell[c] = wall_cell[c] || at_wall[d];
    }
    if (parameters.max_subcycles > 1 && Utilities::MPI::n_mpi_processes(communicator) > 1)
      throw std::runtime_error("subcycling runs on one rank");
    element_loop(0.0);
    initial_dt       = smallest_step;
    initial_point_dt = smallest_step / parameters.cfl;
    if (parameters.contact.enabled)
      contact_forces(0.0);
    apply_partition();
    finish_step(0.0);
  }

  void ExplicitSolid::erode(const unsigned int c)
  {
    if (parameters.erosion.convert)
      {
        // Converted now (an inverted element: no forces of its own); hand_over() books it.
        eroded[c]     = 2;
        surface.valid = false;
        pending.emplace_back(c, false);
        if (c < n_owned_cells)
          ++local_converted_count;
        for (unsigned int i = 0; i < 8; ++i)
          cell_force[8 * c + i] = 0.0;
        return;
      }
    eroded[c]     = 1;
    surface.valid = false;
    if (c < n_owned_cells)
      {
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            local_eroded += point_mass[c * n_qp + q] * points[c * n_qp + q].energy;
            local_eroded_mass += point_mass[c * n_qp + q];
          }
        ++local_eroded_count;
      }
    for (unsigned int i = 0; i < 8; ++i)
      cell_force[8 * c + i] = 0.0;
  }

  void ExplicitSolid::gather_surface(std::vector<contact::Node> &nodes, std::vector<contact::Segment> &segments,
                                     std::vector<unsigned int> &mine) const
  {
    nodes.clear();
    segments.clear();
    mine.clear();
    // This rank's part of the surfaces: its owned surface and free nodes, its owned cells'
    // surface edges.
    auto surface_edge = [&](const unsigned int c, const unsigned int k) {
      const int p = edge_partner[4 * c + k];
      return !eroded[c] && (p < 0 || eroded[p]);
    };
    if (!surface.valid)
      {
        surface.nodes.clear();
        surface.edges.clear();
        for (unsigned int i = 0; i < owned_nodes.size(); ++i)
          {
            const auto &n    = owned_nodes[i];
            bool        free = true, on_surface = false;
            for (const unsigned int c : n.cells)
              free = free && eroded[c];
            if (mass[n.x] == 0.0)
              continue; // all its cells converted: not part of the solid any more
            for (const auto &[c, k] : n.edges)
              on_surface = on_surface || surface_edge(c, k);
            if (free || on_surface)
              surface.nodes.push_back(i);
          }
        for (unsigned int c = 0; c < n_owned_cells; ++c)
          for (unsigned int k = 0; k < 4; ++k)
            if (surface_edge(c, k))
              surface.edges.push_back(4 * c + k);
        surface.valid = true;
      }
    std::vector<double> node_data, segment_data;
    node_data.reserve(7 * surface.nodes.size());
    segment_data.reserve(8 * surface.edges.size());
    for (const unsigned int i : surface.nodes)
      {
        const auto &n = owned_nodes[i];
        mine.push_back(i);
        node_data.insert(node_data.end(),
                         {double(n.id), double(dof_body[n.x]), position.local_element(n.x),
                          position.local_element(n.y), step_velocity(n.x), step_velocity(n.y), mass[n.x]});
      }
    for (const unsigned int ck : surface.edges)
      {
        const unsigned int    c = ck / 4, k = ck % 4;
        const auto &          e = cells[c];
        std::array<double, 4> x, y;
        for (unsigned int j = 0; j < 4; ++j)
          {
            x[j] = position.local_element(e.dofs[2 * j]);
            y[j] = position.local_element(e.dofs[2 * j + 1]);
          }
        const unsigned int b    = (k + 1) % 4;
        const double       area = 0.5 * ((x[2] - x[0]) * (y[3] - y[1]) - (x[3] - x[1]) * (y[2] - y[0]));
        const double       len  = std::hypot(x[b] - x[k], y[b] - y[k]);
        segment_data.insert(segment_data.end(),
                            {double(e.index), double(k), double(e.vertex[k]), double(e.vertex[b]),
                             double(e.vertex[(k + 2) % 4]), double(e.vertex[(k + 3) % 4]),
                             double(e.body), len > 0.0 ? std::min(std::abs(area) / len, std::sqrt(std::abs(area))) : 0.0});
      }
    // Everyone's, in the canonical order.
    {
      const auto part = all_gather_doubles(node_data, communicator);
      for (std::size_t j = 0; j + 7 <= part.size(); j += 7)
        {
          contact::Node n;
          n.id   = static_cast<unsigned long>(part[j]);
          n.body = static_cast<unsigned int>(part[j + 1]);
          n.x    = {{part[j + 2], part[j + 3]}};
          n.v    = {{part[j + 4], part[j + 5]}};
          n.mass = part[j + 6];
          nodes.push_back(n);
        }
    }
    {
      const auto part = all_gather_doubles(segment_data, communicator);
      for (std::size_t j = 0; j + 8 <= part.size(); j += 8)
        {
          contact::Segment g;
          g.cell      = static_cast<unsigned long>(part[j]);
          g.edge      = static_cast<unsigned long>(part[j + 1]);
          g.ends      = {{static_cast<unsigned long>(part[j + 2]), static_cast<unsigned long>(part[j + 3])}};
          g.others    = {{static_cast<unsigned long>(part[j + 4]), static_cast<unsigned long>(part[j + 5])}};
          g.body      = static_cast<unsigned int>(part[j + 6]);
          g.thickness = part[j + 7];
          segments.push_back(g);
        }
    }
    std::sort(nodes.begin(), nodes.end(), [](const auto &a, const auto &b) { return a.id < b.id; });
    std::sort(segments.begin(), segments.end(), [](const auto &a, const auto &b) {
      return a.cell < b.cell || (a.cell == b.cell && a.edge < b.edge);
    });
  }

  void ExplicitSolid::contact_surface(std::vector<contact::Node> &nodes, std::vector<contact::Segment> &segments) const
  {
    std::vector<unsigned int> mine;
    gather_surface(nodes, segments, mine);
  }

  void ExplicitSolid::contact_forces(const double dt)
  {
    const auto start = std::chrono::steady_clock::now();
    std::vector<contact::Node>    nodes;
    std::vector<contact::Segment> segments;
    std::vector<unsigned int>     mine; // owned_nodes index of each node sent
    gather_surface(nodes, segments, mine);
    const contact::Parameters cp{parameters.contact.stiffness_factor, parameters.contact.friction, initial_dt};
    std::vector<double> allowance(nodes.size(), -1.0);
    for (unsigned int i = 0; i < nodes.size(); ++i)
      if (const auto it = contact_allowance.find(nodes[i].id); it != contact_allowance.end())
        allowance[i] = it->second;
    const auto result = contact::node_to_segment(nodes, segments, cp, dt, allowance);
    contact_allowance.clear();
    for (unsigned int i = 0; i < nodes.size(); ++i)
      if (result.allowance[i] >= 0.0)
        contact_allowance.emplace_hint(contact_allowance.end(), nodes[i].id, result.allowance[i]);
    last_contacts                    = result.n_contacts;
    worst_penetration                = std::max(worst_penetration, result.max_penetration);

    // The forces at the owned nodes; their work over the step (trapezoidal in the force).
    std::vector<double> previous(contact_force);
    std::fill(contact_force.begin(), contact_force.end(), 0.0);
    for (const unsigned int i : mine)
      {
        const auto &n  = owned_nodes[i];
        const auto  it = std::lower_bound(nodes.begin(), nodes.end(), n.id,
                                          [](const contact::Node &a, const unsigned long id) { return a.id < id; });
        const auto &f  = result.force[it - nodes.begin()];
        contact_force[n.x] = f[0];
        contact_force[n.y] = f[1];
      }
    for (unsigned int l = 0; l < n_owned; ++l)
      {
        force[l] += contact_force[l];
        local_contact -= 0.5 * dt * (previous[l] + contact_force[l]) * step_velocity(l);
      }
    contact_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  void ExplicitSolid::assemble_forces(const bool split)
  {
    if (split && !fast_cells.empty())
      {
        base::parallel_for(n_owned, [&](const std::size_t l) {
          double f = 0.0, g = 0.0;
          for (unsigned int k = gather_start[l]; k < gather_start[l + 1]; ++k)
            (fast_cell[gather_entry[k] / 8] ? g : f) += cell_force[gather_entry[k]];
          force[l]      = f;
          fast_force[l] = g;
        }, 2048);
        return;
      }
    base::parallel_for(n_owned, [&](const std::size_t l) {
      double f = 0.0;
      for (unsigned int k = gather_start[l]; k < gather_start[l + 1]; ++k)
        f += cell_force[gather_entry[k]];
      force[l] = f;
    }, 2048);
  }

  void ExplicitSolid::set_initial_velocity(
    const std::function<Vector2(const Point<2> &, unsigned int)> &v)
  {
    // The component of each local DoF from the cells' layout.
    std::vector<int> component(n_local, -1);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            component[partitioner->global_to_local(dofs[i])] = fe.system_to_component_index(i).first;
        }
    for (unsigned int l = 0; l < n_local; ++l)
      velocity.local_element(l) = v(reference[l], dof_body[l])[component[l]];
    for (const unsigned int l : constrained)
      velocity.local_element(l) = 0.0;
    velocity.update_ghost_values();
    finish_step(0.0);
    energies.initial_total = energies.total();
    momenta.initial        = momenta.momentum;
    double scale           = 0.0;
    for (unsigned int l = 0; l < n_owned; ++l)
      scale += mass[l] * std::abs(velocity.local_element(l));
    momenta.scale = Utilities::MPI::sum(scale, communicator);
  }

  void ExplicitSolid::update_cell(const std::size_t c, const double dt, const bool substep)
  {
    const bool   rz       = axisymmetric();
    const double kappa    = parameters.hourglass_coefficient;
    const bool   hg       = n_qp == 1 && parameters.hourglass != SolidParameters::Hourglass::none;
    const bool   hg_stiff = parameters.hourglass == SolidParameters::Hourglass::stiffness;
    const auto & erosion  = parameters.erosion;
    CellOutcome &outcome = cell_outcome[c];
    outcome              = CellOutcome();
    if (eroded[c])
      return; // its forces were zeroed when it eroded
    // Subcycling: a fast cell that inverted in a substep converts (erodes) now; a slow cell
    // takes the step's mean velocity at the fast nodes (they moved in substeps).
    const bool fast = !fast_cells.empty() && fast_cell[c];
    if (fast && substep_inverted[c])
      {
        outcome.fate = CellOutcome::inverted;
        return;
      }
    const bool mean = !fast_cells.empty() && !fast;
    Cell &                  e = cells[c];
    const solid::Material & m = materials[e.body];
    std::array<double, 4>   x, y, xm, ym, vx, vy;
    for (unsigned int k = 0; k < 4; ++k)
      {
        x[k]  = position.local_element(e.dofs[2 * k]);
        y[k]  = position.local_element(e.dofs[2 * k + 1]);
        const unsigned int dx = e.dofs[2 * k], dy = e.dofs[2 * k + 1];
        vx[k] = mean && fast_dof[dx] ? mean_velocity[dx] : velocity.local_element(dx);
        vy[k] = mean && fast_dof[dy] ? mean_velocity[dy] : velocity.local_element(dy);
        xm[k] = x[k] - 0.5 * dt * vx[k];
        ym[k] = y[k] - 0.5 * dt * vy[k];
      }
    if (erosion.enabled && dt > 0.0)
      {
        // An element that has inverted (a corner Jacobian <= 0, or one at mid-step) erodes
        // with the state it had.
        bool inverted = false;
        for (unsigned int k = 0; k < 4 && !inverted; ++k)
          {
            const unsigned int a = (k + 1) % 4, b = (k + 3) % 4;
            inverted = !((x[a] - x[k]) * (y[b] - y[k]) - (y[a] - y[k]) * (x[b] - x[k]) > 0.0) ||
                       !((xm[a] - xm[k]) * (ym[b] - ym[k]) - (ym[a] - ym[k]) * (xm[b] - xm[k]) > 0.0);
          }
        if (inverted)
          {
            outcome.fate = CellOutcome::inverted;
            return;
          }
      }
    e.length = solid::element_length(x, y);
    std::array<double, 4> fx{}, fy{};
    double                density_sum = 0.0, sound_sum = 0.0;
    double                cell_internal = 0.0, cell_dt = std::numeric_limits<double>::infinity();
    bool                  erodes = false;
    for (unsigned int q = 0; q < n_qp; ++q)
      {
        const double xi = n_qp == 1 ? 0.0 : gauss_xi[q], eta = n_qp == 1 ? 0.0 : gauss_eta[q];
        const double w  = n_qp == 1 ? 4.0 : 1.0;
        auto &       s  = points[c * n_qp + q];
        const unsigned int i = c * n_qp + q;
        // The step's rates on the mid-step configuration.
        solid::PointRates rates;
        if (dt > 0.0)
          {
            const auto pm = solid::quad_point(xm, ym, xi, eta);
            double     vr = 0.0;
            for (unsigned int k = 0; k < 4; ++k)
              {
                rates.l_xx += vx[k] * pm.dndx[k];
                rates.l_xy += vx[k] * pm.dndy[k];
                rates.l_yx += vy[k] * pm.dndx[k];
                rates.l_yy += vy[k] * pm.dndy[k];
                vr += pm.n[k] * vx[k];
              }
            if (rz)
              rates.d_zz = vr / pm.x;
          }
        // The new configuration.
        const auto   p      = solid::quad_point(x, y, xi, eta);
        const double volume = w * p.det_j * (rz ? p.x : 1.0);
        point_viscous_work[i] = 0.0;
        if (dt > 0.0)
          {
            const auto work = solid::update_point(m, parameters.viscosity, rates, dt,
                                                  point_mass[i] / volume, e.length, s,
                                                  solid::element_size(x, y));
            point_viscous_work[i] = point_mass[i] * work.viscous;
          }
        point_volume[i] = volume;
        cell_internal += point_mass[i] * s.energy;
        const double dt_point =
          solid::stable_step(parameters.viscosity, e.length, s.sound_speed, rates.trace());
        cell_dt = std::min(cell_dt, dt_point);
        if (erosion.enabled && dt > 0.0 && !substep)
          erodes = erodes || (erosion.on_failure && s.failed) ||
                   (erosion.plastic_strain > 0.0 && s.plastic_strain >= erosion.plastic_strain) ||
                   (erosion.dt_ratio > 0.0 && dt_point < erosion.dt_ratio * initial_point_dt) ||
                   (erosion.damage > 0.0 && s.damage >= erosion.damage) ||
                   (erosion.pressure > 0.0 && s.pressure >= erosion.pressure) ||
                   !std::isfinite(dt_point);
        // Forces -int sigma grad N (+ the hoop term in r-z).
        const double sp  = s.pressure + s.viscosity;
        const double sxx = s.stress.xx - sp, syy = s.stress.yy - sp, sxy = s.stress.xy;
        for (unsigned int k = 0; k < 4; ++k)
          {
            fx[k] -= volume * (sxx * p.dndx[k] + sxy * p.dndy[k]);
            fy[k] -= volume * (sxy * p.dndx[k] + syy * p.dndy[k]);
          }
        if (rz)
          {
            const double szz = s.stress.zz - sp;
            for (unsigned int k = 0; k < 4; ++k)
              fx[k] -= w * p.det_j * p.n[k] * szz;
          }
        density_sum += s.density;
        sound_sum += s.sound_speed;
      }
    // Conversion: the element keeps its forces for this step's second half kick and leaves
    // at its end (hand_over()); the next step's stable step is not its.
    if (erodes && !erosion.convert)
      {
        outcome.fate = CellOutcome::erodes;
        return;
      }
    outcome.fate     = erodes ? CellOutcome::converts : CellOutcome::live;
    outcome.internal = cell_internal;
    outcome.dt       = cell_dt;
    if (hg)
      {
        // Flanagan-Belytschko: gamma = (h - (h.x) b_x - (h.y) b_y) / 4 at the centre.
        const auto   p  = solid::quad_point(x, y, 0.0, 0.0);
        const double area = 4.0 * p.det_j;
        double       hx = 0.0, hy = 0.0;
        for (unsigned int k = 0; k < 4; ++k)
          {
            hx += hourglass_base[k] * x[k];
            hy += hourglass_base[k] * y[k];
          }
        std::array<double, 4> gamma;
        double                qx = 0.0, qy = 0.0, bb = 0.0;
        for (unsigned int k = 0; k < 4; ++k)
          {
            gamma[k] = 0.25 * (hourglass_base[k] - hx * p.dndx[k] - hy * p.dndy[k]);
            qx += gamma[k] * vx[k];
            qy += gamma[k] * vy[k];
            bb += p.dndx[k] * p.dndx[k] + p.dndy[k] * p.dndy[k];
          }
        const double weight = rz ? p.x : 1.0;
        double       gx, gy;
        if (hg_stiff)
          {
            // The stored force, rotated with the element's spin, plus the increment.
            double l_xy = 0.0, l_yx = 0.0;
            for (unsigned int k = 0; k < 4; ++k)
              {
                l_xy += vx[k] * p.dndy[k];
                l_yx += vy[k] * p.dndx[k];
              }
            const double t  = 0.25 * (l_xy - l_yx) * dt;
            const double cs = (1.0 - t * t) / (1.0 + t * t), sn = 2.0 * t / (1.0 + t * t);
            const double h0 = e.hourglass[0], h1 = e.hourglass[1];
            const double k_hg = kappa * m.strength.shear_modulus * 0.5 * area * bb * weight;
            e.hourglass[0] = cs * h0 + sn * h1 + k_hg * dt * qx;
            e.hourglass[1] = -sn * h0 + cs * h1 + k_hg * dt * qy;
            gx = e.hourglass[0];
            gy = e.hourglass[1];
          }
        else
          {
            const double rho_c = density_sum * sound_sum / (n_qp * n_qp);
            gx = kappa * rho_c * std::sqrt(area) * weight * qx;
            gy = kappa * rho_c * std::sqrt(area) * weight * qy;
          }
        for (unsigned int k = 0; k < 4; ++k)
          {
            fx[k] -= 4.0 * gx * gamma[k];
            fy[k] -= 4.0 * gy * gamma[k];
          }
        // Its work on the step's velocity, booked as hourglass work: the stiffness form's
        // with its new force; the viscous form's with the mean of its forces at the step's
        // ends (as the kicks apply them), which it keeps for the next step.
        if (hg_stiff)
          outcome.hourglass = 4.0 * dt * (gx * qx + gy * qy);
        else
          {
            outcome.hourglass = 2.0 * dt * ((e.hourglass[0] + gx) * qx + (e.hourglass[1] + gy) * qy);
            e.hourglass       = {{gx, gy}};
          }
      }
    for (unsigned int k = 0; k < 4; ++k)
      {
        cell_force[8 * c + 2 * k]     = fx[k];
        cell_force[8 * c + 2 * k + 1] = fy[k];
      }
  }

  Point<2> ExplicitSolid::cell_centre(const unsigned int c) const
  {
    const Cell &e = cells[c];
    double      x = 0.0, y = 0.0;
    for (unsigned int k = 0; k < 4; ++k)
      {
        x += 0.25 * position.local_element(e.dofs[2 * k]);
        y += 0.25 * position.local_element(e.dofs[2 * k + 1]);
      }
    return Point<2>(x, y);
  }

  void ExplicitSolid::widen_conversion()
  {
    std::vector<std::pair<Point<2>, unsigned int>> seeds; // centre, body
    for (unsigned int c = 0; c < cells.size(); ++c)
      if (cell_outcome[c].fate == CellOutcome::converts || cell_outcome[c].fate == CellOutcome::inverted)
        seeds.emplace_back(cell_centre(c), cells[c].body);
    if (seeds.empty())
      return;
    const double reach = parameters.erosion.buffer * parameters.erosion.buffer;
    for (unsigned int c = 0; c < cells.size(); ++c)
      if (cell_outcome[c].fate == CellOutcome::live)
        {
          const Point<2> x = cell_centre(c);
          for (const auto &[centre, body] : seeds)
            if (body == cells[c].body && x.distance_square(centre) <= reach)
              {
                cell_outcome[c].fate = CellOutcome::converts;
                break;
              }
        }
  }

  void ExplicitSolid::element_loop(const double dt)
  {
    const bool hg = n_qp == 1 && parameters.hourglass != SolidParameters::Hourglass::none;
    cell_outcome.resize(cells.size());
    point_viscous_work.resize(points.size());
    // The cells on threads: each updates its own points, hourglass state and forces and leaves
    // its fate and sums in cell_outcome; erosion, conversion and the sums follow in cell order
    // below, so the result is the same for any thread count. Fast cells (subcycling) take
    // their last substep.
    const bool subcycled = !fast_cells.empty() && dt > 0.0;
    base::parallel_for(cells.size(), [&](const std::size_t c) {
      update_cell(c, subcycled && fast_cell[c] ? sub_dt : dt, false);
    }, 64);
    if (parameters.erosion.convert && parameters.erosion.buffer > 0.0 && dt > 0.0)
      widen_conversion();
    // In cell order: erosion and conversion, this rank's sums over its owned cells, the
    // smallest step (the first cell that has it).
    double       dt_min  = std::numeric_limits<double>::infinity();
    unsigned int dt_cell = 0;
    local_internal = local_viscous = local_hourglass = 0.0;
    for (unsigned int c = 0; c < cells.size(); ++c)
      {
        const CellOutcome &outcome = cell_outcome[c];
        const bool         owned   = c < n_owned_cells;
        if (outcome.fate == CellOutcome::skipped)
          continue;
        if (outcome.fate == CellOutcome::inverted)
          {
            erode(c);
            continue;
          }
        if (owned && dt > 0.0)
          for (unsigned int q = 0; q < n_qp; ++q)
            local_viscous += point_viscous_work[c * n_qp + q];
        if (outcome.fate == CellOutcome::erodes)
          {
            erode(c);
            continue;
          }
        const bool converts = outcome.fate == CellOutcome::converts;
        if (converts)
          {
            pending.emplace_back(c, true);
            if (owned)
              ++local_converted_count;
          }
        if (owned)
          {
            local_internal += outcome.internal;
            if (outcome.dt < dt_min && !converts)
              {
                dt_min  = outcome.dt;
                dt_cell = c;
              }
            if (hg)
              local_hourglass += outcome.hourglass;
          }
      }
    if (subcycled)
      {
        // The fast cells' work in the step's earlier substeps.
        local_viscous += substep_viscous;
        local_hourglass += substep_hourglass;
        substep_viscous = substep_hourglass = 0.0;
      }
    assemble_forces();
    if (parameters.contact.enabled && initial_dt > 0.0)
      contact_forces(dt);
    // The stable step over all ranks, with its cell.
    const double local_dt = parameters.cfl * dt_min;
    const double global   = Utilities::MPI::min(local_dt, communicator);
    const unsigned int rank = Utilities::MPI::this_mpi_process(communicator);
    const unsigned int owner =
      Utilities::MPI::min(local_dt == global ? rank : std::numeric_limits<unsigned int>::max(), communicator);
    std::ostringstream reason;
    if (owner == rank && n_owned_cells > 0)
      {
        const auto &e = cells[dt_cell];
        const auto &s = points[dt_cell * n_qp];
        reason << "cell " << e.index << " (body '"
               << (e.body < parameters.body_names.size() ? parameters.body_names[e.body] : std::to_string(e.body))
               << "'): l = " << e.length
               << " m, c = " << s.sound_speed << " m/s, q = " << s.viscosity << " Pa, CFL "
               << parameters.cfl;
      }
    std::string text = reason.str();
    text             = Utilities::MPI::broadcast(communicator, text, owner);
    stable           = {global, text};
    smallest_step    = global;
    if (parameters.max_subcycles > 1)
      choose_partition(dt_min, dt_cell);
  }

  void ExplicitSolid::choose_partition(const double dt_min, const unsigned int dt_cell)
  {
    // The candidates: the live cells by their stable step (one rank: all cells are owned).
    // With the k fastest subcycled, the step is the smallest slow cell's, at most
    // max_subcycles times the fastest's, and a step costs the cells' updates, the rest of
    // the step's work (taken as half of that: nodes, contact, the other solvers), and
    // (m - 1) more updates of each fast cell. The k of least cost per unit of time wins; at
    // most a twentieth of the cells (at least 16) are fast, never one at a rigid wall.
    std::vector<std::pair<double, unsigned int>> step;
    for (unsigned int c = 0; c < n_owned_cells; ++c)
      if (cell_outcome[c].fate == CellOutcome::live)
        step.emplace_back(parameters.cfl * cell_outcome[c].dt, c);
    std::fill(next_fast_cell.begin(), next_fast_cell.end(), 0);
    next_substep_limit = 0.0;
    if (step.size() < 2 || !(dt_min < std::numeric_limits<double>::infinity()))
      return;
    const std::size_t n_max = std::min<std::size_t>(step.size() - 1, std::max<std::size_t>(16, step.size() / 20));
    std::partial_sort(step.begin(), step.begin() + n_max + 1, step.end());
    const double s1 = step[0].first, cap = parameters.max_subcycles * s1;
    const double n_cells = static_cast<double>(step.size()), base_cost = 1.5 * n_cells;
    double       best_rate = base_cost / s1, best_dt = s1;
    std::size_t  best_k = 0;
    unsigned int best_m = 1;
    for (std::size_t k = 1; k <= n_max; ++k)
      {
        if (wall_cell[step[k - 1].second])
          break;
        const double       dt_k = std::min(step[k].first, cap);
        const unsigned int m    = static_cast<unsigned int>(std::ceil(dt_k / s1));
        const double       rate = (base_cost + static_cast<double>(k) * (m - 1)) / dt_k;
        if (rate < best_rate)
          {
            best_rate = rate;
            best_dt   = dt_k;
            best_k    = k;
            best_m    = m;
          }
        if (step[k].first >= cap)
          break;
      }
    if (best_k == 0)
      return;
    for (std::size_t k = 0; k < best_k; ++k)
      next_fast_cell[step[k].second] = 1;
    next_substep_limit = s1;
    // The reason: the slow cell (or the substeps' cap) that sets the step.
    const unsigned int setter = best_dt < cap ? step[best_k].second : dt_cell;
    const auto &       e      = cells[setter];
    const auto &       sp     = points[setter * n_qp];
    std::ostringstream reason;
    reason << "cell " << e.index << " (body '"
           << (e.body < parameters.body_names.size() ? parameters.body_names[e.body] : std::to_string(e.body))
           << "'): l = " << e.length << " m, c = " << sp.sound_speed << " m/s, q = " << sp.viscosity
           << " Pa, CFL " << parameters.cfl;
    if (!(best_dt < cap))
      reason << " x " << parameters.max_subcycles << " substeps";
    reason << "; " << best_k << " fast cell" << (best_k > 1 ? "s" : "") << " in " << best_m << " substeps";
    stable = {best_dt, reason.str()};
  }

  void ExplicitSolid::apply_partition()
  {
    if (parameters.max_subcycles <= 1)
      return;
    for (unsigned int c = 0; c < cells.size(); ++c)
      if (eroded[c])
        next_fast_cell[c] = 0;
    substep_limit = next_substep_limit;
    if (next_fast_cell == fast_cell)
      return;
    fast_cell = next_fast_cell;
    fast_cells.clear();
    std::fill(fast_dof.begin(), fast_dof.end(), 0);
    for (unsigned int c = 0; c < cells.size(); ++c)
      if (fast_cell[c])
        {
          fast_cells.push_back(c);
          for (const unsigned int d : cells[c].dofs)
            fast_dof[d] = 1;
        }
    fast_dofs.clear();
    for (unsigned int l = 0; l < n_owned; ++l)
      if (fast_dof[l])
        fast_dofs.push_back(l);
    fast_cells_max = std::max<unsigned int>(fast_cells_max, fast_cells.size());
    // The forces of t_n split as the new set asks (the contact's are slow).
    std::fill(fast_force.begin(), fast_force.end(), 0.0);
    assemble_forces();
    for (unsigned int l = 0; l < n_owned; ++l)
      force[l] += contact_force[l];
  }

  void ExplicitSolid::assemble_fast_forces()
  {
    for (const unsigned int l : fast_dofs)
      {
        double g = 0.0;
        for (unsigned int k = gather_start[l]; k < gather_start[l + 1]; ++k)
          if (fast_cell[gather_entry[k] / 8])
            g += cell_force[gather_entry[k]];
        fast_force[l] = g;
      }
  }

  void ExplicitSolid::fast_kick(const double h)
  {
    for (const unsigned int l : fast_dofs)
      velocity.local_element(l) += h * fast_force[l] * inverse_mass[l];
  }

  void ExplicitSolid::subcycle(const double dt)
  {
    // r-RESPA: the outer kick (all forces but the fast cells', over dt / 2) is done; the slow
    // nodes drift over dt, the fast ones in velocity-Verlet substeps of the fast cells'
    // forces; the step's last force evaluation and kicks are end_step()'s. Each substep
    // divides what is left of dt evenly at the fast cells' present stable step (a crushed
    // cell's step shrinks within a step, as the single step would follow it).
    const bool hg    = n_qp == 1 && parameters.hourglass != SolidParameters::Hourglass::none;
    double     limit = substep_limit, done = 0.0;
    std::fill(substep_inverted.begin(), substep_inverted.end(), 0);
    for (const unsigned int l : fast_dofs)
      step_start[l] = position.local_element(l);
    for (unsigned int l = 0; l < n_local; ++l)
      if (!fast_dof[l])
        position.local_element(l) += dt * velocity.local_element(l);
    while (true)
      {
        const double       left = dt - done;
        const unsigned int n    = std::max(1u, static_cast<unsigned int>(std::ceil(left / limit)));
        sub_dt                  = n == 1 ? left : left / n;
        fast_kick(0.5 * sub_dt);
        constrain();
        for (const unsigned int l : fast_dofs)
          position.local_element(l) += sub_dt * velocity.local_element(l);
        if (n == 1)
          break;
        done += sub_dt;
        ++extra_substeps;
        base::parallel_for(fast_cells.size(), [&](const std::size_t k) { update_cell(fast_cells[k], sub_dt, true); }, 8);
        double fastest = std::numeric_limits<double>::infinity();
        for (const unsigned int c : fast_cells)
          {
            const CellOutcome &outcome = cell_outcome[c];
            if (outcome.fate == CellOutcome::inverted)
              {
                if (!substep_inverted[c])
                  for (unsigned int j = 0; j < 8; ++j)
                    cell_force[8 * c + j] = 0.0;
                substep_inverted[c] = 1;
                continue;
              }
            if (outcome.fate == CellOutcome::skipped)
              continue;
            fastest = std::min(fastest, outcome.dt);
            for (unsigned int q = 0; q < n_qp; ++q)
              substep_viscous += point_viscous_work[c * n_qp + q];
            if (hg)
              substep_hourglass += outcome.hourglass;
          }
        if (fastest < std::numeric_limits<double>::infinity())
          limit = parameters.cfl * fastest;
        assemble_fast_forces();
        fast_kick(0.5 * sub_dt);
        constrain();
      }
    for (const unsigned int l : fast_dofs)
      mean_velocity[l] = (position.local_element(l) - step_start[l]) / dt;
    in_subcycled_step = true;
  }

  void ExplicitSolid::finish_step(const double dt)
  {
    // Kinetic energy and momentum (owned DoFs), then one reduction of every sum.
    double kinetic = 0.0, mom[2] = {0.0, 0.0};
    for (unsigned int l = 0; l < n_owned; ++l)
      {
        const double v = velocity.local_element(l);
        kinetic += 0.5 * mass[l] * v * v;
        mom[partitioner->local_to_global(l) % 2] += mass[l] * v;
      }
    std::vector<double> sums{kinetic, local_internal, local_viscous, local_hourglass, 0.0,
                             local_wall_loss, local_impulse[0], local_impulse[1], mom[0], mom[1]};
    sums.insert(sums.end(), wall_impulse.begin(), wall_impulse.end());
    sums.insert(sums.end(), {local_contact, local_eroded, local_eroded_mass, double(local_eroded_count),
                             double(local_converted_count), local_external_work});
    const std::size_t body_sums = sums.size();
    sums.resize(body_sums + 2 * n_bodies, 0.0);
    for (unsigned int l = 0; l < n_owned; ++l)
      sums[body_sums + 2 * dof_body[l] + partitioner->local_to_global(l) % 2] += contact_force[l];
    Utilities::MPI::sum(sums, communicator, sums);
    const unsigned int tail = 10 + n_bodies;
    energies.contact += sums[tail];
    energies.eroded += sums[tail + 1];
    eroded_mass_total += sums[tail + 2];
    eroded_count += static_cast<unsigned int>(sums[tail + 3] + 0.5);
    step_converted = static_cast<unsigned int>(sums[tail + 4] + 0.5);
    step_external_work  = sums[tail + 5];
    local_external_work = 0.0;
    converted_count += step_converted;
    body_contact.assign(sums.begin() + body_sums, sums.end());
    local_contact = local_eroded = local_eroded_mass = 0.0;
    local_eroded_count = local_converted_count = 0;
    energies.kinetic  = sums[0];
    energies.internal = sums[1];
    energies.viscous += sums[2];
    energies.hourglass += sums[3];
    energies.wall_loss += sums[5];
    momenta.impulse[0] += sums[6];
    momenta.impulse[1] += sums[7];
    momenta.momentum[0] = sums[8];
    momenta.momentum[1] = sums[9];
    for (unsigned int b = 0; b < n_bodies; ++b)
      wall_impulse[b] = dt > 0.0 ? sums[10 + b] / dt : 0.0;
    local_wall_loss = 0.0;
    local_impulse   = Vector2();
  }

  void ExplicitSolid::step(const double dt)
  {
    begin_step(dt);
    end_step();
  }

  void ExplicitSolid::constrain()
  {
    for (const unsigned int l : constrained)
      {
        local_impulse[partitioner->local_to_global(l) % 2] -= mass[l] * velocity.local_element(l);
        velocity.local_element(l) = 0.0;
      }
  }

  void ExplicitSolid::begin_step(const double dt)
  {
    const double h = 0.5 * dt;
    step_dt        = dt;
    auto &body_impulse = step_body_impulse;
    body_impulse.assign(n_bodies, 0.0);
    // Kick to v^{n+1/2}; constraints; walls.
    half_kick(h);
    constrain();
    for (unsigned int k = 0; k < wall_dofs.size(); ++k)
      {
        const auto & w    = wall_dofs[k];
        double &     v    = velocity.local_element(w.local);
        const double x    = position.local_element(w.local);
        const double next = x + dt * v;
        // The body lies on the side opposite to `side` of the plane.
        if ((w.side < 0 && next < w.plane) || (w.side > 0 && next > w.plane))
          {
            // The loss: the node's kinetic energy at t_n plus the work the force does with the
            // step's velocity (what the internal energy books), less what the node keeps. A
            // node resting on the wall loses only what the last kick gave it.
            const double v_new = (w.plane - x) / dt;
            const double f     = force[w.local] + (external.empty() ? 0.0 : external[w.local]);
            const double v_n   = v - h * f * inverse_mass[w.local];
            const double dp    = mass[w.local] * (v_new - v);
            local_impulse[partitioner->local_to_global(w.local) % 2] += dp;
            local_wall_loss += 0.5 * mass[w.local] * (v_n * v_n - v_new * v_new) + h * f * v_new;
            body_impulse[w.body] += -w.side * dp;
            v = v_new;
            in_contact[k] = true;
          }
        else
          in_contact[k] = false;
      }
    velocity.update_ghost_values();
    if (!fast_cells.empty())
      {
        subcycle(dt);
        return;
      }
    // Drift.
    for (unsigned int l = 0; l < n_local; ++l)
      position.local_element(l) += dt * velocity.local_element(l);
  }

  void ExplicitSolid::end_step()
  {
    const double dt = step_dt, h = 0.5 * dt;
    auto &body_impulse = step_body_impulse;
    // Stresses and forces at n+1.
    element_loop(dt);
    // Kick to v^{n+1}; a node the wall stopped in this step keeps no velocity into it (the
    // wall's reaction acts in both half kicks). Fast nodes: the last substep's half kick too.
    half_kick(h);
    if (!fast_cells.empty())
      fast_kick(0.5 * sub_dt);
    in_subcycled_step = false;
    constrain();
    for (unsigned int k = 0; k < wall_dofs.size(); ++k)
      {
        const auto &w = wall_dofs[k];
        double &    v = velocity.local_element(w.local);
        if (in_contact[k] && v * w.side > 0.0)
          {
            const double dp = -mass[w.local] * v;
            local_impulse[partitioner->local_to_global(w.local) % 2] += dp;
            body_impulse[w.body] += -w.side * dp;
            v = 0.0;
          }
      }
    wall_impulse = body_impulse;
    current_time += dt;
    last_dt = dt;
    ++step_count;
    finish_step(dt);
    last_converted.clear();
    if (step_converted > 0)
      hand_over();
    pending.clear();
    apply_partition();
  }

  double ExplicitSolid::wall_force(const unsigned int body) const
  {
    return wall_impulse[body];
  }

  unsigned int ExplicitSolid::n_cells() const
  {
    return triangulation.n_global_active_cells();
  }
  unsigned int ExplicitSolid::n_nodes() const
  {
    return dof_handler.n_dofs() / 2;
  }
  unsigned int ExplicitSolid::n_ranks() const
  {
    return Utilities::MPI::n_mpi_processes(communicator);
  }

  unsigned int ExplicitSolid::add_probe(const Point<2> &x)
  {
    double       best = std::numeric_limits<double>::infinity();
    unsigned int best_id = std::numeric_limits<unsigned int>::max(), best_node = 0;
    for (unsigned int i = 0; i < owned_nodes.size(); ++i)
      {
        const double d = reference[owned_nodes[i].x].distance(x);
        if (d < best || (d == best && owned_nodes[i].id < best_id))
          {
            best      = d;
            best_id   = owned_nodes[i].id;
            best_node = i;
          }
      }
    const double       global = Utilities::MPI::min(best, communicator);
    const unsigned int id     = Utilities::MPI::min(best == global ? best_id : std::numeric_limits<unsigned int>::max(),
                                                communicator);
    Probe probe;
    probe.node = best == global && best_id == id ? static_cast<int>(best_node) : -1;
    std::vector<double> where{probe.node >= 0 ? reference[owned_nodes[best_node].x][0] : 0.0,
                              probe.node >= 0 ? reference[owned_nodes[best_node].x][1] : 0.0};
    Utilities::MPI::sum(where, communicator, where);
    probe.reference = Point<2>(where[0], where[1]);
    probes.push_back(probe);
    return probes.size() - 1;
  }

  Point<2> ExplicitSolid::probe_position(const unsigned int k) const
  {
    return probes.at(k).reference;
  }

  std::array<double, 4> ExplicitSolid::probe(const unsigned int k) const
  {
    std::vector<double> value(4, 0.0);
    if (probes.at(k).node >= 0)
      {
        const auto &n = owned_nodes[probes[k].node];
        value = {position.local_element(n.x) - reference[n.x][0], position.local_element(n.y) - reference[n.x][1],
                 velocity.local_element(n.x), velocity.local_element(n.y)};
      }
    Utilities::MPI::sum(value, communicator, value);
    return {{value[0], value[1], value[2], value[3]}};
  }

  std::vector<Point<2>> ExplicitSolid::node_positions(const unsigned int body) const
  {
    std::vector<double> mine;
    for (unsigned int l = 0; l + 1 < n_owned; ++l)
      if (partitioner->local_to_global(l) % 2 == 0 && dof_body[l] == body)
        mine.insert(mine.end(), {position.local_element(l), position.local_element(l + 1)});
    const auto            all = Utilities::MPI::gather(communicator, mine, 0);
    std::vector<Point<2>> out;
    for (const auto &part : all)
      for (std::size_t k = 0; k + 1 < part.size(); k += 2)
        out.emplace_back(part[k], part[k + 1]);
    return out;
  }

  std::vector<CellPicture> ExplicitSolid::cell_pictures() const
  {
    velocity.update_ghost_values(); // as cell_samples()
    std::vector<CellPicture> out;
    for (unsigned int c = 0; c < n_owned_cells; ++c)
      {
        if (eroded[c])
          continue;
        const auto &e = cells[c];
        CellPicture p;
        Vector2     v;
        for (unsigned int k = 0; k < 4; ++k)
          {
            p.corners[k] = Point<2>(position.local_element(e.dofs[2 * k]),
                                    position.local_element(e.dofs[2 * k + 1]));
            v[0] += 0.25 * velocity.local_element(e.dofs[2 * k]);
            v[1] += 0.25 * velocity.local_element(e.dofs[2 * k + 1]);
          }
        p.velocity = v;
        p.body     = e.body;
        p.stress   = {{0.0, 0.0, 0.0, 0.0}};
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            const auto & s  = points[c * n_qp + q];
            const double sp = s.pressure + s.viscosity;
            p.stress[0] += (s.stress.xx - sp) / n_qp;
            p.stress[1] += (s.stress.yy - sp) / n_qp;
            p.stress[2] += s.stress.xy / n_qp;
            p.stress[3] += (s.stress.zz - sp) / n_qp;
            p.density += s.density / n_qp;
            p.plastic_strain += s.plastic_strain / n_qp;
          }
        out.push_back(p);
      }
    return out;
  }

  std::vector<ExplicitSolid::CellSample> ExplicitSolid::cell_samples() const
  {
    // The ghost velocities are those of the last half kick until the next step exchanges them.
    velocity.update_ghost_values();
    std::vector<double> mine;
    for (unsigned int c = 0; c < n_owned_cells; ++c)
      {
        const auto &     e = cells[c];
        const Point<2>   x = cell_centre(c);
        double           vx = 0.0, vy = 0.0, m = 0.0;
        for (unsigned int k = 0; k < 4; ++k)
          {
            vx += 0.25 * velocity.local_element(e.dofs[2 * k]);
            vy += 0.25 * velocity.local_element(e.dofs[2 * k + 1]);
          }
        for (unsigned int q = 0; q < n_qp; ++q)
          m += point_mass[c * n_qp + q];
        if (eroded[c] == 2)
          m = 0.0; // its mass left with its particles
        mine.insert(mine.end(), {double(e.index), x[0], x[1], vx, vy, m, double(e.body), eroded[c] ? 1.0 : 0.0, e.size});
      }
    std::vector<std::pair<unsigned int, CellSample>> all;
    for (const auto &part : Utilities::MPI::gather(communicator, mine, 0))
      for (std::size_t k = 0; k + 9 <= part.size(); k += 9)
        {
          CellSample s;
          s.centre   = Point<2>(part[k + 1], part[k + 2]);
          s.velocity = Vector2({part[k + 3], part[k + 4]});
          s.mass     = part[k + 5];
          s.body     = static_cast<unsigned int>(part[k + 6]);
          s.eroded   = part[k + 7] != 0.0;
          s.size     = part[k + 8];
          all.emplace_back(static_cast<unsigned int>(part[k]), s);
        }
    // In the cells' global order (the same on any number of ranks).
    std::sort(all.begin(), all.end(), [](const auto &a, const auto &b) { return a.first < b.first; });
    std::vector<CellSample> out;
    for (const auto &a : all)
      out.push_back(a.second);
    return out;
  }

  double ExplicitSolid::max_plastic_strain() const
  {
    double m = 0.0;
    for (unsigned int i = 0; i < n_owned_cells * n_qp; ++i)
      if (!eroded[i / n_qp])
        m = std::max(m, points[i].plastic_strain);
    return Utilities::MPI::max(m, communicator);
  }

  namespace
  {
    constexpr unsigned int n_point_fields = 15;
    void pack(const solid::PointState &s, std::vector<double> &out)
    {
      out.insert(out.end(), {s.stress.xx, s.stress.yy, s.stress.zz, s.stress.xy, s.pressure,
                             s.viscosity, s.energy, s.density, s.sound_speed, s.plastic_strain,
                             s.temperature, s.damage, s.strain_rate, s.failed ? 1.0 : 0.0, 0.0});
    }
    void unpack(const double *d, solid::PointState &s)
    {
      s.stress         = {d[0], d[1], d[2], d[3]};
      s.pressure       = d[4];
      s.viscosity      = d[5];
      s.energy         = d[6];
      s.density        = d[7];
      s.sound_speed    = d[8];
      s.plastic_strain = d[9];
      s.temperature    = d[10];
      s.damage         = d[11];
      s.strain_rate    = d[12];
      s.failed         = d[13] != 0.0;
    }

    template <typename T>
    std::vector<T> concatenate(const std::vector<std::vector<T>> &parts)
    {
      std::vector<T> all;
      for (const auto &p : parts)
        all.insert(all.end(), p.begin(), p.end());
      return all;
    }
  } // namespace

  ExplicitSolid::State ExplicitSolid::state() const
  {
    State s;
    s.n_ranks = n_ranks();
    s.n_steps = step_count;
    std::vector<double> x(position.begin(), position.begin() + n_owned);
    std::vector<double> v(velocity.begin(), velocity.begin() + n_owned);
    std::vector<double> f(force.begin(), force.begin() + n_owned);
    std::vector<double> p;
    for (unsigned int c = 0; c < n_owned_cells; ++c)
      {
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            pack(points[c * n_qp + q], p);
            p.back() = double(eroded[c]);
          }
        p.insert(p.end(), {cells[c].hourglass[0], cells[c].hourglass[1], double(cells[c].index)});
      }
    // The nodes' entries at their places (state_index).
    const std::vector<double> places =
      concatenate(Utilities::MPI::gather(communicator, std::vector<double>(state_index.begin(), state_index.end()), 0));
    auto in_place = [&places](const std::vector<double> &gathered) {
      std::vector<double> out(gathered.size());
      for (std::size_t k = 0; k < gathered.size(); ++k)
        out[static_cast<std::size_t>(places[k])] = gathered[k];
      return out;
    };
    s.position = in_place(concatenate(Utilities::MPI::gather(communicator, x, 0)));
    s.velocity = in_place(concatenate(Utilities::MPI::gather(communicator, v, 0)));
    s.force    = in_place(concatenate(Utilities::MPI::gather(communicator, f, 0)));
    s.contact  = in_place(concatenate(Utilities::MPI::gather(communicator, contact_force, 0)));
    // The allowances are the same on every rank.
    for (const auto &[id, a] : contact_allowance)
      s.allowance.insert(s.allowance.end(), {double(id), a});
    s.points   = concatenate(Utilities::MPI::gather(communicator, p, 0));
    s.accounts = {current_time, last_dt, energies.kinetic, energies.internal, energies.viscous,
                  energies.hourglass, energies.wall_loss, energies.initial_total, momenta.momentum[0], momenta.momentum[1],
                  momenta.initial[0], momenta.initial[1], momenta.impulse[0], momenta.impulse[1],
                  momenta.scale, stable.dt};
    s.accounts.insert(s.accounts.end(), wall_impulse.begin(), wall_impulse.end());
    s.accounts.insert(s.accounts.end(), {energies.contact, energies.eroded, eroded_mass_total,
                                         double(eroded_count), initial_dt, initial_point_dt,
                                         worst_penetration, energies.converted, converted_mass_total,
                                         double(converted_count), momenta.converted[0],
                                         momenta.converted[1]});
    s.reason = {stable.reason};
    if (parameters.max_subcycles > 1)
      {
        // One rank: the cells are in global order, the DoFs all owned.
        s.subcycle = {substep_limit, double(extra_substeps), double(fast_cells_max), double(fast_cells.size())};
        for (const unsigned int c : fast_cells)
          s.subcycle.push_back(double(cells[c].index));
        const std::vector<double> g = in_place(concatenate(Utilities::MPI::gather(communicator, fast_force, 0)));
        s.subcycle.insert(s.subcycle.end(), g.begin(), g.end());
      }
    return s;
  }

  void ExplicitSolid::restore(const State &s)
  {
    surface.valid = false;
    const unsigned int per_cell = n_qp * n_point_fields + 3;
    const unsigned long n_dofs_total  = dof_handler.n_dofs();
    const unsigned long n_cells_total = triangulation.n_global_active_cells();
    if (s.position.size() != n_dofs_total || s.points.size() != n_cells_total * per_cell ||
        s.accounts.size() != 28 + n_bodies || s.contact.size() != n_dofs_total || s.reason.size() != 1)
      throw std::runtime_error("the solid's state does not fit this mesh");
    for (unsigned int l = 0; l < n_owned; ++l)
      {
        const unsigned int k      = state_index[l];
        position.local_element(l) = s.position[k];
        velocity.local_element(l) = s.velocity[k];
        force[l]                  = s.force[k];
        contact_force[l]          = s.contact[k];
      }
    contact_allowance.clear();
    for (std::size_t k = 0; k + 1 < s.allowance.size(); k += 2)
      contact_allowance[static_cast<unsigned long>(s.allowance[k])] = s.allowance[k + 1];
    // Every cell here (owned and ghost) from the state's cell of the same global index.
    std::map<unsigned int, unsigned int> where;
    for (unsigned int c = 0; c < cells.size(); ++c)
      where[cells[c].index] = c;
    for (unsigned long k = 0; k < n_cells_total; ++k)
      {
        const double *d  = s.points.data() + k * per_cell;
        const auto    it = where.find(static_cast<unsigned int>(d[n_qp * n_point_fields + 2]));
        if (it == where.end())
          continue;
        const unsigned int c = it->second;
        for (unsigned int q = 0; q < n_qp; ++q)
          unpack(d + q * n_point_fields, points[c * n_qp + q]);
        eroded[c] = static_cast<char>(d[n_point_fields - 1] + 0.5);
        cells[c].hourglass = {{d[n_qp * n_point_fields], d[n_qp * n_point_fields + 1]}};
      }
    position.update_ghost_values();
    velocity.update_ghost_values();
    // The point volumes and element lengths of the restored configuration.
    for (unsigned int c = 0; c < cells.size(); ++c)
      {
        std::array<double, 4> x, y;
        for (unsigned int k = 0; k < 4; ++k)
          {
            x[k] = position.local_element(cells[c].dofs[2 * k]);
            y[k] = position.local_element(cells[c].dofs[2 * k + 1]);
          }
        cells[c].length = solid::element_length(x, y);
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            const auto p = n_qp == 1 ? solid::quad_point(x, y, 0.0, 0.0) :
                                       solid::quad_point(x, y, gauss_xi[q], gauss_eta[q]);
            point_volume[c * n_qp + q] = (n_qp == 1 ? 4.0 : 1.0) * p.det_j * (axisymmetric() ? p.x : 1.0);
          }
      }
    const auto &a = s.accounts;
    current_time  = a[0];
    last_dt       = a[1];
    energies      = {a[2], a[3], a[4], a[5], a[6], 0.0, 0.0, 0.0, a[7]};
    momenta.momentum = Vector2({a[8], a[9]});
    momenta.initial  = Vector2({a[10], a[11]});
    momenta.impulse  = Vector2({a[12], a[13]});
    momenta.scale    = a[14];
    stable           = {a[15], s.reason[0]};
    step_count       = s.n_steps;
    wall_impulse.assign(a.begin() + 16, a.begin() + 16 + n_bodies);
    const double *t   = a.data() + 16 + n_bodies;
    energies.contact  = t[0];
    energies.eroded   = t[1];
    eroded_mass_total = t[2];
    eroded_count      = static_cast<unsigned int>(t[3] + 0.5);
    initial_dt        = t[4];
    initial_point_dt  = t[5];
    worst_penetration = t[6];
    energies.converted   = t[7];
    converted_mass_total = t[8];
    converted_count      = static_cast<unsigned int>(t[9] + 0.5);
    momenta.converted    = Vector2({t[10], t[11]});
    last_converted.clear();
    if (converted_count > 0)
      assemble_mass();
    if (parameters.max_subcycles > 1)
      {
        const auto &q = s.subcycle;
        if (q.size() < 4 || q.size() != 4 + static_cast<std::size_t>(q[3]) + n_dofs_total)
          throw std::runtime_error("the solid's subcycling state does not fit this mesh");
        substep_limit  = q[0];
        extra_substeps = static_cast<unsigned long>(q[1] + 0.5);
        fast_cells_max = static_cast<unsigned int>(q[2] + 0.5);
        const std::size_t n_fast = static_cast<std::size_t>(q[3] + 0.5);
        std::fill(next_fast_cell.begin(), next_fast_cell.end(), 0);
        for (std::size_t k = 0; k < n_fast; ++k)
          next_fast_cell[where.at(static_cast<unsigned int>(q[4 + k] + 0.5))] = 1;
        // The set as apply_partition() makes it, then the fast forces of the state.
        const unsigned long keep = fast_cells_max;
        const double        limit = substep_limit;
        next_substep_limit  = limit;
        fast_cell.assign(cells.size(), 0);
        fast_cells.clear();
        std::fill(fast_dof.begin(), fast_dof.end(), 0);
        fast_dofs.clear();
        apply_partition();
        fast_cells_max = static_cast<unsigned int>(keep);
        for (unsigned int l = 0; l < n_owned; ++l)
          {
            force[l]      = s.force[state_index[l]];
            fast_force[l] = q[4 + n_fast + state_index[l]];
          }
      }
  }

  void ExplicitSolid::inject_nan()
  {
    if (n_owned > 0)
      velocity.local_element(n_owned / 2) = std::nan("");
    velocity.update_ghost_values();
  }

  ExplicitSolid::StateProblem ExplicitSolid::check_state() const
  {
    StateProblem problem;
    for (unsigned int l = 0; l < n_owned && problem.quantity.empty(); ++l)
      if (!std::isfinite(position.local_element(l)) || !std::isfinite(velocity.local_element(l)))
        problem = {"has a non-finite position or velocity (NaN or Inf)", "node", reference[l], dof_body[l]};
    for (unsigned int c = 0; c < n_owned_cells && problem.quantity.empty(); ++c)
      {
        if (eroded[c])
          continue;
        const auto &          e = cells[c];
        std::array<double, 4> x, y;
        for (unsigned int k = 0; k < 4; ++k)
          {
            x[k] = position.local_element(e.dofs[2 * k]);
            y[k] = position.local_element(e.dofs[2 * k + 1]);
          }
        const auto centre = [&]() {
          return Point<2>(0.25 * (x[0] + x[1] + x[2] + x[3]), 0.25 * (y[0] + y[1] + y[2] + y[3]));
        };
        const auto what = [&]() { return "cell " + std::to_string(e.index); };
        for (unsigned int k = 0; k < 4; ++k)
          {
            const unsigned int a = (k + 1) % 4, b = (k + 3) % 4;
            const double j = (x[a] - x[k]) * (y[b] - y[k]) - (y[a] - y[k]) * (x[b] - x[k]);
            if (!(j > 0.0))
              {
                problem = {"is inverted (the corner Jacobian at node " + std::to_string(k) +
                             " is " + std::to_string(j) + " m^2)",
                           what(), centre(), e.body};
                break;
              }
          }
        for (unsigned int q = 0; q < n_qp && problem.quantity.empty(); ++q)
          {
            const auto &s = points[c * n_qp + q];
            if (!std::isfinite(s.density + s.energy + s.pressure + s.stress.xx + s.stress.yy +
                               s.stress.zz + s.stress.xy + s.viscosity))
              problem = {"has a non-finite stress, density or energy (NaN or Inf)", what(), centre(), e.body};
            else if (!(s.density > 0.0))
              problem = {"has a density of " + std::to_string(s.density) + " kg/m^3", what(), centre(),
                         e.body};
          }
      }
    // The lowest rank with a problem reports it.
    const unsigned int rank  = Utilities::MPI::this_mpi_process(communicator);
    const unsigned int first = Utilities::MPI::min(problem.quantity.empty() ?
                                                     std::numeric_limits<unsigned int>::max() :
                                                     rank,
                                                   communicator);
    if (first == std::numeric_limits<unsigned int>::max())
      return {};
    std::vector<std::string> text{problem.quantity, problem.what};
    std::vector<double>      data{problem.x[0], problem.x[1], double(problem.body)};
    text = Utilities::MPI::broadcast(communicator, text, first);
    data = Utilities::MPI::broadcast(communicator, data, first);
    return {text[0], text[1], Point<2>(data[0], data[1]), static_cast<unsigned int>(data[2])};
  }
  void ExplicitSolid::half_kick(const double h)
  {
    if (external.empty())
      {
        for (unsigned int l = 0; l < n_owned; ++l)
          velocity.local_element(l) += h * force[l] * inverse_mass[l];
        return;
      }
    for (unsigned int l = 0; l < n_owned; ++l)
      {
        const double v = velocity.local_element(l);
        velocity.local_element(l) += h * (force[l] + external[l]) * inverse_mass[l];
        local_external_work += h * external[l] * 0.5 * (v + velocity.local_element(l)) * (inverse_mass[l] > 0.0);
      }
  }

  void ExplicitSolid::set_external_forces(const std::vector<std::pair<unsigned long, Vector2>> &forces)
  {
    external.clear();
    if (forces.empty())
      return;
    external.assign(n_owned, 0.0);
    for (const auto &[id, f] : forces)
      {
        const auto it = std::lower_bound(owned_nodes.begin(), owned_nodes.end(), id,
                                         [](const OwnedNode &n, const unsigned long i) { return n.id < i; });
        if (it == owned_nodes.end() || it->id != id)
          continue;
        external[it->x] += f[0];
        external[it->y] += f[1];
      }
  }

  void ExplicitSolid::assemble_mass()
  {
    surface.valid = false; // nodes whose mass goes to zero leave the surface
    // cell_force holds the forces of the next step: the masses go through a copy.
    std::vector<double> saved_cell_force = cell_force, saved_force = force;
    std::fill(cell_force.begin(), cell_force.end(), 0.0);
    for (unsigned int c = 0; c < cells.size(); ++c)
      {
        if (eroded[c] == 2)
          continue;
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            const double xi = n_qp == 1 ? 0.0 : gauss_xi[q], eta = n_qp == 1 ? 0.0 : gauss_eta[q];
            for (unsigned int k = 0; k < 4; ++k)
              {
                // As setup(): rho V N_k, N_k = (1 + xi_k xi)(1 + eta_k eta) / 4.
                const double n = 0.25 * (1.0 + solid::node_xi[k] * xi) * (1.0 + solid::node_eta[k] * eta);
                for (unsigned int d = 0; d < 2; ++d)
                  cell_force[8 * c + 2 * k + d] += point_mass[c * n_qp + q] * n;
              }
          }
      }
    assemble_forces(false);
    for (unsigned int l = 0; l < n_owned; ++l)
      {
        mass[l]         = force[l];
        inverse_mass[l] = mass[l] > 0.0 ? 1.0 / mass[l] : 0.0;
        if (mass[l] == 0.0)
          velocity.local_element(l) = 0.0;
      }
    cell_force = std::move(saved_cell_force);
    force      = std::move(saved_force);
  }

  void ExplicitSolid::hand_over()
  {
    // The records of the owned cells converted in this step, to every rank.
    velocity.update_ghost_values();
    std::vector<double> mine;
    double              internal = 0.0, internal_counted = 0.0, mass_out = 0.0; // owned cells
    surface.valid = false;
    for (const auto &[c, counted] : pending)
      {
        eroded[c] = 2;
        for (unsigned int i = 0; i < 8; ++i)
          cell_force[8 * c + i] = 0.0;
        if (c >= n_owned_cells)
          continue;
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            const double e_q = point_mass[c * n_qp + q] * points[c * n_qp + q].energy;
            internal += e_q;
            internal_counted += counted ? e_q : 0.0;
            mass_out += point_mass[c * n_qp + q];
          }
        const Cell &e = cells[c];
        mine.insert(mine.end(), {double(e.index), double(e.body)});
        for (unsigned int k = 0; k < 4; ++k)
          mine.insert(mine.end(), {position.local_element(e.dofs[2 * k]), position.local_element(e.dofs[2 * k + 1]),
                                   velocity.local_element(e.dofs[2 * k]), velocity.local_element(e.dofs[2 * k + 1])});
        for (unsigned int k = 0; k < 4; ++k)
          {
            double share = 0.0; // as assemble_mass()
            for (unsigned int q = 0; q < n_qp; ++q)
              {
                const double xi = n_qp == 1 ? 0.0 : gauss_xi[q], eta = n_qp == 1 ? 0.0 : gauss_eta[q];
                share += point_mass[c * n_qp + q] * 0.25 * (1.0 + solid::node_xi[k] * xi) *
                         (1.0 + solid::node_eta[k] * eta);
              }
            mine.push_back(share);
          }
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            pack(points[c * n_qp + q], mine);
            mine.back() = point_mass[c * n_qp + q];
          }
      }
    const unsigned int per_record = 2 + 16 + 4 + n_qp * n_point_fields;
    const std::vector<double> all = all_gather_doubles(mine, communicator);
    for (std::size_t r = 0; r + per_record <= all.size(); r += per_record)
      {
        const double *   d = all.data() + r;
        ConvertedElement e;
        e.index = static_cast<unsigned int>(d[0]);
        e.body  = static_cast<unsigned int>(d[1]);
        for (unsigned int k = 0; k < 4; ++k)
          {
            e.corner[k]   = Point<2>(d[2 + 4 * k], d[3 + 4 * k]);
            e.velocity[k] = Vector2({d[4 + 4 * k], d[5 + 4 * k]});
            e.node_mass[k] = d[18 + k];
          }
        e.points.resize(n_qp);
        for (unsigned int q = 0; q < n_qp; ++q)
          {
            unpack(d + 22 + q * n_point_fields, e.points[q]);
            e.point_mass.push_back(d[22 + q * n_point_fields + n_point_fields - 1]);
          }
        last_converted.push_back(std::move(e));
      }
    std::sort(last_converted.begin(), last_converted.end(),
              [](const auto &a, const auto &b) { return a.index < b.index; });

    // The masses and the next step's forces without them (the contact's stay as evaluated);
    // what the nodes' mass carried away is booked as converted.
    assemble_mass();
    assemble_forces();
    for (unsigned int l = 0; l < n_owned; ++l)
      force[l] += contact_force[l];
    const double kinetic_before = energies.kinetic;
    const Vector2 momentum_before = momenta.momentum;
    double kinetic = 0.0, mom[2] = {0.0, 0.0};
    for (unsigned int l = 0; l < n_owned; ++l)
      {
        const double v = velocity.local_element(l);
        kinetic += 0.5 * mass[l] * v * v;
        mom[partitioner->local_to_global(l) % 2] += mass[l] * v;
      }
    std::vector<double> sums{kinetic, mom[0], mom[1], internal, internal_counted, mass_out};
    Utilities::MPI::sum(sums, communicator, sums);
    energies.kinetic    = sums[0];
    momenta.momentum    = Vector2({sums[1], sums[2]});
    energies.internal -= sums[4];
    energies.converted += kinetic_before - energies.kinetic + sums[3];
    converted_mass_total += sums[5];
    momenta.converted += momentum_before - momenta.momentum;
    velocity.update_ghost_values();
  }

} // namespace sphfem::fem
