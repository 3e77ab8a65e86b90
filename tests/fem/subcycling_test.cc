// Subcycling in the FE solid (fem/solid.h, `FEM/Subcycles`): a graded elastic block whose few
// smallest elements take substeps (r-RESPA) moves as the block that takes their step
// everywhere: the same motion to a fraction of a percent, momentum to round-off, the energy
// account closed; with a fraction of the element updates. A state taken between subcycled
// steps continues bit for bit.
#include <fem/solid.h>

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include "../bit_pattern.h"
#include "elastic_steel.h"

#include <cmath>

using namespace sphfem;
using namespace sphfem::fem;

namespace
{
  /// A 4 mm square steel block (plane strain), graded from its lower-left corner (20 um
  /// elements there, 40 % larger a column and a row: about 13 x 13 elements),
  /// free, in the first mode of a shear-free breathing motion v = v0 (sin(pi x / L), sin(pi y
  /// / L)), elastic.
  std::unique_ptr<ExplicitSolid> graded_block(const unsigned int max_subcycles)
  {
    BodyMesh block;
    block.lower        = {{0.0, 0.0}};
    block.upper        = {{4e-3, 4e-3}};
    block.element_size = 20e-6;
    block.grading      = {{1.4, 1.4}};
    const solid::Material steel = testing_support::elastic_steel();
    SolidParameters       p;
    p.max_subcycles = max_subcycles;
    auto solid      = std::make_unique<ExplicitSolid>(MPI_COMM_WORLD, std::vector<BodyMesh>{block},
                                                 std::vector<solid::Material>{steel}, p);
    solid->set_initial_velocity([](const dealii::Point<2> &x, unsigned int) {
      const double v0 = 10.0, L = 4e-3;
      return ExplicitSolid::Vector2({v0 * std::sin(M_PI * x[0] / L), v0 * std::sin(M_PI * x[1] / L)});
    });
    return solid;
  }

  void run_to(ExplicitSolid &solid, const double t_end)
  {
    while (solid.time() < t_end * (1.0 - 1e-12))
      solid.step(std::min(solid.stable_time_step().dt, t_end - solid.time()));
  }
} // namespace

// Over 1.5 us (about one period of the block's first mode, 2 L / c_d = 1.37 us), the
// subcycled block (at most 8 substeps) against the single-step one: every node within 2e-4
// of the motion's scale v0 t (measured 3.1e-5), the kinetic energy within 1e-4 of the total
// (measured 4e-6), momentum (zero) to round-off, the energy balance within 5e-5 (measured
// 8.8e-6 subcycled, 3.8e-6 single), and fewer steps (measured 579 against 802: the 16 cells
// of the thin first row and column take two substeps; the block's cells grow only 40 % a
// column, so the gain is small here; on the wide plate it is 3x: README).
TEST(Subcycling, GradedBlockMovesAsWithTheSmallestStep)
{
  const double t_end   = 1.5e-6;
  const auto   single  = graded_block(1);
  const auto   subcycled = graded_block(8);
  run_to(*single, t_end);
  run_to(*subcycled, t_end);
  EXPECT_EQ(single->n_extra_substeps(), 0u);
  EXPECT_GT(subcycled->n_extra_substeps(), 0u);
  EXPECT_GT(subcycled->max_fast_cells(), 0u);
  EXPECT_LE(subcycled->max_fast_cells(), 16u); // at most max(16, a twentieth of the cells)
  EXPECT_LT(subcycled->n_steps(), 0.8 * single->n_steps())
    << subcycled->n_steps() << " steps against " << single->n_steps();
  const auto a = single->node_positions(0), b = subcycled->node_positions(0); // one rank
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 100u);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k)
    worst = std::max(worst, a[k].distance(b[k]));
  const double scale = 10.0 * t_end; // v0 t: the motion's size (m)
  EXPECT_LT(worst, 2e-4 * scale) << "largest node difference " << worst << " m of " << scale;
  EXPECT_NEAR(subcycled->energy().kinetic, single->energy().kinetic, 1e-4 * single->energy().initial_total);
  for (const auto *s : {single.get(), subcycled.get()})
    {
      EXPECT_LT(std::abs(s->energy().balance()), 5e-5 * s->energy().initial_total)
        << "kinetic " << s->energy().kinetic << " internal " << s->energy().internal << " hourglass "
        << s->energy().hourglass << " initial " << s->energy().initial_total;
      for (unsigned int d = 0; d < 2; ++d)
        EXPECT_NEAR(s->momentum().momentum[d], s->momentum().initial[d], 1e-12 * s->momentum().scale);
    }
}

// A state taken after subcycled steps (fast cells in place) and restored into a fresh solid
// continues as the uninterrupted run: every node position the same to the bit.
TEST(Subcycling, RestoredStateContinuesBitForBit)
{
  const auto first = graded_block(8);
  run_to(*first, 0.5e-6);
  ASSERT_GT(first->n_extra_substeps(), 0u);
  const ExplicitSolid::State saved = first->state();
  run_to(*first, 1.0e-6);
  const auto second = graded_block(8);
  second->restore(saved);
  run_to(*second, 1.0e-6);
  EXPECT_EQ(first->n_steps(), second->n_steps());
  EXPECT_EQ(first->n_extra_substeps(), second->n_extra_substeps());
  const auto a = first->node_positions(0), b = second->node_positions(0);
  ASSERT_EQ(a.size(), b.size());
  unsigned int n_different = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    for (unsigned int d = 0; d < 2; ++d)
      n_different += testing_support::bits(a[k][d]) != testing_support::bits(b[k][d]);
  EXPECT_EQ(n_different, 0u);
}
