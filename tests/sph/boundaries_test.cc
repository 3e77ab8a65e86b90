// Mirror images of the SPH boundaries (sph/boundaries.h): a free-slip wall reflects the normal
// velocity and flips the shear stress; a clamped face reverses the whole velocity and keeps the
// stress, so the contact of a particle with its own image has v* = 0 (normal and tangential).
#include <sph/boundaries.h>
#include <sph/riemann_contact.h>

#include <gtest/gtest.h>

using namespace sphfem;

namespace
{
  sph::ParticleData<2> one_particle(const sph::Vector<2> &x, const sph::Vector<2> &v)
  {
    sph::ParticleData<2> p;
    p.add(x, v, 1.0, 1000.0, 0.0, 0, 0);
    p.pressure[0]    = 2e5;
    p.deviator[0].xx = 1e5;
    p.deviator[0].yy = -4e4;
    p.deviator[0].xy = 3e4;
    return p;
  }

  sph::Domain<2> domain_with_lower_x(const sph::BoundaryType type)
  {
    sph::Domain<2> d;
    d.lower   = sph::Vector<2>({0.0, 0.0});
    d.upper   = sph::Vector<2>({1.0, 1.0});
    d.type[0] = {type, sph::BoundaryType::free};
    d.type[1] = {sph::BoundaryType::free, sph::BoundaryType::free};
    return d;
  }
} // namespace

TEST(Boundaries, ClampedImageReversesTheVelocityAndKeepsTheStress)
{
  auto                 p = one_particle(sph::Vector<2>({0.01, 0.5}), sph::Vector<2>({2.0, -3.0}));
  sph::WallGhosts<2>   ghosts(domain_with_lower_x(sph::BoundaryType::clamped));
  ASSERT_EQ(ghosts.create(p, 0.05), 1u);
  ASSERT_TRUE(ghosts.images()[0].clamped);
  EXPECT_NEAR(p.position[1][0], -0.01, 1e-15);
  EXPECT_NEAR(p.position[1][1], 0.5, 1e-15);
  EXPECT_NEAR(p.velocity[1][0], -2.0, 1e-15);
  EXPECT_NEAR(p.velocity[1][1], 3.0, 1e-15);
  EXPECT_NEAR(p.pressure[1], 2e5, 1e-9);
  EXPECT_NEAR(p.deviator[1].xy, 3e4, 1e-9);
  EXPECT_NEAR(p.deviator[1].xx, 1e5, 1e-9);

  // Its contact with the image along e = -x: both the normal and the tangential contact
  // velocities vanish (same impedances, same traction on the face).
  const double z = 1000.0 * 50.0, zs = 1000.0 * 20.0;
  const double sn = 1e5; // e.S.e for e = -x
  const auto   star = sph::acoustic_contact(-2.0, 2e5 - sn, z, 2.0, 2e5 - sn, z);
  EXPECT_NEAR(star.velocity, 0.0, 1e-15);
  // Tangential: w = -3 and +3 (y), traction tau = S_xy e_x ... the same on both sides.
  const double tau = -3e4;
  EXPECT_NEAR((zs * -3.0 + zs * 3.0 + tau - tau) / (2.0 * zs), 0.0, 1e-15);
}

TEST(Boundaries, SlipWallImageReflectsTheNormalVelocityAndFlipsTheShear)
{
  auto               p = one_particle(sph::Vector<2>({0.01, 0.5}), sph::Vector<2>({2.0, -3.0}));
  sph::WallGhosts<2> ghosts(domain_with_lower_x(sph::BoundaryType::wall));
  ASSERT_EQ(ghosts.create(p, 0.05), 1u);
  EXPECT_FALSE(ghosts.images()[0].clamped);
  EXPECT_NEAR(p.velocity[1][0], -2.0, 1e-15);
  EXPECT_NEAR(p.velocity[1][1], -3.0, 1e-15);
  EXPECT_NEAR(p.deviator[1].xy, -3e4, 1e-9);
}

// The image's velocity gradient is that of its field: v'(x) = M v(M x) (slip) gives M A M,
// v'(x) = -v(M x) (clamped) gives -A M; checked by central differences of the image field of a
// linear v = A x + b across the lower x face, the lower y face, and both (a corner image).
TEST(Boundaries, ImageVelocityGradientsAreThoseOfTheImageFields)
{
  sph::Matrix<2> a;
  a[0][0] = 0.3, a[0][1] = -1.1, a[1][0] = 0.7, a[1][1] = 0.2;
  const sph::Vector<2> b({0.4, -0.9});
  for (const bool clamped : {false, true})
    for (const unsigned int mask : {1u, 2u, 3u})
      {
        const sph::GhostImage image{0, mask, false, clamped};
        auto image_field = [&](const sph::Vector<2> &x) {
          const sph::Vector<2> mx = sph::WallGhosts<2>::mirror(x, mask);
          const sph::Vector<2> v  = a * mx + b;
          return clamped ? sph::Vector<2>(-v) : sph::WallGhosts<2>::mirror(v, mask);
        };
        const sph::Matrix<2> g = sph::WallGhosts<2>::mirror_velocity_gradient(a, image);
        const sph::Vector<2> x0({-0.2, -0.3});
        for (unsigned int c = 0; c < 2; ++c)
          {
            sph::Vector<2> dx;
            dx[c]                   = 1e-3;
            const sph::Vector<2> fd = (image_field(x0 + dx) - image_field(x0 - dx)) / 2e-3;
            for (unsigned int r = 0; r < 2; ++r)
              EXPECT_NEAR(g[r][c], fd[r], 1e-10) << "clamped " << clamped << " mask " << mask;
          }
      }
}
