#include <base/output.h>
#include <base/parallel.h>
#include <fem/dof_order.h>
#include <fem/elastodynamics.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

namespace sphfem::fem
{
  using namespace dealii;

  namespace
  {
    /// Q2 cells: dt uses h / q2_length_factor.
    constexpr double q2_length_factor = 2.8;

    /// Strain (xx, yy, gamma_xy, zz) of one vector shape function with nonzero component c.
    materials::PlaneComponents shape_strain(const unsigned int   c,
                                            const double         value,
                                            const Tensor<1, 2> & gradient,
                                            const double         radius,
                                            const bool           axisymmetric)
    {
      if (c == 0)
        return {gradient[0], 0.0, gradient[1], axisymmetric ? value / radius : 0.0};
      return {0.0, gradient[1], gradient[0], 0.0};
    }

    /// result[r] = sum_k K_rk u_k for the rows [begin, end) of a CSR matrix.
    void multiply_rows(const unsigned int *row_start, const unsigned int *columns,
                       const double *values, const std::size_t begin, const std::size_t end,
                       const double *u, double *result)
    {
      for (std::size_t r = begin; r < end; ++r)
        {
          double sum = 0.0;
          for (unsigned int k = row_start[r]; k < row_start[r + 1]; ++k)
            sum += values[k] * u[columns[k]];
          result[r] = sum;
        }
    }

    /**
     * FEValues::reinit() reuses the previous cell's Jacobians when the new cell is a translation
     * of it (deal.II's CellSimilarity), so the values on a cell depend, in the last bits, on the
     * cell visited before, and that differs between partitions. Reinitialising on one fixed
     * cell (the first coarse cell, known on every rank) before each cell makes the values a
     * function of the cell alone: matrices, masses and results are then bit for bit the same on
     * any number of ranks.
     */
    template <typename CellIterator>
    void reinit_independently(FEValues<2> &fe_values, const Triangulation<2> &tria,
                              const CellIterator &cell)
    {
      fe_values.reinit(typename Triangulation<2>::cell_iterator(tria.begin_active()));
      fe_values.reinit(cell);
    }

    /// Stress, von Mises stress and pressure from the displacement field, for DataOut.
    class StressPostprocessor : public DataPostprocessor<2>
    {
    public:
      StressPostprocessor(const std::vector<Material> &materials, const bool axisymmetric)
        : materials(materials)
        , axisymmetric(axisymmetric)
      {}

      void evaluate_vector_field(const DataPostprocessorInputs::Vector<2> &in,
                                 std::vector<dealii::Vector<double>> &     out) const override
      {
        const auto   cell = in.template get_cell<2>();
        const auto & m    = materials[cell->material_id()];
        for (unsigned int q = 0; q < out.size(); ++q)
          {
            const auto & g = in.solution_gradients[q];
            const double r = std::max(in.evaluation_points[q][0], 1e-300);
            const materials::PlaneComponents strain = {
              g[0][0], g[1][1], g[0][1] + g[1][0],
              axisymmetric ? in.solution_values[q][0] / r : 0.0};
            const auto s = m.elastic.stress(strain);
            for (unsigned int k = 0; k < 4; ++k)
              out[q][k] = s[k];
            out[q][4] = materials::LinearElastic::von_mises(s);
            out[q][5] = -(s[0] + s[1] + s[3]) / 3.0;
          }
      }
      std::vector<std::string> get_names() const override
      {
        return {"stress_xx", "stress_yy", "stress_xy", "stress_zz", "von_mises", "pressure"};
      }
      std::vector<DataComponentInterpretation::DataComponentInterpretation>
      get_data_component_interpretation() const override
      {
        return std::vector<DataComponentInterpretation::DataComponentInterpretation>(
          6, DataComponentInterpretation::component_is_scalar);
      }
      UpdateFlags get_needed_update_flags() const override
      {
        return update_values | update_gradients | update_quadrature_points;
      }

    private:
      const std::vector<Material> &materials;
      const bool                   axisymmetric;
    };
  } // namespace

  ExplicitElastodynamics::ExplicitElastodynamics(MPI_Comm                     communicator,
                                                 const std::vector<BodyMesh> &bodies,
                                                 const std::vector<Material> &materials,
                                                 const SolverParameters &     parameters)
    : communicator(communicator)
    , parameters(parameters)
    , materials(materials)
    , triangulation(communicator)
    , fe(FE_Q<2>(parameters.degree), 2)
    , mapping(1)
    , dof_handler(triangulation)
    , n_bodies(bodies.size())
  {
    AssertThrow(materials.size() == bodies.size(),
                ExcMessage("one material per body is needed"));
    Triangulation<2> coarse;
    conditions = build_mesh(bodies, coarse);
    if (parameters.geometry == Geometry::axisymmetric)
      for (const auto &cell : coarse.active_cell_iterators())
        for (const auto v : cell->vertex_indices())
          if (cell->vertex(v)[0] < -1e-12 * cell->diameter())
            throw std::runtime_error("axisymmetric mesh has a vertex at r = " +
                                     std::to_string(cell->vertex(v)[0]) + " < 0");
    triangulation.copy_triangulation(coarse);
    tractions.resize(n_bodies);
    {
      // The set-up on one thread: with several, deal.II's shape functions and Jacobians come
      // out different in the last bits (measured: the lumped mass and K of bar_wall/fem.prm
      // differ between 1 and 2 threads), and then the whole run would depend on the thread
      // count. The set-up is done once; the steps use the threads.
      const unsigned int threads = MultithreadInfo::n_threads();
      MultithreadInfo::set_thread_limit(1);
      setup_dofs();
      assemble();
      setup_boundaries();
      MultithreadInfo::set_thread_limit(threads);
    }
    layout_sums();
    setup_state_order();
  }

  ExplicitElastodynamics::~ExplicitElastodynamics()
  {
    dof_handler.clear();
  }

  void ExplicitElastodynamics::setup_dofs()
  {
    dof_handler.distribute_dofs(fe);
    const IndexSet owned = dof_handler.locally_owned_dofs();
    IndexSet       relevant;
    DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);
    partitioner = std::make_shared<Utilities::MPI::Partitioner>(owned, relevant, communicator);
    n_owned     = partitioner->locally_owned_size();
    n_local     = n_owned + partitioner->n_ghost_indices();
    displacement.reinit(partitioner);
    velocity.reinit(partitioner);
    previous_velocity.assign(n_owned, 0.0);
    stiffness_times_u.assign(n_owned, 0.0);
    external_force.assign(n_owned, 0.0);
    point_force.assign(n_owned, 0.0);

    // Support points and components of all local DoFs.
    support_point.assign(n_local, Point<2>());
    component.assign(n_local, 0);
    const Quadrature<2> support_quadrature(fe.get_unit_support_points());
    FEValues<2>         fe_values(mapping, fe, support_quadrature, update_quadrature_points);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    std::vector<bool>                    is_set(n_local, false);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          reinit_independently(fe_values, triangulation, cell);
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            {
              // Mapped on the first cell (in the global cell order) that holds the DoF, so
              // that an owned DoF gets the same coordinates, to the last bit, on any partition.
              const unsigned int l = partitioner->global_to_local(dofs[i]);
              if (is_set[l])
                continue;
              is_set[l]        = true;
              support_point[l] = fe_values.quadrature_point(i);
              component[l]     = fe.system_to_component_index(i).first;
            }
        }

    // The guard's cells: corners in counter-clockwise order (deal.II numbers the vertices
    // lexicographically: 0 (0,0), 1 (1,0), 2 (0,1), 3 (1,1)).
    guard_cells.clear();
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell->get_dof_indices(dofs);
          GuardCell g;
          const unsigned int ccw[4] = {0, 1, 3, 2};
          for (unsigned int k = 0; k < 4; ++k)
            for (unsigned int c = 0; c < 2; ++c)
              g.dofs[2 * k + c] = partitioner->global_to_local(dofs[fe.component_to_system_index(c, ccw[k])]);
          g.body        = cell->material_id();
          g.index       = cell->active_cell_index();
          g.orientation = 1.0; // set below, once the support points are known
          guard_cells.push_back(g);
        }
    for (auto &g : guard_cells)
      {
        // The undeformed cell's orientation (deal.II's cells are positive; a mesh file's
        // cell might not be): the sign of its largest corner Jacobian.
        double largest = 0.0;
        for (unsigned int k = 0; k < 4; ++k)
          {
            const Point<2> &a = support_point[g.dofs[2 * k]], &b = support_point[g.dofs[2 * ((k + 1) % 4)]],
                           &p = support_point[g.dofs[2 * ((k + 3) % 4)]];
            const double j = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            if (std::abs(j) > std::abs(largest))
              largest = j;
          }
        // Its sign and size: the guard reports a corner Jacobian relative to it.
        g.orientation = largest;
        for (unsigned int k = 0; k < 8; ++k)
          g.corners[k] = support_point[g.dofs[k]][k % 2];
      }
  }

  void ExplicitElastodynamics::assemble()
  {
    const bool         axisymmetric = parameters.geometry == Geometry::axisymmetric;
    const unsigned int n_dpc        = fe.n_dofs_per_cell();
    const QGauss<2>    quadrature(parameters.degree + 1);
    FEValues<2>        fe_values(mapping, fe, quadrature,
                          update_values | update_gradients | update_quadrature_points |
                            update_JxW_values);
    std::vector<types::global_dof_index> dofs(n_dpc);
    std::vector<unsigned int>            local(n_dpc);

    // Rows: owned DoFs; columns: local (owned + ghost) numbering.
    DynamicSparsityPattern dsp(n_owned, n_local);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < n_dpc; ++i)
            local[i] = partitioner->global_to_local(dofs[i]);
          for (unsigned int i = 0; i < n_dpc; ++i)
            if (local[i] < n_owned)
              for (unsigned int j = 0; j < n_dpc; ++j)
                dsp.add(local[i], local[j]);
        }
    SparsityPattern pattern;
    pattern.copy_from(dsp);
    SparseMatrix<double> stiffness(pattern);
    mass.assign(n_owned, 0.0);

    FullMatrix<double>                      cell_matrix(n_dpc, n_dpc);
    std::vector<materials::PlaneComponents> strain(n_dpc), stress(n_dpc);
    std::vector<double>                     cell_mass(n_dpc);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          reinit_independently(fe_values, triangulation, cell);
          cell->get_dof_indices(dofs);
          const Material &m = materials.at(cell->material_id());
          cell_matrix       = 0.0;
          std::fill(cell_mass.begin(), cell_mass.end(), 0.0);
          double cell_total = 0.0;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const double r = fe_values.quadrature_point(q)[0];
              const double w = fe_values.JxW(q) * (axisymmetric ? r : 1.0);
              for (unsigned int i = 0; i < n_dpc; ++i)
                {
                  strain[i] = shape_strain(fe.system_to_component_index(i).first,
                                           fe_values.shape_value(i, q),
                                           fe_values.shape_grad(i, q), r, axisymmetric);
                  stress[i] = m.elastic.stress(strain[i]);
                }
              const double ws = parameters.stiffness_weight ?
                                  w * parameters.stiffness_weight(fe_values.quadrature_point(q),
                                                                  cell->material_id()) :
                                  w;
              for (unsigned int i = 0; i < n_dpc; ++i)
                for (unsigned int j = 0; j < n_dpc; ++j)
                  cell_matrix(i, j) += ws * (stress[i][0] * strain[j][0] + stress[i][1] * strain[j][1] +
                                            stress[i][2] * strain[j][2] + stress[i][3] * strain[j][3]);
              for (unsigned int i = 0; i < n_dpc; ++i)
                {
                  const double n = fe_values.shape_value(i, q);
                  // Q1: row sum of the consistent mass (sum_j N_j = 1 within a component).
                  // Q2: the diagonal of the consistent mass, scaled below (HRZ lumping): the
                  // row sum of Q2 gives zero mass to corner nodes on the r-z axis.
                  cell_mass[i] += m.density * (parameters.degree == 1 ? n : n * n) * w;
                }
              cell_total += m.density * w;
            }
          const double scale = parameters.degree == 1 ? 1.0 :
                                                        2.0 * cell_total /
                                                          std::accumulate(cell_mass.begin(), cell_mass.end(), 0.0);
          for (unsigned int i = 0; i < n_dpc; ++i)
            {
              const unsigned int l = partitioner->global_to_local(dofs[i]);
              if (l < n_owned)
                mass[l] += scale * cell_mass[i];
            }
          for (unsigned int i = 0; i < n_dpc; ++i)
            {
              const unsigned int li = partitioner->global_to_local(dofs[i]);
              if (li < n_owned)
                for (unsigned int j = 0; j < n_dpc; ++j)
                  stiffness.add(li, partitioner->global_to_local(dofs[j]), cell_matrix(i, j));
            }
        }

    row_start.assign(n_owned + 1, 0);
    column.clear();
    value.clear();
    column.reserve(stiffness.n_nonzero_elements());
    value.reserve(stiffness.n_nonzero_elements());
    // Each row's entries in an order that does not depend on the partition (by support point,
    // then component), so that K u is summed in the same order on any number of ranks and the
    // result is bit for bit the same.
    // Ghost DoFs' coordinates may differ in the last bits between partitions: compare with a
    // tolerance far below the node spacing.
    double h_min = std::numeric_limits<double>::max();
    for (const auto &cell : triangulation.active_cell_iterators())
      if (!cell->is_artificial())
        h_min = std::min(h_min, cell->minimum_vertex_distance());
    const double tolerance = 1e-8 * h_min;
    auto before = [&](const unsigned int a, const unsigned int b) {
      const Point<2> &pa = support_point[a], &pb = support_point[b];
      if (std::abs(pa[0] - pb[0]) > tolerance)
        return pa[0] < pb[0];
      if (std::abs(pa[1] - pb[1]) > tolerance)
        return pa[1] < pb[1];
      return component[a] < component[b];
    };
    std::vector<std::pair<unsigned int, double>> row;
    for (unsigned int r = 0; r < n_owned; ++r)
      {
        row.clear();
        for (auto it = stiffness.begin(r); it != stiffness.end(r); ++it)
          row.emplace_back(it->column(), it->value());
        std::sort(row.begin(), row.end(),
                  [&](const auto &a, const auto &b) { return before(a.first, b.first); });
        for (const auto &[c, v] : row)
          {
            column.push_back(c);
            value.push_back(v);
          }
        row_start[r + 1] = column.size();
      }
    inverse_mass.resize(n_owned);
    for (unsigned int r = 0; r < n_owned; ++r)
      {
        AssertThrow(mass[r] > 0.0, ExcMessage("non-positive lumped mass"));
        inverse_mass[r] = 1.0 / mass[r];
      }
  }

  void ExplicitElastodynamics::setup_boundaries()
  {
    const bool axisymmetric = parameters.geometry == Geometry::axisymmetric;

    const QGauss<1> face_quadrature(parameters.degree + 1);
    FEFaceValues<2> fe_face_values(mapping, fe, face_quadrature,
                                   update_values | update_quadrature_points | update_JxW_values);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());

    double scale = 0.0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        scale = std::max(scale, cell->diameter());

    // Traction faces: their quadrature points with the owned DoFs' shape values.
    const FaceConstraints faces = face_constraints(
      dof_handler, *partitioner, conditions,
      [&](const DoFHandler<2>::active_cell_iterator &cell, const unsigned int f, const FaceCondition &c) {
        fe_face_values.reinit(cell, f);
        cell->get_dof_indices(dofs);
        for (unsigned int q = 0; q < face_quadrature.size(); ++q)
          {
            TractionPoint p;
            p.x      = fe_face_values.quadrature_point(q);
            p.weight = fe_face_values.JxW(q) * (axisymmetric ? p.x[0] : 1.0);
            p.body   = c.body;
            p.first  = traction_rows.size();
            for (unsigned int i = 0; i < dofs.size(); ++i)
              {
                const unsigned int l = partitioner->global_to_local(dofs[i]);
                const double       n = fe_face_values.shape_value(i, q);
                if (l < n_owned && std::abs(n) > 0.0)
                  {
                    traction_rows.push_back(l);
                    traction_component.push_back(fe.system_to_component_index(i).first);
                    traction_shape.push_back(n);
                  }
              }
            p.last = traction_rows.size();
            traction_points.push_back(p);
          }
      });
    std::set<unsigned int> fixed_set = faces.fixed;
    // Axis nodes in r-z: u_r = 0.
    if (axisymmetric)
      for (unsigned int l = 0; l < n_owned; ++l)
        if (component[l] == 0 && std::abs(support_point[l][0]) < 1e-10 * scale)
          fixed_set.insert(l);
    constrained.assign(fixed_set.begin(), fixed_set.end());
    wall_dofs.clear();
    for (const auto &[l, c] : faces.walls)
      if (!fixed_set.count(l))
        wall_dofs.push_back(WallDof{l, c->body, c->side, c->position});
  }

  void ExplicitElastodynamics::set_traction(const unsigned int body,
                                            std::shared_ptr<Function<2>> traction)
  {
    AssertThrow(body < n_bodies && traction && traction->n_components == 2,
                ExcMessage("a traction needs a body index and a 2-component function"));
    tractions[body] = traction;
  }

  std::vector<unsigned int> ExplicitElastodynamics::dof_bodies() const
  {
    // The body of a DoF: the material id of a cell holding it.
    std::vector<unsigned int>            body(n_local, 0);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        {
          cell->get_dof_indices(dofs);
          for (const auto g : dofs)
            body[partitioner->global_to_local(g)] = cell->material_id();
        }
    return body;
  }

  void ExplicitElastodynamics::set_initial_velocity(
    const std::function<Vector2(const Point<2> &, unsigned int)> &v)
  {
    const std::vector<unsigned int> body = dof_bodies();
    for (unsigned int l = 0; l < n_owned; ++l)
      velocity.local_element(l) = v(support_point[l], body[l])[component[l]];
    for (const unsigned int l : constrained)
      velocity.local_element(l) = 0.0;
    refresh_coupled_values();
  }

  void ExplicitElastodynamics::set_displacement(const std::function<Vector2(const Point<2> &)> &u)
  {
    for (unsigned int l = 0; l < n_owned; ++l)
      displacement.local_element(l) = u(support_point[l])[component[l]];
    displacement.update_ghost_values();
    refresh_coupled_values();
  }

  TimeStep ExplicitElastodynamics::stable_time_step() const
  {
    double   dt = std::numeric_limits<double>::max(), h_at = 0, c_at = 0;
    Point<2> where;
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const Material &m = materials[cell->material_id()];
          const double    c = m.elastic.longitudinal_speed(m.density);
          double longest = 0.0;
          for (const auto f : cell->face_indices())
            longest = std::max(longest, cell->face(f)->measure());
          // The smallest vertex distance, or the height area / longest edge of a skewed cell;
          // Q2 nodes are h/2 apart and its lumped mass is stiffer still (calibrated against
          // the power-iteration bound in tests/fem/elastodynamics_test.cc).
          const double h = std::min(cell->minimum_vertex_distance(), cell->measure() / longest) /
                           (parameters.degree == 1 ? 1.0 : q2_length_factor);
          if (h / c < dt)
            {
              dt    = h / c;
              h_at  = h;
              c_at  = c;
              where = cell->center();
            }
        }
    const auto min = Utilities::MPI::min_max_avg(dt, communicator);
    // The rank holding the minimum describes it.
    const unsigned int holder = Utilities::MPI::min(
      dt == min.min ? Utilities::MPI::this_mpi_process(communicator) : 1u << 30, communicator);
    double info[4] = {h_at, c_at, where[0], where[1]};
    if (Utilities::MPI::n_mpi_processes(communicator) > 1)
      MPI_Bcast(info, 4, MPI_DOUBLE, holder, communicator);
    std::ostringstream reason;
    reason << "FEM CFL " << parameters.cfl << " x h_min " << info[0] << " m / c_L " << info[1]
           << " m/s (cell at " << info[2] << ", " << info[3] << ")";
    return {parameters.cfl * min.min, reason.str()};
  }

  void ExplicitElastodynamics::apply_stiffness(const double *u, double *result) const
  {
    // Rows are independent: threads share them in fixed blocks (each row's sum runs in its
    // sorted column order, so K u is the same for any number of threads and ranks).
    base::for_each_block(n_owned, 2048, [&](const std::size_t begin, const std::size_t end) {
      multiply_rows(row_start.data(), column.data(), value.data(), begin, end, u, result);
    });
  }

  void ExplicitElastodynamics::layout_sums()
  {
    // The sums of many terms as folds (base/folded_sum.h: the same bits on any partition),
    // FoldGrid::n_folds numbers a component; the probes' values have one term each.
    constexpr unsigned int f = base::FoldGrid::n_folds;
    sums.clear();
    slots.kinetic        = sums.add("kinetic energy at t_n (x 2), folds", f);
    slots.strain         = sums.add("strain energy u.Ku (x 2), folds", f);
    slots.external_power = sums.add("power of the tractions, folds", f);
    slots.contact_loss   = sums.add("work of the rigid walls in this step, folds", f);
    slots.wall_force     = sums.add("rigid-wall force per body, folds", f * n_bodies);
    slots.probes         = sums.add("probe u_x, u_y, v_x, v_y", 4 * probes.size());
    slots.momentum       = sums.add("momentum at t_n, folds", 2 * f);
    slots.momentum_scale = sums.add("sum of m |v| per component, folds", f);
    slots.external_force = sums.add("traction force, folds", 2 * f);
    slots.reaction       = sums.add("force of the constraints and walls, folds", 2 * f);
    slots.coupling_power = sums.add("power of the point forces, folds", f);
    slots.coupling_force = sums.add("point force, folds", 2 * f);
  }

  void ExplicitElastodynamics::put(const base::SumReduction::Slot &slot, const unsigned int k,
                                   const base::FoldedSum<> &sum)
  {
    for (unsigned int j = 0; j < base::FoldGrid::n_folds; ++j)
      sums.local(slot, k * base::FoldGrid::n_folds + j) = sum.fold[j];
  }

  double ExplicitElastodynamics::summed(const base::SumReduction::Slot &slot, const unsigned int k) const
  {
    base::FoldedSum<> sum;
    for (unsigned int j = 0; j < base::FoldGrid::n_folds; ++j)
      sum.fold[j] = sums.global(slot, k * base::FoldGrid::n_folds + j);
    return sum.value();
  }

  ExplicitElastodynamics::DofTerms ExplicitElastodynamics::dof_terms(const unsigned int r, const double vn) const
  {
    // external_force holds the point force too (kick()).
    const double traction = external_force[r] - point_force[r];
    return {{mass[r] * vn * vn, displacement.local_element(r) * stiffness_times_u[r], mass[r] * vn,
             traction * vn, point_force[r] * vn, traction, point_force[r], 0.0, 0.0, 0.0}};
  }

  void ExplicitElastodynamics::TermBounds::include(const DofTerms &t)
  {
    for (unsigned int k = 0; k < n_terms; ++k)
      bound[k] = std::max(bound[k], std::abs(t.value[k]));
  }

  void ExplicitElastodynamics::compute_forces(const double t)
  {
    // Internal force K u^n (the external force cleared in the same pass over the rows).
    const double *u = displacement.begin();
    displacement.update_ghost_values();
    base::for_each_block(n_owned, 2048, [&](const std::size_t begin, const std::size_t end) {
      multiply_rows(row_start.data(), column.data(), value.data(), begin, end, u,
                    stiffness_times_u.data());
      std::fill(external_force.begin() + begin, external_force.begin() + end, 0.0);
    });

    // External force f(t_n) from the tractions.
    dealii::Vector<double> &traction_value = traction_buffer;
    for (const auto &p : traction_points)
      if (tractions[p.body])
        {
          tractions[p.body]->set_time(t);
          tractions[p.body]->vector_value(p.x, traction_value);
          for (unsigned int k = p.first; k < p.last; ++k)
            external_force[traction_rows[k]] +=
              p.weight * traction_shape[k] * traction_value[traction_component[k]];
        }
  }

  void ExplicitElastodynamics::kick(const double h)
  {
    // v^{n+1/2} = v^{n-1/2} + h a^n, with damping; the coupling forces (a point-force scatter,
    // e.g. SPH on interface particles) act with the tractions. In the same pass, the largest
    // terms of the step's sums (drift_and_sum(): v^n from v^{n-1/2} and v^{n+1/2}), the bounds
    // of their fold grids; the constraints add theirs.
    const double alpha = parameters.mass_damping;
    const double keep = (1.0 - 0.5 * alpha * h) / (1.0 + 0.5 * alpha * h), gain = h / (1.0 + 0.5 * alpha * h);
    const double  weight = last_dt / (2.0 * h);
    double *      v      = velocity.begin();
    const double *u      = displacement.begin();
    // One DoF (and its terms' bounds).
    auto kick_dof = [&](const std::size_t r, TermBounds &b) {
      external_force[r] += point_force[r];
      const double v_old   = v[r];
      previous_velocity[r] = v_old;
      v[r] = keep * v_old + gain * (external_force[r] - stiffness_times_u[r]) * inverse_mass[r];
      const double vn = v_old + weight * (v[r] - v_old);
      b.bound[kinetic_term]  = std::max(b.bound[kinetic_term], mass[r] * vn * vn);
      b.bound[momentum_term] = std::max(b.bound[momentum_term], std::abs(mass[r] * vn));
      b.bound[strain_term]   = std::max(b.bound[strain_term], std::abs(u[r] * stiffness_times_u[r]));
      if (external_force[r] != 0.0 || point_force[r] != 0.0)
        b.include(dof_terms(r, vn));
    };
    bounds = base::blocked_reduce(
      n_owned, 4096, TermBounds(),
      [&](const std::size_t begin, const std::size_t end, TermBounds &b) {
        std::size_t r = begin;
        if constexpr (base::have_pack2)
          {
            // Two DoFs at a time, each lane as kick_dof() computes it.
            using base::Pack2;
            Pack2 kinetic(0.0), momentum(0.0), strain(0.0);
            for (; r + 1 < end; r += 2)
              {
                const Pack2 point = base::load_pair(&point_force[r]);
                const Pack2 force = base::load_pair(&external_force[r]) + point;
                base::store_pair(&external_force[r], force);
                const Pack2 v_old = base::load_pair(v + r);
                base::store_pair(&previous_velocity[r], v_old);
                const Pack2 ku    = base::load_pair(&stiffness_times_u[r]);
                const Pack2 v_new = keep * v_old + gain * (force - ku) * base::load_pair(&inverse_mass[r]);
                base::store_pair(v + r, v_new);
                const Pack2 vn = v_old + weight * (v_new - v_old);
                const Pack2 mv = base::load_pair(&mass[r]) * vn;
                kinetic        = base::max_of(kinetic, mv * vn);
                momentum       = base::max_of(momentum, base::abs_of(mv));
                strain         = base::max_of(strain, base::abs_of(base::load_pair(u + r) * ku));
                if (base::any_nonzero(force) || base::any_nonzero(point))
                  for (unsigned int l = 0; l < 2; ++l)
                    if (external_force[r + l] != 0.0 || point_force[r + l] != 0.0)
                      b.include(dof_terms(r + l, base::lane(vn, l)));
              }
            for (unsigned int l = 0; l < 2; ++l)
              {
                b.bound[kinetic_term]  = std::max(b.bound[kinetic_term], base::lane(kinetic, l));
                b.bound[momentum_term] = std::max(b.bound[momentum_term], base::lane(momentum, l));
                b.bound[strain_term]   = std::max(b.bound[strain_term], base::lane(strain, l));
              }
          }
        for (; r < end; ++r)
          kick_dof(r, b);
      },
      [](TermBounds &total, const TermBounds &b) {
        for (unsigned int k = 0; k < n_terms; ++k)
          total.bound[k] = std::max(total.bound[k], b.bound[k]);
      });
  }

  void ExplicitElastodynamics::enforce_constraints(const double dt, const double h, const bool first)
  {
    const double *u = displacement.begin();
    double *      v = velocity.begin();
    // The constraints' terms wait for the grids (drift_and_sum()); their bounds join the kick's.
    constraint_terms.clear();
    auto add = [&](const Term term, const unsigned int k, const double x) {
      constraint_terms.push_back({term, k, x});
      bounds.bound[term] = std::max(bounds.bound[term], std::abs(x));
    };
    // Constraint reactions: the impulse that keeps constrained components at rest.
    for (const unsigned int r : constrained)
      {
        add(reaction_term, component[r], -mass[r] * v[r] / h);
        v[r] = previous_velocity[r] = 0.0;
      }

    // Rigid walls: a node that would cross its wall stops on it.
    const double weight = last_dt / (2.0 * h);
    for (const auto &w : wall_dofs)
      {
        const double x_new = support_point[w.local][component[w.local]] + u[w.local] + dt * v[w.local];
        if ((x_new - w.plane) * w.side > 0.0)
          {
            const double v_stop = (w.plane - support_point[w.local][component[w.local]] - u[w.local]) / dt;
            // The wall's impulse m (v_stop - v) acts at t_n; its work is impulse times
            // v^n = (v^{n-1/2} + v_stop) / 2 (v^0 on the first step), as for a nodal force.
            const double m       = mass[w.local];
            const double impulse = m * (v_stop - v[w.local]);
            const double vn      = first ? previous_velocity[w.local] :
                                           0.5 * (previous_velocity[w.local] + v_stop);
            add(contact_term, 0, -impulse * vn);
            add(wall_term, w.body, -w.side * impulse / dt);
            add(reaction_term, component[w.local], impulse / h);
            v[w.local] = v_stop;
            const double p = previous_velocity[w.local];
            bounds.include(dof_terms(w.local, p + weight * (v_stop - p)));
          }
      }
  }

  void ExplicitElastodynamics::drift_and_sum(const double dt, const double h)
  {
    double *     u = displacement.begin();
    const double *v = velocity.begin();
    // Energies and momentum at t_n with v^n = v^{n-1/2} + (dt_{n-1} / 2) a^n (v^0 on the first
    // step; the mean of the two half-step velocities for constant steps).
    const double weight = last_dt / (2.0 * h);
    // The gauges (probes) at t_n, before u moves on.
    for (unsigned int k = 0; k < probes.size(); ++k)
      if (probes[k].owned)
        for (unsigned int d = 0; d < 2; ++d)
          {
            const unsigned int r = probes[k].local[d];
            sums.local(slots.probes, 4 * k + d) = u[r];
            sums.local(slots.probes, 4 * k + 2 + d) =
              previous_velocity[r] + weight * (v[r] - previous_velocity[r]);
          }
    // The grids of the sums: the largest term of every rank (twice, for the room a term
    // computed again may need), and the number of DoFs.
    if (Utilities::MPI::n_mpi_processes(communicator) > 1)
      MPI_Allreduce(MPI_IN_PLACE, bounds.bound.data(), n_terms, MPI_DOUBLE, MPI_MAX, communicator);
    std::array<base::FoldGrid, n_terms> grid;
    for (unsigned int k = 0; k < n_terms; ++k)
      grid[k] = base::FoldGrid(2.0 * bounds.bound[k], static_cast<double>(dof_handler.n_dofs()));

    // The sums as folds (the same bits for any number of threads and ranks), and in the same
    // pass u^{n+1} = u^n + dt v^{n+1/2}.
    struct Sums
    {
      base::FoldedSum<> kinetic, strain, power, coupling_power, momentum_scale;
      base::FoldedSum<> momentum[2], external[2], coupling[2];
    };
    // One DoF's terms; the sparse ones (tractions, point forces) only where there are any.
    // The terms as kick() bounded them.
    auto add_sparse = [&](const std::size_t r, const double vn, Sums &b) {
      if (external_force[r] == 0.0 && point_force[r] == 0.0)
        return; // every term is 0
      const DofTerms t = dof_terms(r, vn);
      b.power.add(grid[power_term], t.value[power_term]);
      b.coupling_power.add(grid[coupling_power_term], t.value[coupling_power_term]);
      b.external[component[r]].add(grid[force_term], t.value[force_term]);
      b.coupling[component[r]].add(grid[coupling_force_term], t.value[coupling_force_term]);
    };
    const base::FoldGrid &kinetic = grid[kinetic_term], &strain = grid[strain_term],
                         &momentum = grid[momentum_term];
    Sums s = base::blocked_reduce(
      n_owned, 4096, Sums(),
      [&](const std::size_t begin, const std::size_t end, Sums &b) {
        std::size_t r = begin;
        if constexpr (base::have_pack2)
          {
            // Two DoFs at a time: the same terms lane by lane, and the folds are exact sums.
            using base::Pack2;
            // momentum_xy: lane 0 x, lane 1 y; momentum_pair[d]: both lanes d (or 0).
            base::FoldedSum<Pack2> kinetic_pair, strain_pair, scale_pair, momentum_xy, momentum_pair[2];
            for (; r + 1 < end; r += 2)
              {
                const Pack2 prev = base::load_pair(&previous_velocity[r]), v_half = base::load_pair(v + r);
                const Pack2 vn = prev + weight * (v_half - prev);
                const Pack2 mv = base::load_pair(&mass[r]) * vn;
                kinetic_pair.add(kinetic, mv * vn);
                const Pack2 u_n = base::load_pair(u + r);
                strain_pair.add(strain, u_n * base::load_pair(&stiffness_times_u[r]));
                if (component[r] == 0 && component[r + 1] == 1) // a node's x and y (as a rule)
                  momentum_xy.add(momentum, mv);
                else
                  {
                    const Pack2 y = base::from_lanes<Pack2>(component[r], component[r + 1]); // 0: x, 1: y
                    momentum_pair[0].add(momentum, base::select_greater(y, 0.5, 0.0, mv));
                    momentum_pair[1].add(momentum, base::select_greater(y, 0.5, mv, 0.0));
                  }
                scale_pair.add(momentum, base::abs_of(mv));
                if (base::any_nonzero(base::load_pair(&external_force[r])) ||
                    base::any_nonzero(base::load_pair(&point_force[r])))
                  {
                    add_sparse(r, base::lane(vn, 0), b);
                    add_sparse(r + 1, base::lane(vn, 1), b);
                  }
                base::store_pair(u + r, u_n + dt * v_half);
              }
            b.kinetic += base::fold_lanes(kinetic_pair);
            b.strain += base::fold_lanes(strain_pair);
            b.momentum_scale += base::fold_lanes(scale_pair);
            for (unsigned int d = 0; d < 2; ++d)
              {
                b.momentum[d] += base::fold_lanes(momentum_pair[d]);
                base::FoldedSum<> lane_d;
                for (unsigned int k = 0; k < base::FoldGrid::n_folds; ++k)
                  lane_d.fold[k] = base::lane(momentum_xy.fold[k], d);
                b.momentum[d] += lane_d;
              }
          }
        for (; r < end; ++r)
          {
            const double vn = previous_velocity[r] + weight * (v[r] - previous_velocity[r]);
            const double mv = mass[r] * vn;
            b.kinetic.add(kinetic, mv * vn);
            b.strain.add(strain, u[r] * stiffness_times_u[r]);
            b.momentum[component[r]].add(momentum, mv);
            b.momentum_scale.add(momentum, std::abs(mv)); // |m v| per component
            add_sparse(r, vn, b);
            u[r] += dt * v[r];
          }
      },
      [](Sums &total, const Sums &b) {
        total.kinetic += b.kinetic;
        total.strain += b.strain;
        total.power += b.power;
        total.coupling_power += b.coupling_power;
        total.momentum_scale += b.momentum_scale;
        for (unsigned int d = 0; d < 2; ++d)
          {
            total.momentum[d] += b.momentum[d];
            total.external[d] += b.external[d];
            total.coupling[d] += b.coupling[d];
          }
      });
    // The constraints' and walls' terms.
    base::FoldedSum<>              reaction[2], contact;
    std::vector<base::FoldedSum<>> wall(n_bodies);
    for (const auto &c : constraint_terms)
      (c.term == reaction_term ? reaction[c.index] : c.term == contact_term ? contact : wall[c.index])
        .add(grid[c.term], c.value);
    for (unsigned int d = 0; d < 2; ++d)
      {
        put(slots.momentum, d, s.momentum[d]);
        put(slots.external_force, d, s.external[d]);
        put(slots.coupling_force, d, s.coupling[d]);
        put(slots.reaction, d, reaction[d]);
      }
    for (unsigned int b = 0; b < n_bodies; ++b)
      put(slots.wall_force, b, wall[b]);
    put(slots.contact_loss, 0, contact);
    put(slots.momentum_scale, 0, s.momentum_scale);
    put(slots.coupling_power, 0, s.coupling_power);
    put(slots.kinetic, 0, s.kinetic);
    put(slots.strain, 0, s.strain);
    put(slots.external_power, 0, s.power);
    sums.sum(communicator);
  }

  void ExplicitElastodynamics::update_accounts(const bool first)
  {
    auto vector = [&](const base::SumReduction::Slot &slot) {
      return Vector2({summed(slot, 0), summed(slot, 1)});
    };
    // Impulses up to t_n, trapezoidal over [t_{n-1}, t_n] as the leapfrog applies them.
    const Vector2 f_ext = vector(slots.external_force), f_reaction = vector(slots.reaction);
    const Vector2 f_coupling = vector(slots.coupling_force);
    momenta.momentum = vector(slots.momentum);
    momenta.scale    = summed(slots.momentum_scale);
    if (first)
      momenta.initial = momenta.momentum;
    momenta.external += 0.5 * last_dt * (previous_external_force + f_ext);
    momenta.reactions += 0.5 * last_dt * (previous_reaction + f_reaction);
    momenta.coupling += 0.5 * last_dt * (previous_coupling_force + f_coupling);
    previous_coupling_force = f_coupling;
    previous_external_force = f_ext;
    previous_reaction       = f_reaction;

    // (kinetic and strain are sums of twice the energies)
    const double kinetic        = summed(slots.kinetic);
    const double external_power = summed(slots.external_power);
    const double damping_power  = parameters.mass_damping * kinetic;
    const double coupling_power = summed(slots.coupling_power);
    energies.kinetic = 0.5 * kinetic;
    energies.strain  = 0.5 * summed(slots.strain);
    if (first)
      energies.initial_total = energies.kinetic + energies.strain;
    else
      {
        // Trapezoidal sums of the external and damping power over [t_{n-1}, t_n].
        energies.external_work += 0.5 * last_dt * (previous_external_power + external_power);
        energies.damping_loss += 0.5 * last_dt * (previous_damping_power + damping_power);
        energies.coupling_work += 0.5 * last_dt * (previous_coupling_power + coupling_power);
      }
    energies.contact_loss += summed(slots.contact_loss);
    previous_external_power = external_power;
    previous_damping_power  = damping_power;
    previous_coupling_power = coupling_power;
  }

  void ExplicitElastodynamics::step(const double dt)
  {
    const bool first = step_count == 0;
    // The kick of the leapfrog with variable steps, h = (dt_{n-1} + dt_n) / 2 (the first step
    // is a half step from v^0: dt_{-1} = 0).
    const double h = 0.5 * (last_dt + dt);
    compute_forces(current_time);
    kick(h);
    sums.zero();
    enforce_constraints(dt, h, first);
    drift_and_sum(dt, h);
    update_accounts(first);
    last_kick = h;
    last_dt   = dt;
    current_time += dt;
    ++step_count;
    refresh_coupled_values();
  }

  ExplicitElastodynamics::PointInterpolation ExplicitElastodynamics::interpolation_at(const Point<2> &x)
  {
    // The cell around X among this rank's own cells; the rank of lowest number that has one
    // computes the interpolation and sends it to all (the same entries on every rank count
    // but for a point on a face between two ranks' cells, where either cell gives N_a(X) to
    // round-off).
    PointInterpolation point;
    point.x = x;
    std::pair<DoFHandler<2>::active_cell_iterator, Point<2>> found;
    bool                                                     here = false;
    try
      {
        found = GridTools::find_active_cell_around_point(mapping, dof_handler, x);
        here  = found.first != dof_handler.end() && found.first.state() == IteratorState::valid &&
               found.first->is_locally_owned();
      }
    catch (...)
      {
        here = false;
      }
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(communicator);
    const unsigned int rank    = Utilities::MPI::this_mpi_process(communicator);
    const unsigned int owner   = Utilities::MPI::min(here ? rank : n_ranks, communicator);
    if (owner == n_ranks)
      {
        std::ostringstream s;
        s << "the point (" << x << ") lies in no finite element";
        throw std::runtime_error(s.str());
      }
    // body, then per entry: global DoF, component, N_a, grad N_a.
    std::vector<double> packed;
    if (rank == owner)
      {
        const auto &cell = found.first;
        packed.push_back(cell->material_id());
        FEValues<2> fe_values(mapping, fe, Quadrature<2>(GeometryInfo<2>::project_to_unit_cell(found.second)),
                              update_values | update_gradients);
        fe_values.reinit(cell);
        std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
        cell->get_dof_indices(dofs);
        for (unsigned int i = 0; i < dofs.size(); ++i)
          {
            const double value = fe_values.shape_value(i, 0);
            const auto   grad  = fe_values.shape_grad(i, 0);
            if (value == 0.0 && grad.norm() == 0.0)
              continue;
            packed.insert(packed.end(), {static_cast<double>(dofs[i]),
                                         static_cast<double>(fe.system_to_component_index(i).first),
                                         value, grad[0], grad[1]});
          }
      }
    if (n_ranks > 1)
      packed = Utilities::MPI::broadcast(communicator, packed, owner);
    point.body = static_cast<unsigned int>(packed[0]);
    bool added = false;
    for (std::size_t k = 1; k + 4 < packed.size(); k += 5)
      {
        const auto global = static_cast<types::global_dof_index>(packed[k]);
        auto       slot   = coupled_slot.find(global);
        if (slot == coupled_slot.end())
          {
            slot = coupled_slot.emplace(global, static_cast<unsigned int>(coupled_dofs.size())).first;
            coupled_dofs.push_back(global);
            coupled_local.push_back(partitioner->in_local_range(global) ?
                                      static_cast<int>(partitioner->global_to_local(global)) :
                                      -1);
            added = true;
          }
        point.dofs.push_back(slot->second);
        point.components.push_back(static_cast<unsigned char>(packed[k + 1]));
        point.values.push_back(packed[k + 2]);
        point.gradients.push_back(Tensor<1, 2>({packed[k + 3], packed[k + 4]}));
      }
    if (added)
      refresh_coupled_values();
    return point;
  }

  void ExplicitElastodynamics::refresh_coupled_values()
  {
    // Every coupled DoF's u^{n+1} and predicted v^{n+1} from its owner, zeros elsewhere: the
    // sum over the ranks is exact.
    const std::size_t n = coupled_dofs.size();
    if (n == 0)
      return;
    const double        f = last_kick > 0.0 ? 0.5 * last_dt / last_kick : 0.0;
    std::vector<double> values(2 * n, 0.0);
    for (std::size_t k = 0; k < n; ++k)
      if (coupled_local[k] >= 0)
        {
          const unsigned int r    = static_cast<unsigned int>(coupled_local[k]);
          const double       half = velocity.local_element(r);
          values[k]               = displacement.local_element(r);
          values[n + k]           = half + f * (half - previous_velocity[r]);
        }
    if (Utilities::MPI::n_mpi_processes(communicator) > 1)
      MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_SUM,
                    communicator);
    coupled_u.assign(values.begin(), values.begin() + n);
    coupled_v.assign(values.begin() + n, values.end());
  }

  ExplicitElastodynamics::Vector2
  ExplicitElastodynamics::displacement_at(const PointInterpolation &point) const
  {
    Vector2 u;
    for (unsigned int k = 0; k < point.dofs.size(); ++k)
      u[point.components[k]] += point.values[k] * coupled_u[point.dofs[k]];
    return u;
  }

  ExplicitElastodynamics::Vector2
  ExplicitElastodynamics::predicted_velocity_at(const PointInterpolation &point) const
  {
    Vector2 v;
    for (unsigned int k = 0; k < point.dofs.size(); ++k)
      v[point.components[k]] += point.values[k] * coupled_v[point.dofs[k]];
    return v;
  }

  materials::PlaneComponents ExplicitElastodynamics::strain_at(const PointInterpolation &point) const
  {
    const bool                 axisymmetric = parameters.geometry == Geometry::axisymmetric;
    materials::PlaneComponents e{{0, 0, 0, 0}};
    for (unsigned int k = 0; k < point.dofs.size(); ++k)
      {
        const auto s = shape_strain(point.components[k], point.values[k], point.gradients[k],
                                    std::max(point.x[0], 1e-300), axisymmetric);
        const double u = coupled_u[point.dofs[k]];
        for (unsigned int c = 0; c < 4; ++c)
          e[c] += u * s[c];
      }
    return e;
  }

  void ExplicitElastodynamics::add_point_force(const PointInterpolation &point, const Vector2 &f)
  {
    // Every rank adds the same forces in the same order; each keeps its own DoFs' share.
    for (unsigned int k = 0; k < point.dofs.size(); ++k)
      if (const int r = coupled_local[point.dofs[k]]; r >= 0)
        point_force[r] += point.values[k] * f[point.components[k]];
  }

  void ExplicitElastodynamics::clear_point_forces()
  {
    std::fill(point_force.begin(), point_force.end(), 0.0);
  }

  unsigned int ExplicitElastodynamics::add_probe(const Point<2> &x)
  {
    AssertThrow(step_count == 0, ExcMessage("probes are added before the first step"));
    double       best = std::numeric_limits<double>::max();
    unsigned int at   = 0;
    for (unsigned int l = 0; l < n_owned; ++l)
      if (component[l] == 0 && support_point[l].distance(x) < best)
        {
          best = support_point[l].distance(x);
          at   = l;
        }
    const double       global_best = Utilities::MPI::min(best, communicator);
    const unsigned int rank        = Utilities::MPI::this_mpi_process(communicator);
    const unsigned int owner =
      Utilities::MPI::min(best == global_best ? rank : 1u << 30, communicator);
    Probe p;
    p.owned = rank == owner;
    if (p.owned)
      {
        p.local[0] = at;
        p.local[1] = n_owned;
        // The y-component DoF at the same support point.
        for (unsigned int l = 0; l < n_owned; ++l)
          if (component[l] == 1 && support_point[l].distance(support_point[at]) < 1e-14 * (1 + best))
            p.local[1] = l;
        AssertThrow(p.local[1] < n_owned, ExcMessage("probe node has no y DoF on its rank"));
      }
    double xy[2] = {p.owned ? support_point[at][0] : 0.0, p.owned ? support_point[at][1] : 0.0};
    MPI_Allreduce(MPI_IN_PLACE, xy, 2, MPI_DOUBLE, MPI_SUM, communicator);
    p.x = Point<2>(xy[0], xy[1]);
    probes.push_back(p);
    layout_sums();
    return probes.size() - 1;
  }

  ExplicitElastodynamics::Vector2 ExplicitElastodynamics::probe_displacement(const unsigned int k) const
  {
    Vector2 u;
    u[0] = sums.global(slots.probes, 4 * k);
    u[1] = sums.global(slots.probes, 4 * k + 1);
    return u;
  }

  ExplicitElastodynamics::Vector2 ExplicitElastodynamics::probe_velocity(const unsigned int k) const
  {
    Vector2 v;
    v[0] = sums.global(slots.probes, 4 * k + 2);
    v[1] = sums.global(slots.probes, 4 * k + 3);
    return v;
  }

  Point<2> ExplicitElastodynamics::probe_position(const unsigned int k) const
  {
    return probes.at(k).x;
  }

  double ExplicitElastodynamics::wall_force(const unsigned int body) const
  {
    AssertThrow(body < n_bodies, ExcIndexRange(body, 0, n_bodies));
    return summed(slots.wall_force, body);
  }

  types::global_dof_index ExplicitElastodynamics::n_dofs() const
  {
    return dof_handler.n_dofs();
  }

  unsigned int ExplicitElastodynamics::n_cells() const
  {
    return triangulation.n_global_active_cells();
  }

  unsigned int ExplicitElastodynamics::n_ranks() const
  {
    return Utilities::MPI::n_mpi_processes(communicator);
  }

  std::vector<ExplicitElastodynamics::NodalValue> ExplicitElastodynamics::internal_force()
  {
    displacement.update_ghost_values();
    apply_stiffness(displacement.begin(), stiffness_times_u.data());
    std::vector<NodalValue> out(n_owned);
    for (unsigned int r = 0; r < n_owned; ++r)
      out[r] = {support_point[r], component[r], stiffness_times_u[r]};
    return out;
  }

  std::vector<std::pair<Point<2>, materials::PlaneComponents>>
  ExplicitElastodynamics::quadrature_stresses()
  {
    displacement.update_ghost_values();
    const bool      axisymmetric = parameters.geometry == Geometry::axisymmetric;
    const QGauss<2> quadrature(parameters.degree + 1);
    FEValues<2>     fe_values(mapping, fe, quadrature,
                          update_values | update_gradients | update_quadrature_points);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    std::vector<std::pair<Point<2>, materials::PlaneComponents>> out;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          reinit_independently(fe_values, triangulation, cell);
          cell->get_dof_indices(dofs);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const double               r = fe_values.quadrature_point(q)[0];
              materials::PlaneComponents e{{0, 0, 0, 0}};
              for (unsigned int i = 0; i < dofs.size(); ++i)
                {
                  const double ui = displacement[dofs[i]];
                  const auto   s  = shape_strain(fe.system_to_component_index(i).first,
                                              fe_values.shape_value(i, q),
                                              fe_values.shape_grad(i, q), r, axisymmetric);
                  for (unsigned int k = 0; k < 4; ++k)
                    e[k] += ui * s[k];
                }
              out.emplace_back(fe_values.quadrature_point(q),
                               materials[cell->material_id()].elastic.stress(e));
            }
        }
    return out;
  }

  std::vector<ExplicitElastodynamics::CellPicture> ExplicitElastodynamics::cell_pictures() const
  {
    const bool            axisymmetric = parameters.geometry == Geometry::axisymmetric;
    // The unit corners in counter-clockwise order, then the centre.
    const std::vector<Point<2>> unit = {Point<2>(0, 0), Point<2>(1, 0), Point<2>(1, 1),
                                        Point<2>(0, 1), Point<2>(0.5, 0.5)};
    FEValues<2> fe_values(mapping, fe, Quadrature<2>(unit),
                          update_values | update_gradients | update_quadrature_points);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    std::vector<CellPicture>             out;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          cell->get_dof_indices(dofs);
          CellPicture picture;
          picture.body = cell->material_id();
          materials::PlaneComponents e{{0, 0, 0, 0}};
          for (unsigned int q = 0; q < 5; ++q)
            {
              Vector2 u, v;
              for (unsigned int i = 0; i < dofs.size(); ++i)
                {
                  const unsigned int c = fe.system_to_component_index(i).first;
                  u[c] += fe_values.shape_value(i, q) * displacement[dofs[i]];
                  v[c] += fe_values.shape_value(i, q) * velocity[dofs[i]];
                  if (q == 4)
                    {
                      const auto s = shape_strain(c, fe_values.shape_value(i, q), fe_values.shape_grad(i, q),
                                                  fe_values.quadrature_point(q)[0], axisymmetric);
                      for (unsigned int k = 0; k < 4; ++k)
                        e[k] += displacement[dofs[i]] * s[k];
                    }
                }
              if (q < 4)
                picture.corners[q] = fe_values.quadrature_point(q) + u;
              else
                picture.velocity = v;
            }
          const Material &m = materials[cell->material_id()];
          picture.stress    = m.elastic.stress(e);
          picture.density   = m.density / (1.0 + e[0] + e[1] + e[3]);
          out.push_back(picture);
        }
    return out;
  }

  double ExplicitElastodynamics::total_mass() const
  {
    double m = 0.0;
    for (const double x : mass)
      m += x;
    return Utilities::MPI::sum(m, communicator) / 2.0; // two components per node
  }

  double ExplicitElastodynamics::max_eigenvalue(const unsigned int n_iterations) const
  {
    VectorType x(partitioner);
    std::vector<double> y(n_owned);
    for (unsigned int r = 0; r < n_owned; ++r)
      x.local_element(r) = std::sin(1.0 + 37.0 * support_point[r][0] + 91.0 * support_point[r][1] +
                                    3.0 * component[r]);
    std::set<unsigned int> fixed(constrained.begin(), constrained.end());
    double lambda = 0.0;
    for (unsigned int it = 0; it < n_iterations; ++it)
      {
        for (const unsigned int r : constrained)
          x.local_element(r) = 0.0;
        x.update_ghost_values();
        apply_stiffness(x.begin(), y.data());
        double num = 0, den = 0, norm = 0;
        for (unsigned int r = 0; r < n_owned; ++r)
          {
            if (fixed.count(r))
              continue;
            num += x.local_element(r) * y[r];
            den += mass[r] * x.local_element(r) * x.local_element(r);
          }
        lambda = Utilities::MPI::sum(num, communicator) / Utilities::MPI::sum(den, communicator);
        for (unsigned int r = 0; r < n_owned; ++r)
          {
            x.local_element(r) = y[r] * inverse_mass[r];
            norm += x.local_element(r) * x.local_element(r);
          }
        norm = std::sqrt(Utilities::MPI::sum(norm, communicator));
        for (unsigned int r = 0; r < n_owned; ++r)
          x.local_element(r) /= norm;
      }
    return lambda;
  }

  std::vector<double *> ExplicitElastodynamics::account_entries()
  {
    std::vector<double *> out = {&last_kick, &current_time, &last_dt};
    for (Vector2 *v : {&momenta.momentum, &momenta.external, &momenta.reactions, &momenta.coupling,
                       &momenta.initial, &previous_external_force, &previous_reaction,
                       &previous_coupling_force})
      for (unsigned int d = 0; d < 2; ++d)
        out.push_back(&(*v)[d]);
    for (double *x : {&momenta.scale, &energies.kinetic, &energies.strain, &energies.external_work,
                      &energies.coupling_work, &energies.damping_loss, &energies.contact_loss,
                      &energies.initial_total, &previous_external_power, &previous_damping_power,
                      &previous_coupling_power})
      out.push_back(x);
    return out;
  }

  void ExplicitElastodynamics::setup_state_order()
  {
    // A DoF's key: its support point, component and body (fem/dof_order.h).
    const std::vector<unsigned int> body = dof_bodies();
    std::vector<DofKey> keys(n_owned);
    for (unsigned int l = 0; l < n_owned; ++l)
      keys[l] = {{support_point[l][0], support_point[l][1], double(component[l]), double(body[l])}};
    state_index = canonical_places(keys, communicator, canonical_order);
  }

  ExplicitElastodynamics::State ExplicitElastodynamics::state() const
  {
    State s;
    s.n_ranks = Utilities::MPI::n_mpi_processes(communicator);
    s.n_steps = step_count;
    for (const double *x : const_cast<ExplicitElastodynamics *>(this)->account_entries())
      s.accounts.push_back(*x);
    for (const auto &[t, name] : snapshot_records)
      {
        s.snapshot_times.push_back(t);
        s.snapshot_files.push_back(name);
      }
    // The owned entries of every rank on rank 0, each at its place (state_index).
    s.canonical        = canonical_order ? 1 : 0;
    const int          n_ranks = s.n_ranks;
    const int          n       = n_owned;
    std::vector<int>   counts(n_ranks), offsets(n_ranks, 0);
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, communicator);
    for (int r = 1; r < n_ranks; ++r)
      offsets[r] = offsets[r - 1] + counts[r - 1];
    const bool                root  = Utilities::MPI::this_mpi_process(communicator) == 0;
    const int                 total = root ? offsets.back() + counts.back() : 0;
    std::vector<unsigned int> places(total);
    MPI_Gatherv(state_index.data(), n, MPI_UNSIGNED, places.data(), counts.data(), offsets.data(),
                MPI_UNSIGNED, 0, communicator);
    auto gather = [&](const double *data, std::vector<double> &out) {
      std::vector<double> received(total);
      MPI_Gatherv(data, n, MPI_DOUBLE, received.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                  communicator);
      out.resize(total);
      for (int k = 0; k < total; ++k)
        out[places[k]] = received[k];
    };
    gather(displacement.begin(), s.displacement);
    gather(velocity.begin(), s.velocity);
    gather(previous_velocity.data(), s.previous_velocity);
    gather(point_force.data(), s.point_force);
    return s;
  }

  void ExplicitElastodynamics::restore(const State &s)
  {
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(communicator);
    if (s.canonical != (canonical_order ? 1u : 0u))
      throw std::runtime_error("the state's DoFs are in another order than this mesh's");
    if (!canonical_order && s.n_ranks != n_ranks)
      throw std::runtime_error("the state was written by " + std::to_string(s.n_ranks) +
                               " MPI rank(s), this run has " + std::to_string(n_ranks) +
                               " (the mesh has coincident DoFs: their order depends on the partition)");
    if (s.displacement.size() != n_dofs() || s.velocity.size() != n_dofs() ||
        s.previous_velocity.size() != n_dofs() || s.point_force.size() != n_dofs())
      throw std::runtime_error("the state has " + std::to_string(s.displacement.size()) +
                               " DoFs, this mesh " + std::to_string(n_dofs()));
    auto entries = account_entries();
    if (s.accounts.size() != entries.size() || s.snapshot_times.size() != s.snapshot_files.size())
      throw std::runtime_error("the state's accounts do not fit this version of the solver");
    for (unsigned int k = 0; k < entries.size(); ++k)
      *entries[k] = s.accounts[k];
    step_count = s.n_steps;
    snapshot_records.clear();
    for (unsigned int k = 0; k < s.snapshot_times.size(); ++k)
      snapshot_records.emplace_back(s.snapshot_times[k], s.snapshot_files[k]);
    for (unsigned int r = 0; r < n_owned; ++r)
      {
        const unsigned int k          = state_index[r];
        displacement.local_element(r) = s.displacement[k];
        velocity.local_element(r)     = s.velocity[k];
        previous_velocity[r]          = s.previous_velocity[k];
        point_force[r]                = s.point_force[k];
      }
    displacement.update_ghost_values();
    refresh_coupled_values();
  }

  ExplicitElastodynamics::StateProblem ExplicitElastodynamics::check_state() const
  {
    StateProblem problem;
    const double *    u    = displacement.begin(), *v = velocity.begin();
    const std::size_t none = std::numeric_limits<std::size_t>::max();
    auto first_of = [](std::size_t &total, const std::size_t &block) { total = std::min(total, block); };
    // The first node with a non-finite value, and else the first inverted cell (blocked
    // searches: the same answer for any number of threads).
    const std::size_t bad_row = base::blocked_reduce(
      n_owned, 4096, none,
      [&](const std::size_t begin, const std::size_t end, std::size_t &first) {
        for (std::size_t r = begin; r < end && first == none; ++r)
          if (!std::isfinite(u[r]) || !std::isfinite(v[r]))
            first = r;
      },
      first_of);
    if (bad_row != none)
      {
        const unsigned int r = bad_row;
        problem.quantity     = std::string("has a non-finite ") +
                           (std::isfinite(u[r]) ? "velocity" : "displacement") + " (NaN or Inf)";
        problem.what = "node";
        problem.x    = support_point[r];
        for (const auto &g : guard_cells)
          if (std::find(g.dofs.begin(), g.dofs.end(), r) != g.dofs.end())
            {
              problem.body = g.body;
              break;
            }
      }
    else
      {
        displacement.update_ghost_values();
        const double *u_local = displacement.begin(); // owned, then ghost entries
        auto deformed = [&](const GuardCell &g) {
          std::array<Point<2>, 4> x;
          for (unsigned int k = 0; k < 4; ++k)
            for (unsigned int c = 0; c < 2; ++c)
              x[k][c] = g.corners[2 * k + c] + u_local[g.dofs[2 * k + c]];
          return x;
        };
        // The smallest corner Jacobian, signed so that the undeformed cell's is positive.
        auto worst_jacobian = [&](const GuardCell &g, const std::array<Point<2>, 4> &x) {
          const double sign  = g.orientation < 0.0 ? -1.0 : 1.0;
          double       worst = std::numeric_limits<double>::max();
          for (unsigned int k = 0; k < 4; ++k)
            {
              const Point<2> &a = x[k], &b = x[(k + 1) % 4], &p = x[(k + 3) % 4];
              worst = std::min(worst, sign * ((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])));
            }
          return worst;
        };
        const std::size_t bad_cell = base::blocked_reduce(
          guard_cells.size(), 2048, none,
          [&](const std::size_t begin, const std::size_t end, std::size_t &first) {
            for (std::size_t c = begin; c < end && first == none; ++c)
              if (!(worst_jacobian(guard_cells[c], deformed(guard_cells[c])) > 0.0))
                first = c;
          },
          first_of);
        if (bad_cell != none)
          {
            const GuardCell &g     = guard_cells[bad_cell];
            const auto       x     = deformed(g);
            const double     worst = worst_jacobian(g, x);
            std::ostringstream what;
            what << "is inverted (its deformed corner Jacobian is " << std::setprecision(3)
                 << 100.0 * worst / std::abs(g.orientation) << " % of the undeformed)";
            problem.quantity = what.str();
            problem.what     = "cell " + std::to_string(g.index);
            problem.x        = Point<2>(0.25 * (x[0][0] + x[1][0] + x[2][0] + x[3][0]),
                                 0.25 * (x[0][1] + x[1][1] + x[2][1] + x[3][1]));
            problem.body     = g.body;
          }
      }
    // The lowest rank with a problem reports it on every rank.
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(communicator);
    if (n_ranks > 1)
      {
        const unsigned int mine = problem.quantity.empty() ? n_ranks : Utilities::MPI::this_mpi_process(communicator);
        const unsigned int first = Utilities::MPI::min(mine, communicator);
        if (first < n_ranks)
          {
            std::vector<double> numbers = {problem.x[0], problem.x[1], double(problem.body)};
            problem.quantity = Utilities::MPI::broadcast(communicator, problem.quantity, first);
            problem.what     = Utilities::MPI::broadcast(communicator, problem.what, first);
            numbers          = Utilities::MPI::broadcast(communicator, numbers, first);
            problem.x        = Point<2>(numbers[0], numbers[1]);
            problem.body     = static_cast<unsigned int>(numbers[2]);
          }
      }
    return problem;
  }

  std::string ExplicitElastodynamics::write_snapshot(const std::string &directory,
                                              const std::string &base_name)
  {
    displacement.update_ghost_values();
    VectorType v(partitioner);
    for (unsigned int r = 0; r < n_owned; ++r)
      v.local_element(r) = velocity.local_element(r);
    v.update_ghost_values();

    const std::vector<DataComponentInterpretation::DataComponentInterpretation> vector_field(
      2, DataComponentInterpretation::component_is_part_of_vector);
    StressPostprocessor stress(materials, parameters.geometry == Geometry::axisymmetric);
    DataOut<2>          data_out;
    data_out.attach_dof_handler(dof_handler);
    data_out.add_data_vector(displacement, std::vector<std::string>(2, "displacement"),
                             DataOut<2>::type_dof_data, vector_field);
    data_out.add_data_vector(v, std::vector<std::string>(2, "velocity"), DataOut<2>::type_dof_data,
                             vector_field);
    data_out.add_data_vector(displacement, stress);
    dealii::Vector<float> body(triangulation.n_active_cells());
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        body[cell->active_cell_index()] = cell->material_id();
    data_out.add_data_vector(body, "body");
    data_out.build_patches(mapping, parameters.degree);
    DataOutBase::VtkFlags flags;
    flags.compression_level = DataOutBase::VtkFlags::ZlibCompressionLevel::best_speed;
    data_out.set_flags(flags);
    std::string name;
    try
      {
        name = data_out.write_vtu_with_pvtu_record(directory + "/", base_name,
                                                   snapshot_records.size(), communicator, 5, 1);
      }
    catch (const std::exception &e)
      {
        std::string reason = std::string(e.what()).substr(0, 200);
        std::replace(reason.begin(), reason.end(), '\n', ' ');
        throw base::OutputError("cannot write the snapshot " + base_name + " " +
                                std::to_string(snapshot_records.size()) + " in " + directory +
                                " (" + reason + ")");
      }
    snapshot_records.emplace_back(current_time, name);
    if (Utilities::MPI::this_mpi_process(communicator) == 0)
      {
        std::ostringstream pvd;
        DataOutBase::write_pvd_record(pvd, snapshot_records);
        base::write_file_atomically(directory + "/" + base_name + ".pvd", pvd.str());
      }
    return name;
  }
} // namespace sphfem::fem
