// Cell-linked list against brute force on random particles with variable h.
#include <sph/neighbour_search.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

using namespace sphfem::sph;

namespace
{
  template <int dim>
  void compare(const bool periodic, const unsigned int n, const unsigned int seed)
  {
    std::mt19937                           rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0), hd(0.02, 0.07);
    std::vector<Vector<dim>>               x(n);
    std::vector<double>                    h(n);
    for (unsigned int i = 0; i < n; ++i)
      {
        for (unsigned int d = 0; d < dim; ++d)
          x[i][d] = u(rng);
        h[i] = hd(rng);
      }
    Periodicity<dim> per;
    if (periodic)
      for (unsigned int d = 0; d < dim; ++d)
        {
          per.period[d]         = 1.0;
          per.inverse_period[d] = 1.0;
        }
    std::vector<Pair> found;
    CellList<dim>     cells;
    cells.find_pairs(x, h, n, 2.0, per, found);
    const auto reference = brute_force_pairs<dim>(x, h, 2.0, per);

    auto key = [](const Pair &p) { return std::make_pair(std::min(p.i, p.j), std::max(p.i, p.j)); };
    std::set<std::pair<unsigned int, unsigned int>> a, b;
    for (const auto &p : found)
      a.insert(key(p));
    for (const auto &p : reference)
      b.insert(key(p));
    EXPECT_EQ(found.size(), a.size()) << "a pair was reported twice";
    EXPECT_EQ(a, b);
    EXPECT_GT(b.size(), n / 2) << "test set too sparse to mean anything";
  }
} // namespace

TEST(CellList, MatchesBruteForce1D) { compare<1>(false, 400, 1); }
TEST(CellList, MatchesBruteForce2D) { compare<2>(false, 1500, 2); }
TEST(CellList, MatchesBruteForce3D) { compare<3>(false, 2500, 3); }
TEST(CellList, MatchesBruteForcePeriodic1D) { compare<1>(true, 400, 4); }
TEST(CellList, MatchesBruteForcePeriodic2D) { compare<2>(true, 1500, 5); }
TEST(CellList, MatchesBruteForcePeriodic3D) { compare<3>(true, 2500, 6); }

TEST(CellList, ScalesLinearly)
{
  // Work per particle stays bounded: pairs per particle do not grow with N at fixed density.
  std::mt19937                           rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double                                 per_particle[2];
  unsigned int                           k = 0;
  for (const unsigned int n : {4000u, 16000u})
    {
      const double             side = std::sqrt(n / 4000.0);
      std::vector<Vector<2>>   x(n);
      std::vector<double>      h(n, 0.02);
      for (auto &p : x)
        p = Vector<2>({side * u(rng), side * u(rng)});
      std::vector<Pair> pairs;
      CellList<2>       cells;
      cells.find_pairs(x, h, n, 2.0, Periodicity<2>(), pairs);
      per_particle[k++] = double(pairs.size()) / n;
    }
  EXPECT_NEAR(per_particle[1] / per_particle[0], 1.0, 0.05);
}
