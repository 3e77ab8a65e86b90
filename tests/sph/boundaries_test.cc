// Mirror images of the SPH boundaries (sph/boundaries.h): a free-slip wall reflects the normal
// velocity and flips the shear stress; a clamped face reverses the whole velocity and keeps the
// stress, so the contact of a particle with its own image has v* = 0 (normal and tangential).
#include <sph/boundaries.h>
#include <sph/riemann_contact.h>

#include <gtest/gtest.h>

#include <cmath>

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

  // Its contact with the image, solved from the two states the particle arrays now hold, along
  // e from the particle to its image: both the normal and the tangential contact velocities
  // vanish (the face holds still).
  const double z = 1000.0 * 50.0, zs = 1000.0 * 20.0; // the same impedances on both sides
  sph::Vector<2> e = p.position[1] - p.position[0];
  e                = e / std::sqrt(e[0] * e[0] + e[1] * e[1]);
  const sph::Vector<2> t({-e[1], e[0]});
  auto dot = [](const sph::Vector<2> &a, const sph::Vector<2> &b) { return a[0] * b[0] + a[1] * b[1]; };
  // a . S b for particle k
  auto stress = [&](const unsigned int k, const sph::Vector<2> &a, const sph::Vector<2> &b) {
    const auto &s = p.deviator[k];
    return a[0] * (s.xx * b[0] + s.xy * b[1]) + a[1] * (s.xy * b[0] + s.yy * b[1]);
  };
  const auto normal = sph::acoustic_contact(dot(p.velocity[0], e), p.pressure[0] - stress(0, e, e), z,
                                            dot(p.velocity[1], e), p.pressure[1] - stress(1, e, e), z);
  EXPECT_NEAR(normal.velocity, 0.0, 1e-12);
  // The tangential problem has the same form with the shear impedance and -t.S.e.
  const auto tangential = sph::acoustic_contact(dot(p.velocity[0], t), -stress(0, t, e), zs,
                                                dot(p.velocity[1], t), -stress(1, t, e), zs);
  EXPECT_NEAR(tangential.velocity, 0.0, 1e-12);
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

// A symmetry plane (a quarter model's x = 0 and y = 0 faces) in 3D: the image in a corner
// reflects the normal velocities, and the deviator is M S M (M = diag(-1, -1, 1) for the edge
// image): S_xz and S_yz flip, S_xy keeps its sign; across one plane only S_xy and S_xz flip
// (x mirrored). Its images are the model's other part, not a wall.
TEST(Boundaries, SymmetryPlaneImagesIn3DCarryTheMirroredDeviator)
{
  sph::ParticleData<3> p;
  p.add(sph::Vector<3>({0.01, 0.02, 0.5}), sph::Vector<3>({2.0, -3.0, 5.0}), 1.0, 1000.0, 0.0, 0, 0);
  p.deviator[0] = {1e5, -4e4, -6e4, 3e4, 2e4, -7e4};
  sph::Domain<3> d;
  d.lower   = sph::Vector<3>({0.0, 0.0, 0.0});
  d.upper   = sph::Vector<3>({1.0, 1.0, 1.0});
  d.type[0] = {sph::BoundaryType::symmetry, sph::BoundaryType::free};
  d.type[1] = {sph::BoundaryType::symmetry, sph::BoundaryType::free};
  d.type[2] = {sph::BoundaryType::free, sph::BoundaryType::free};
  EXPECT_EQ(sph::boundary_type_from_string("symmetry"), sph::BoundaryType::symmetry);
  sph::WallGhosts<3> ghosts(d);
  ASSERT_EQ(ghosts.create(p, 0.05), 3u); // across x = 0, y = 0, and the edge image
  for (unsigned int k = 0; k < 3; ++k)
    {
      const auto &       image = ghosts.images()[k];
      const unsigned int g     = 1 + k;
      EXPECT_TRUE(image.axis_only) << "a symmetry image is no wall image";
      EXPECT_FALSE(image.clamped);
      const double mx = (image.mirror_mask & 1u) ? -1.0 : 1.0, my = (image.mirror_mask & 2u) ? -1.0 : 1.0;
      EXPECT_NEAR(p.position[g][0], mx * 0.01, 1e-15);
      EXPECT_NEAR(p.position[g][1], my * 0.02, 1e-15);
      EXPECT_NEAR(p.velocity[g][0], mx * 2.0, 1e-15);
      EXPECT_NEAR(p.velocity[g][1], my * -3.0, 1e-15);
      EXPECT_NEAR(p.velocity[g][2], 5.0, 1e-15);
      EXPECT_NEAR(p.deviator[g].xx, 1e5, 1e-9);
      EXPECT_NEAR(p.deviator[g].zz, -6e4, 1e-9);
      EXPECT_NEAR(p.deviator[g].xy, mx * my * 3e4, 1e-9);
      EXPECT_NEAR(p.deviator[g].xz, mx * 2e4, 1e-9);
      EXPECT_NEAR(p.deviator[g].yz, my * -7e4, 1e-9);
    }
  // A wall face makes wall images.
  d.type[1] = {sph::BoundaryType::wall, sph::BoundaryType::free};
  sph::WallGhosts<3> walls(d);
  p.remove_ghosts();
  ASSERT_EQ(walls.create(p, 0.05), 3u);
  unsigned int n_wall = 0;
  for (const auto &image : walls.images())
    n_wall += image.axis_only ? 0 : 1;
  EXPECT_EQ(n_wall, 2u); // across y = 0 and the edge
}
