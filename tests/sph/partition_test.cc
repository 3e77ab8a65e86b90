// The particle distribution (sph/distribution.h) in one process per rank: run by ctest on 1, 2
// and 3 ranks (mpirun). 2,000 random particles in a box periodic in x (the same on every rank):
// the partition gives every rank its share to within one particle a cut, every particle one
// owner; the halo holds every other rank's particle within the range of an owned one (checked
// against all pairs, periodic images included) and follows the owners' state; a migration after
// a displacement keeps every particle once; exact sums over the ranks equal the one-rank sum.
#include <base/exact_sum.h>
#include <sph/distribution.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace
{
  using namespace sphfem;
  using Particles = sph::ParticleData<2>;

  sph::Domain<2> box()
  {
    sph::Domain<2> d;
    d.lower   = sph::Vector<2>({0.0, 0.0});
    d.upper   = sph::Vector<2>({2.0, 1.0});
    d.type[0] = {{sph::BoundaryType::periodic, sph::BoundaryType::periodic}};
    d.type[1] = {{sph::BoundaryType::wall, sph::BoundaryType::free}};
    return d;
  }

  Particles random_particles(const unsigned int n)
  {
    Particles                              p;
    std::mt19937                           random(7);
    std::uniform_real_distribution<double> x(0.0, 2.0), y(0.0, 1.0), u(-1.0, 1.0);
    for (unsigned int i = 0; i < n; ++i)
      {
        p.add(sph::Vector<2>({x(random), y(random)}), sph::Vector<2>({u(random), u(random)}), 1.0 + 0.1 * u(random),
              1000.0, 10.0, 0, 0);
        p.smoothing_length.back() = 0.01;
      }
    return p;
  }

  /// The periodic distance in the box.
  double distance(const sph::Vector<2> &a, const sph::Vector<2> &b)
  {
    double dx = std::abs(a[0] - b[0]);
    dx        = std::min(dx, 2.0 - dx);
    return std::hypot(dx, a[1] - b[1]);
  }

  /// 2,000 random particles (`all`) distributed over the ranks (this rank's share: `mine`).
  struct Distributed
  {
    static constexpr unsigned int n = 2000;
    Particles                     all  = random_particles(n);
    Particles                     mine = all;
    std::vector<double>           none;
    sph::ParticleDistribution<2>  distribution{MPI_COMM_WORLD, box(), 0.1};
    Distributed()
    {
      distribution.distribute(mine, none, 0);
    }
  };

  unsigned int n_ranks()
  {
    int n;
    MPI_Comm_size(MPI_COMM_WORLD, &n);
    return n;
  }
} // namespace

TEST(ParticleDistribution, EveryRankGetsItsShareAndEveryParticleOneOwner)
{
  Distributed d;
  // Two levels of cuts at most (3 ranks): each within one particle of its share.
  EXPECT_NEAR(d.mine.n_real, double(d.n) / n_ranks(), 2.0);
  std::vector<double> extra;
  const Particles     gathered = d.distribution.gather(d.mine, {}, 0, extra);
  ASSERT_EQ(gathered.n_real, d.n);
  for (unsigned int i = 0; i < d.n; ++i)
    {
      EXPECT_EQ(gathered.id[i], i);
      EXPECT_NEAR(gathered.position[i][0], d.all.position[i][0], 0.0);
      EXPECT_NEAR(gathered.mass[i], d.all.mass[i], 0.0);
    }
}

TEST(ParticleDistribution, TheHaloHoldsEveryParticleWithinRangeAndFollowsTheOwners)
{
  Distributed d;
  const double       range  = 0.08;
  const unsigned int owned  = d.mine.n_real;
  const unsigned int n_halo = d.distribution.build_halo(d.mine, range);
  EXPECT_EQ(d.mine.size(), owned + n_halo);
  std::vector<int> present(d.n, 0); // 1 owned, 2 halo
  for (unsigned int i = 0; i < d.mine.size(); ++i)
    {
      EXPECT_EQ(present[d.mine.id[i]], 0) << "particle " << d.mine.id[i] << " twice";
      present[d.mine.id[i]] = i < owned ? 1 : 2;
    }
  unsigned int n_needed = 0;
  for (unsigned int i = 0; i < owned; ++i)
    for (unsigned int j = 0; j < d.n; ++j)
      if (distance(d.mine.position[i], d.all.position[j]) < range)
        {
          EXPECT_NE(present[j], 0) << "particle " << j << " near " << d.mine.id[i] << " is missing";
          n_needed += present[j] == 2;
        }
  if (n_ranks() > 1)
    {
      EXPECT_GT(n_needed, 0u);
    }

  // The owners move their particles: the halo's copies follow.
  d.mine.remove_ghosts();
  for (unsigned int i = 0; i < owned; ++i)
    {
      d.mine.position[i][1] += 1e-3 * d.mine.id[i];
      d.mine.density[i] += d.mine.id[i];
    }
  d.distribution.update_halo(d.mine);
  for (unsigned int i = owned; i < d.mine.size(); ++i)
    {
      EXPECT_NEAR(d.mine.position[i][1], d.all.position[d.mine.id[i]][1] + 1e-3 * d.mine.id[i], 0.0);
      EXPECT_NEAR(d.mine.density[i], 1000.0 + d.mine.id[i], 0.0);
    }
}

TEST(ParticleDistribution, MigrationKeepsEveryParticleOnceWithItsData)
{
  const unsigned int           n   = 2000;
  Particles                    all = random_particles(n);
  Particles                    mine = all;
  std::vector<double>          extra(n);
  for (unsigned int i = 0; i < n; ++i)
    extra[i] = 3.0 * i;
  sph::ParticleDistribution<2> distribution(MPI_COMM_WORLD, box(), 0.1);
  distribution.distribute(mine, extra, 1);
  ASSERT_EQ(extra.size(), mine.n_real);
  // Everything drifts by 0.3 in x (periodic: wrapped) and 0.2 in y.
  for (unsigned int i = 0; i < mine.n_real; ++i)
    {
      mine.position[i][0] = std::fmod(mine.position[i][0] + 0.3, 2.0);
      mine.position[i][1] += 0.2;
    }
  distribution.migrate(mine, extra, 1);
  ASSERT_EQ(extra.size(), mine.n_real);
  for (unsigned int i = 0; i < mine.n_real; ++i)
    EXPECT_NEAR(extra[i], 3.0 * mine.id[i], 0.0);
  std::vector<double> extra_all;
  const Particles     gathered = distribution.gather(mine, extra, 1, extra_all);
  ASSERT_EQ(gathered.n_real, n);
  for (unsigned int i = 0; i < n; ++i)
    {
      EXPECT_EQ(gathered.id[i], i);
      EXPECT_NEAR(extra_all[i], 3.0 * i, 0.0);
      EXPECT_NEAR(gathered.position[i][1], all.position[i][1] + 0.2, 0.0);
    }
}

TEST(ParticleDistribution, ExactSumsOverTheRanksEqualTheOneRankSum)
{
  Distributed d;
  // Kinetic energies of very different sizes, with cancellation in the momentum.
  auto term = [](const Particles &p, const unsigned int i) {
    return std::vector<double>{0.5 * p.mass[i] * p.velocity[i].norm_square() * std::pow(10.0, p.id[i] % 17),
                               p.mass[i] * p.velocity[i][0]};
  };
  std::vector<base::ExactSum> whole(2), part(2);
  for (unsigned int i = 0; i < d.n; ++i)
    for (unsigned int k = 0; k < 2; ++k)
      whole[k] += term(d.all, i)[k];
  for (unsigned int i = 0; i < d.mine.n_real; ++i)
    for (unsigned int k = 0; k < 2; ++k)
      part[k] += term(d.mine, i)[k];
  d.distribution.sum(part);
  for (unsigned int k = 0; k < 2; ++k)
    EXPECT_NEAR(part[k].value(), whole[k].value(), 0.0) << k;
}

TEST(ParticleDistribution, ARankLeftWithoutParticlesGetsItsShareAgain)
{
  const unsigned int           n   = 2000;
  Particles                    mine = random_particles(n);
  std::vector<double>          none;
  // A threshold no imbalance reaches: only an empty rank makes the new partition.
  sph::ParticleDistribution<2> distribution(MPI_COMM_WORLD, box(), 1e3);
  distribution.distribute(mine, none, 0);
  // Everything crowds into the strip 1.9 <= x < 2: one rank's region at most.
  for (unsigned int i = 0; i < mine.n_real; ++i)
    mine.position[i][0] = 1.9 + 0.05 * mine.position[i][0];
  distribution.migrate(mine, none, 0);
  EXPECT_GT(distribution.min(double(mine.n_real)), 0.0);
  EXPECT_NEAR(distribution.sum(double(mine.n_real)), n, 0.0);
  EXPECT_NEAR(mine.n_real, double(n) / n_ranks(), 2.0);
}
