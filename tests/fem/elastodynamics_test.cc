// Unit tests of the FEM engine: patch tests in plane strain and r-z on distorted meshes, the
// lumped mass, graded meshes, the stable time step against the true stability bound.
#include <fem/elastodynamics.h>
#include <fem/mesh.h>

#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

using namespace sphfem;
using dealii::Point;

namespace
{
  /// Writes an n x n quadrilateral mesh of [x0, x0 + w] x [0, h] in Gmsh 2.2 format with its
  /// interior vertices moved randomly by up to `distortion` of the element size; the boundary
  /// lines carry physical tag 1.
  std::string distorted_mesh(const std::string &name, const unsigned int n, const double x0,
                             const double w, const double h, const double distortion)
  {
    std::mt19937                           random(42);
    std::uniform_real_distribution<double> shift(-distortion, distortion);
    const std::string                      path = "/tmp/sphfem_test_" + name + ".msh";
    std::ofstream                          out(path);
    out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << (n + 1) * (n + 1) << "\n";
    for (unsigned int j = 0; j <= n; ++j)
      for (unsigned int i = 0; i <= n; ++i)
        {
          const bool interior = i > 0 && i < n && j > 0 && j < n;
          const double x = x0 + w * (i + (interior ? shift(random) : 0.0)) / n;
          const double y = h * (j + (interior ? shift(random) : 0.0)) / n;
          out << j * (n + 1) + i + 1 << " " << x << " " << y << " 0\n";
        }
    out << "$EndNodes\n$Elements\n" << n * n + 4 * n << "\n";
    unsigned int id   = 1;
    auto         node = [n](unsigned int i, unsigned int j) { return j * (n + 1) + i + 1; };
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        out << id++ << " 3 2 10 10 " << node(i, j) << " " << node(i + 1, j) << " "
            << node(i + 1, j + 1) << " " << node(i, j + 1) << "\n";
    for (unsigned int k = 0; k < n; ++k)
      {
        out << id++ << " 1 2 1 1 " << node(k, 0) << " " << node(k + 1, 0) << "\n";
        out << id++ << " 1 2 1 1 " << node(n, k) << " " << node(n, k + 1) << "\n";
        out << id++ << " 1 2 1 1 " << node(k + 1, n) << " " << node(k, n) << "\n";
        out << id++ << " 1 2 1 1 " << node(0, k + 1) << " " << node(0, k) << "\n";
      }
    out << "$EndElements\n";
    return path;
  }

  fem::Material steel()
  {
    return {7850.0, materials::LinearElastic::from_young_poisson(200e9, 0.3)};
  }

  /// Largest |K u| at nodes off the mesh boundary over the largest |K u| at boundary nodes.
  double interior_residual(fem::ExplicitElastodynamics &solver, const double x0, const double w,
                           const double h)
  {
    double interior = 0.0, boundary = 0.0;
    for (const auto &f : solver.internal_force())
      {
        const double tol = 1e-9 * w;
        const bool on_boundary = std::abs(f.x[0] - x0) < tol || std::abs(f.x[0] - x0 - w) < tol ||
                                 std::abs(f.x[1]) < tol || std::abs(f.x[1] - h) < tol;
        (on_boundary ? boundary : interior) = std::max(on_boundary ? boundary : interior,
                                                        std::abs(f.value));
      }
    return interior / boundary;
  }

  struct PatchCase
  {
    fem::Geometry geometry;
    unsigned int  degree;
    double        x0;
  };

  class PatchTest : public ::testing::TestWithParam<PatchCase>
  {};
} // namespace

// A linear displacement field is a constant-strain state: the FE solution must reproduce it
// exactly on any mesh. Check (i) K u = 0 at every node inside the patch (so the static problem
// with these boundary values has this field as its solution) and (ii) the stress at every Gauss
// point equals the constant stress, both to 1e-10 relative.
TEST_P(PatchTest, ConstantStrainOnDistortedMesh)
{
  const auto   c = GetParam();
  const double w = 0.02, h = 0.03;
  fem::BodyMesh body;
  body.kind = fem::BodyMesh::Kind::gmsh;
  // One file per test case: ctest runs the cases in parallel processes.
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  body.file = distorted_mesh("patch_" + name.substr(name.find('/') + 1), 5, c.x0, w, h, 0.3);
  body.gmsh_faces[1] = fem::FaceType::free;
  fem::SolverParameters parameters;
  parameters.geometry = c.geometry;
  parameters.degree   = c.degree;
  fem::ExplicitElastodynamics solver(MPI_COMM_WORLD, {body}, {steel()}, parameters);

  const bool rz = c.geometry == fem::Geometry::axisymmetric;
  // Plane strain: a general linear field. r-z: u_r = a r, u_z = b z; a constant shear stress
  // sigma_rz is not an equilibrium state in r-z (d sigma_rz/dr + sigma_rz / r != 0), so the
  // r-z patch has no shear.
  const double a = 1e-3, b = -2e-3, g = rz ? 0.0 : 5e-4, d = 3e-4;
  solver.set_displacement([&](const Point<2> &x) {
    dealii::Tensor<1, 2> u;
    u[0] = a * x[0] + (rz ? 0.0 : d * x[1]);
    u[1] = b * x[1] + g * x[0];
    return u;
  });
  const materials::PlaneComponents strain = {a, b, g + (rz ? 0.0 : d), rz ? a : 0.0};
  const auto exact = steel().elastic.stress(strain);
  EXPECT_LT(interior_residual(solver, c.x0, w, h), 1e-10);
  double worst = 0.0;
  for (const auto &[x, s] : solver.quadrature_stresses())
    for (unsigned int k = 0; k < 4; ++k)
      worst = std::max(worst, std::abs(s[k] - exact[k]) / std::abs(exact[0]));
  EXPECT_LT(worst, 1e-10);
}

INSTANTIATE_TEST_SUITE_P(
  Fem, PatchTest,
  ::testing::Values(PatchCase{fem::Geometry::plane_strain, 1, 0.0},
                    PatchCase{fem::Geometry::plane_strain, 2, 0.0},
                    PatchCase{fem::Geometry::axisymmetric, 1, 0.01},
                    PatchCase{fem::Geometry::axisymmetric, 1, 0.0},
                    PatchCase{fem::Geometry::axisymmetric, 2, 0.01}),
  [](const auto &info) {
    return std::string(info.param.geometry == fem::Geometry::plane_strain ? "PlaneStrain" :
                                                                          "Axisymmetric") +
           "Q" + std::to_string(info.param.degree) + (info.param.x0 == 0.0 ? "" : "OffAxis");
  });

// The lumped mass is the row sum of the consistent mass: it adds up to the body's mass, per
// radian in r-z (rho H (b^2 - a^2) / 2), including a body on the axis, and axis nodes keep a
// positive mass (else the step would divide by zero).
TEST(ExplicitElastodynamics, LumpedMassAddsUpToTheBodyMass)
{
  for (const auto geometry : {fem::Geometry::plane_strain, fem::Geometry::axisymmetric})
    for (const unsigned int degree : {1u, 2u})
      {
        fem::BodyMesh body;
        body.lower        = {{0.0, 0.0}};
        body.upper        = {{0.1, 0.05}};
        body.element_size = 0.01;
        body.grading      = {{1.2, 1.0}};
        fem::SolverParameters parameters;
        parameters.geometry = geometry;
        parameters.degree   = degree;
        fem::ExplicitElastodynamics solver(MPI_COMM_WORLD, {body}, {steel()}, parameters);
        const double exact = geometry == fem::Geometry::plane_strain ? 7850.0 * 0.1 * 0.05 :
                                                                       7850.0 * 0.05 * 0.01 / 2.0;
        EXPECT_NEAR(solver.total_mass(), exact, 1e-12 * exact);
      }
}

TEST(Mesh, GradedStepsFillTheLengthAndGrow)
{
  const auto steps = fem::graded_steps(1.0, 0.01, 1.1, false);
  double     sum   = 0.0;
  for (const double s : steps)
    sum += s;
  EXPECT_NEAR(sum, 1.0, 1e-13);
  EXPECT_NEAR(steps[0], 0.01, 0.002);
  for (std::size_t k = 1; k + 1 < steps.size(); ++k)
    EXPECT_NEAR(steps[k] / steps[k - 1], 1.1, 1e-12);
  const auto reversed = fem::graded_steps(1.0, 0.01, 1.1, true);
  EXPECT_NEAR(reversed.back(), steps.front(), 1e-15);
  const auto uniform = fem::graded_steps(1.0, 0.1, 1.0, false);
  EXPECT_EQ(uniform.size(), 10u);
  // A uniform region of 0.2 at the fine end (20 elements of exactly 0.01), then the growth
  // from 0.011 on, filling the length.
  const auto fine = fem::graded_steps(1.0, 0.01, 1.1, false, 0.2);
  double     fine_sum = 0.0;
  for (const double s : fine)
    fine_sum += s;
  EXPECT_NEAR(fine_sum, 1.0, 1e-13);
  for (unsigned int k = 0; k < 20; ++k)
    EXPECT_NEAR(fine[k], 0.01, 1e-15);
  EXPECT_NEAR(fine[20], 0.011, 0.002);
  for (std::size_t k = 21; k + 1 < fine.size(); ++k)
    EXPECT_NEAR(fine[k] / fine[k - 1], 1.1, 1e-12);
  const auto fine_reversed = fem::graded_steps(1.0, 0.01, 1.1, true, 0.2);
  EXPECT_NEAR(fine_reversed.back(), 0.01, 1e-15);
  EXPECT_NEAR(fine_reversed[fine_reversed.size() - 21], fine[20], 1e-15);
  // A uniform region longer than the length: all uniform.
  const auto all_fine = fem::graded_steps(0.1, 0.01, 1.1, false, 0.5);
  ASSERT_EQ(all_fine.size(), 10u);
  EXPECT_NEAR(all_fine.back(), 0.01, 1e-15);
}

// The step from the smallest element and c_L must lie below the central-difference bound
// 2 / omega_max of the assembled system (omega_max^2 from power iteration on M^-1 K), on a
// graded mesh, for Q1 and Q2, plane and r-z (axis included), nu = 0.3 and 0.45: with the default
// CFL number 0.8 safely, and with CFL 1 within 10 % of the bound either side (the estimate is
// tight, not needlessly small).
TEST(ExplicitElastodynamics, StableStepIsBelowTheStabilityBound)
{
  for (const double nu : {0.3, 0.45})
    for (const auto geometry : {fem::Geometry::plane_strain, fem::Geometry::axisymmetric})
      for (const unsigned int degree : {1u, 2u})
        {
          fem::BodyMesh body;
          body.lower        = {{0.0, 0.0}};
          body.upper        = {{0.02, 0.01}};
          body.element_size = 0.001;
          body.grading      = {{1.15, 1.0}};
          fem::SolverParameters parameters;
          parameters.geometry = geometry;
          parameters.degree   = degree;
          const fem::Material material{7850.0,
                                       materials::LinearElastic::from_young_poisson(200e9, nu)};
          fem::ExplicitElastodynamics solver(MPI_COMM_WORLD, {body}, {material}, parameters);
          const double bound = 2.0 / std::sqrt(solver.max_eigenvalue(600));
          const double dt    = solver.stable_time_step().dt;
          const std::string what = "Q" + std::to_string(degree) + ", nu " + std::to_string(nu) +
                                   (geometry == fem::Geometry::axisymmetric ? ", r-z" : ", plane");
          EXPECT_LT(dt, 0.85 * bound) << what;
          EXPECT_NEAR(dt / 0.8, bound, 0.1 * bound) << what;
        }
}

// A free body moving at constant velocity stays unstrained and keeps its kinetic energy: no
// spurious forces from the mass or the stiffness (rigid-body modes are exact).
TEST(ExplicitElastodynamics, RigidBodyMotionIsExact)
{
  fem::BodyMesh body;
  body.lower        = {{0.0, 0.0}};
  body.upper        = {{0.01, 0.02}};
  body.element_size = 0.002;
  fem::SolverParameters       parameters;
  fem::ExplicitElastodynamics solver(MPI_COMM_WORLD, {body}, {steel()}, parameters);
  solver.set_initial_velocity([](const Point<2> &, unsigned int) {
    dealii::Tensor<1, 2> v;
    v[0] = 3.0;
    v[1] = -4.0;
    return v;
  });
  const double dt = solver.stable_time_step().dt;
  for (unsigned int n = 0; n < 100; ++n)
    solver.step(dt);
  const double kinetic = 0.5 * 7850.0 * 0.01 * 0.02 * 25.0;
  // Round-off only: K u is a sum of O(|K| |u|) terms that cancel.
  EXPECT_NEAR(solver.energy().kinetic, kinetic, 1e-9 * kinetic);
  EXPECT_NEAR(solver.energy().strain, 0.0, 1e-9 * kinetic);
}

// Gmsh bodies that overlap are refused when the mesh is built (the scene reader compares box
// shapes only); side by side they are accepted.
TEST(Mesh, OverlappingGmshBodiesAreRefused)
{
  fem::BodyMesh left, right;
  left.kind = right.kind = fem::BodyMesh::Kind::gmsh;
  left.file              = distorted_mesh("overlap_left", 4, 0.0, 1.0, 1.0, 0.0);
  right.file             = distorted_mesh("overlap_right", 4, 1.0, 1.0, 1.0, 0.0);
  {
    dealii::Triangulation<2> mesh;
    EXPECT_NO_THROW(fem::build_mesh({left, right}, mesh, false));
  }
  right.file = distorted_mesh("overlap_shifted", 4, 0.8, 1.0, 1.0, 0.0); // 0.2 into the left one
  dealii::Triangulation<2> mesh;
  try
    {
      fem::build_mesh({left, right}, mesh, false);
      ADD_FAILURE() << "overlapping meshes were accepted";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("the meshes of FE bodies 1 and 0 (in the scene's order, from 0) overlap"),
                std::string::npos)
        << e.what();
    }
}
