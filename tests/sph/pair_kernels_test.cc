// The pair functions of sph/pair_kernels.h: the geometry is the kernel gradient of the minimum
// image, the fluid flux is the acoustic contact solution (with the reconstruction exact for a
// linear field), and two pairs at once (base::Pack2) give, lane by lane, the bits of one pair
// at a time: the property the pair loops rely on for results independent of how pairs share a
// pack (threads, ranks).
#include <base/simd.h>
#include <sph/kernel.h>
#include <sph/pair_kernels.h>

#include <gtest/gtest.h>

#include "../bit_pattern.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

using namespace sphfem;

namespace
{
  using testing_support::bits;

  sph::Periodicity<2> periodic_in_x(const double period)
  {
    sph::Periodicity<2> p;
    p.lower          = {0.0, 0.0};
    p.period         = {period, 0.0};
    p.inverse_period = {1.0 / period, 0.0};
    return p;
  }

  /// A random fluid pair (double), second-order slopes included.
  sph::FluidPair<2, double> random_pair(std::mt19937 &rng)
  {
    std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.5, 2.0);
    sph::FluidPair<2, double>              q;
    const double                           angle = M_PI * u(rng);
    q.e   = {std::cos(angle), std::sin(angle)};
    q.d   = 0.01 * pos(rng);
    q.g   = 100.0 * pos(rng);
    q.v_i = {u(rng), u(rng)};
    q.v_j = {u(rng), u(rng)};
    q.p_i = pos(rng);
    q.p_j = pos(rng);
    q.c_i = 3.0 * pos(rng);
    q.c_j = 3.0 * pos(rng);
    q.rho_i = pos(rng);
    q.rho_j = pos(rng);
    q.vol_i = 1e-4 * pos(rng);
    q.vol_j = 1e-4 * pos(rng);
    for (unsigned int c = 0; c < 2; ++c)
      {
        q.grad_p_i[c] = 50.0 * u(rng);
        q.grad_p_j[c] = 50.0 * u(rng);
      }
    for (unsigned int c = 0; c < 4; ++c)
      {
        q.grad_v_i[c] = 50.0 * u(rng);
        q.grad_v_j[c] = 50.0 * u(rng);
      }
    q.contact_radius = pos(rng);
    q.unbonded       = u(rng) > 0.0 ? 1.0 : 0.0;
    // Shock laws of both kinds (used with FluidFluxOptions::shock).
    q.shock_i = {1.0 + 0.5 * pos(rng), u(rng) > 0.0 ? 1.0 : 0.0};
    q.shock_j = {1.0 + 0.5 * pos(rng), u(rng) > 0.0 ? 1.0 : 0.0};
    // Kernel corrections near the identity (used with the corrected options).
    for (unsigned int c = 0; c < 4; ++c)
      {
        q.b_i[c] = (c == 0 || c == 3 ? 1.0 : 0.0) + 0.2 * u(rng);
        q.b_j[c] = (c == 0 || c == 3 ? 1.0 : 0.0) + 0.2 * u(rng);
      }
    return q;
  }

  /// Lane 0 a, lane 1 b.
  sph::FluidPair<2, base::Pack2> pack(const sph::FluidPair<2, double> &a, const sph::FluidPair<2, double> &b)
  {
    const auto                     two = [](const double x, const double y) { return base::from_lanes<base::Pack2>(x, y); };
    sph::FluidPair<2, base::Pack2> q;
    for (unsigned int c = 0; c < 2; ++c)
      {
        q.e[c]        = two(a.e[c], b.e[c]);
        q.v_i[c]      = two(a.v_i[c], b.v_i[c]);
        q.v_j[c]      = two(a.v_j[c], b.v_j[c]);
        q.grad_p_i[c] = two(a.grad_p_i[c], b.grad_p_i[c]);
        q.grad_p_j[c] = two(a.grad_p_j[c], b.grad_p_j[c]);
      }
    for (unsigned int c = 0; c < 4; ++c)
      {
        q.grad_v_i[c] = two(a.grad_v_i[c], b.grad_v_i[c]);
        q.grad_v_j[c] = two(a.grad_v_j[c], b.grad_v_j[c]);
      }
    q.d              = two(a.d, b.d);
    q.g              = two(a.g, b.g);
    q.p_i            = two(a.p_i, b.p_i);
    q.p_j            = two(a.p_j, b.p_j);
    q.c_i            = two(a.c_i, b.c_i);
    q.c_j            = two(a.c_j, b.c_j);
    q.rho_i          = two(a.rho_i, b.rho_i);
    q.rho_j          = two(a.rho_j, b.rho_j);
    q.vol_i          = two(a.vol_i, b.vol_i);
    q.vol_j          = two(a.vol_j, b.vol_j);
    q.contact_radius = two(a.contact_radius, b.contact_radius);
    q.unbonded       = two(a.unbonded, b.unbonded);
    q.shock_i        = {two(a.shock_i.slope, b.shock_i.slope), two(a.shock_i.quadratic, b.shock_i.quadratic)};
    q.shock_j        = {two(a.shock_j.slope, b.shock_j.slope), two(a.shock_j.quadratic, b.shock_j.quadratic)};
    for (unsigned int c = 0; c < 4; ++c)
      {
        q.b_i[c] = two(a.b_i[c], b.b_i[c]);
        q.b_j[c] = two(a.b_j[c], b.b_j[c]);
      }
    return q;
  }

  template <bool second_order>
  void expect_lanes_are_the_scalar_bits(const sph::FluidFluxOptions &options, std::mt19937 &rng)
  {
    for (unsigned int n = 0; n < 200; ++n)
      {
        auto a = random_pair(rng), b = random_pair(rng);
        if (!options.any_quadratic) // linear laws only
          a.shock_i.quadratic = a.shock_j.quadratic = b.shock_i.quadratic = b.shock_j.quadratic = 0.0;
        const auto two = sph::fluid_pair_flux<second_order, 2>(pack(a, b), options);
        const sph::FluidPair<2, double> *one[2] = {&a, &b};
        for (unsigned int lane = 0; lane < 2; ++lane)
          {
            const auto f = sph::fluid_pair_flux<second_order, 2>(*one[lane], options);
            for (unsigned int c = 0; c < 2; ++c)
              EXPECT_EQ(bits(f.force[c]), bits(base::lane(two.force[c], lane)));
            EXPECT_EQ(bits(f.power), bits(base::lane(two.power, lane)));
            EXPECT_EQ(bits(f.density_rate_i), bits(base::lane(two.density_rate_i, lane)));
            EXPECT_EQ(bits(f.density_rate_j), bits(base::lane(two.density_rate_j, lane)));
          }
      }
  }

  /// A random solid pair: deviators of the pressures' order, their gradients, and shear
  /// impedances that are 0 on one or both sides in some pairs (fluid or failed particles).
  sph::SolidPair<double> random_solid_pair(std::mt19937 &rng)
  {
    std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.5, 2.0);
    sph::SolidPair<double>                 q;
    static_cast<sph::FluidPair<2, double> &>(q) = random_pair(rng);
    for (unsigned int m = 0; m < 3; ++m)
      {
        q.s_i[m] = 0.5 * u(rng);
        q.s_j[m] = 0.5 * u(rng);
      }
    for (unsigned int m = 0; m < 6; ++m)
      {
        q.gs_i[m] = 30.0 * u(rng);
        q.gs_j[m] = 30.0 * u(rng);
      }
    q.zs_i = u(rng) > -0.6 ? 1.5 * pos(rng) : 0.0;
    q.zs_j = u(rng) > -0.6 ? 1.5 * pos(rng) : 0.0;
    return q;
  }

  sph::SolidPair<base::Pack2> pack(const sph::SolidPair<double> &a, const sph::SolidPair<double> &b)
  {
    const auto two = [](const double x, const double y) { return base::from_lanes<base::Pack2>(x, y); };
    sph::SolidPair<base::Pack2> q;
    static_cast<sph::FluidPair<2, base::Pack2> &>(q) = pack(static_cast<const sph::FluidPair<2, double> &>(a),
                                                            static_cast<const sph::FluidPair<2, double> &>(b));
    for (unsigned int m = 0; m < 3; ++m)
      {
        q.s_i[m] = two(a.s_i[m], b.s_i[m]);
        q.s_j[m] = two(a.s_j[m], b.s_j[m]);
      }
    for (unsigned int m = 0; m < 6; ++m)
      {
        q.gs_i[m] = two(a.gs_i[m], b.gs_i[m]);
        q.gs_j[m] = two(a.gs_j[m], b.gs_j[m]);
      }
    q.zs_i = two(a.zs_i, b.zs_i);
    q.zs_j = two(a.zs_j, b.zs_j);
    return q;
  }

  template <bool second_order>
  void expect_solid_lanes_are_the_scalar_bits(const sph::FluidFluxOptions &options, std::mt19937 &rng)
  {
    for (unsigned int n = 0; n < 150; ++n)
      {
        auto a = random_solid_pair(rng), b = random_solid_pair(rng);
        if (!options.any_quadratic)
          a.shock_i.quadratic = a.shock_j.quadratic = b.shock_i.quadratic = b.shock_j.quadratic = 0.0;
        const auto                    two    = sph::solid_pair_flux<second_order>(pack(a, b), options);
        const sph::SolidPair<double> *one[2] = {&a, &b};
        for (unsigned int lane = 0; lane < 2; ++lane)
          {
            const auto f = sph::solid_pair_flux<second_order>(*one[lane], options);
            for (unsigned int c = 0; c < 2; ++c)
              {
                EXPECT_EQ(bits(f.force[c]), bits(base::lane(two.force[c], lane)));
                EXPECT_EQ(bits(f.v_star[c]), bits(base::lane(two.v_star[c], lane)));
              }
            EXPECT_EQ(bits(f.power), bits(base::lane(two.power, lane)));
            EXPECT_EQ(bits(f.density_rate_i), bits(base::lane(two.density_rate_i, lane)));
            EXPECT_EQ(bits(f.density_rate_j), bits(base::lane(two.density_rate_j, lane)));
          }
      }
  }
} // namespace

TEST(PairKernels, GeometryIsTheKernelGradientOfTheMinimumImage)
{
  // x_i = (0.05, 0.3), x_j = (0.95, 0.34) in a box periodic in x of length 1: the minimum
  // image is r = (-0.1, 0.04).
  const auto          periodicity = periodic_in_x(1.0);
  std::array<double, 2> r{0.95 - 0.05, 0.34 - 0.3}, e;
  const double        h_i = 0.06, h_j = 0.07;
  double              d, g;
  sph::pair_geometry<2>(r, h_i + h_j, periodicity, e, d, g);
  const double d_exact = std::hypot(0.1, 0.04);
  EXPECT_NEAR(d, d_exact, 1e-15);
  EXPECT_NEAR(e[0], -0.1 / d_exact, 1e-15);
  EXPECT_NEAR(e[1], 0.04 / d_exact, 1e-15);
  EXPECT_NEAR(g, -sph::CubicSpline<2>::derivative(d_exact, 0.5 * (h_i + h_j)),
              1e-12 * std::abs(g));
  EXPECT_GT(g, 0.0);

  // Beyond the support 2 h_ij and on one point: g = 0 (and e = 0 on one point).
  std::array<double, 2> far{0.3, 0.0}, same{0.0, 0.0};
  sph::pair_geometry<2>(far, h_i + h_j, periodicity, e, d, g);
  EXPECT_NEAR(g, 0.0, 1e-300);
  sph::pair_geometry<2>(same, h_i + h_j, periodicity, e, d, g);
  EXPECT_NEAR(g, 0.0, 1e-300);
  EXPECT_NEAR(e[0], 0.0, 1e-300);
  EXPECT_NEAR(e[1], 0.0, 1e-300);
}

TEST(PairKernels, TwoPairsAtOnceGiveTheBitsOfOneAtATime)
{
  if (!base::have_pack2)
    GTEST_SKIP() << "no SSE4.1 in this build: Pack2 is double";
  std::mt19937 rng(7);
  // The geometry: random pairs near and across a periodic face, some beyond the support.
  std::uniform_real_distribution<double> x(0.0, 1.0), h(0.01, 0.05);
  const auto periodicity = periodic_in_x(1.0);
  for (unsigned int n = 0; n < 2000; ++n)
    {
      std::array<double, 2> r0{x(rng) - x(rng), 0.1 * (x(rng) - x(rng))};
      std::array<double, 2> r1{x(rng) - x(rng), 0.1 * (x(rng) - x(rng))};
      const double          hs0 = h(rng) + h(rng), hs1 = h(rng) + h(rng);
      std::array<base::Pack2, 2> r{base::from_lanes<base::Pack2>(r0[0], r1[0]),
                                   base::from_lanes<base::Pack2>(r0[1], r1[1])},
        e;
      base::Pack2                d, g;
      sph::pair_geometry<2>(r, base::from_lanes<base::Pack2>(hs0, hs1), periodicity, e, d, g);
      std::array<double, 2> *one[2] = {&r0, &r1};
      const double           hs[2]  = {hs0, hs1};
      for (unsigned int lane = 0; lane < 2; ++lane)
        {
          std::array<double, 2> el;
          double                dl, gl;
          sph::pair_geometry<2>(*one[lane], hs[lane], periodicity, el, dl, gl);
          EXPECT_EQ(bits(dl), bits(base::lane(d, lane)));
          EXPECT_EQ(bits(gl), bits(base::lane(g, lane)));
          EXPECT_EQ(bits(el[0]), bits(base::lane(e[0], lane)));
          EXPECT_EQ(bits(el[1]), bits(base::lane(e[1], lane)));
        }
    }
  // The fluid flux with every option: acoustic, and two-shock impedances with linear laws only
  // and with both kinds, with 1 and 3 passes (lanes that stop at different passes).
  struct Impedance
  {
    bool         shock;
    unsigned int passes;
    bool         any_quadratic;
  };
  // Plain, corrected forces, corrected forces and continuity, corrected continuity.
  const std::array<std::array<bool, 2>, 4> corrections{{{false, false}, {true, false}, {true, true}, {false, true}}};
  for (const bool minmod : {false, true})
    for (const bool low : {false, true})
      for (const bool rz : {false, true})
        for (const double shock_switch : {0.0, 0.1})
          for (const Impedance z : {Impedance{false, 3, false}, Impedance{true, 3, false}, Impedance{true, 3, true},
                                    Impedance{true, 1, true}})
            for (const auto &corrected : corrections)
            {
              const sph::FluidFluxOptions options{minmod,   low,          rz,          shock_switch, z.shock,
                                                  z.passes, z.any_quadratic, corrected[0], corrected[1]};
              expect_lanes_are_the_scalar_bits<true>(options, rng);
              expect_lanes_are_the_scalar_bits<false>(options, rng);
              expect_solid_lanes_are_the_scalar_bits<true>(options, rng);
              expect_solid_lanes_are_the_scalar_bits<false>(options, rng);
            }
}

TEST(PairKernels, SolidContactIsTheAcousticNormalAndShearContact)
{
  // e = x: the normal problem takes p - S_xx, the tangential one (y) the shear impedances:
  // v*_y = (Zs_i w_i + Zs_j w_j + tau_j - tau_i) / (Zs_i + Zs_j) and the traction's y
  // component (Zs_j tau_i + Zs_i tau_j + Zs_i Zs_j (w_j - w_i)) / (Zs_i + Zs_j), tau = S_xy.
  sph::SolidPair<double> q;
  q.e     = {1.0, 0.0};
  q.d     = 0.01;
  q.g     = 40.0;
  q.v_i   = {0.3, -0.2};
  q.v_j   = {-0.1, 0.5};
  q.p_i   = 2.0;
  q.p_j   = 1.0;
  q.c_i   = 3.0;
  q.c_j   = 4.0;
  q.rho_i = 1.0;
  q.rho_j = 2.0;
  q.vol_i = 1e-4;
  q.vol_j = 2e-4;
  q.contact_radius = 1.0;
  q.unbonded       = 0.0;
  q.s_i            = {0.4, -0.3, 0.25}; // xx, yy, xy
  q.s_j            = {-0.2, 0.1, -0.15};
  q.zs_i           = 1.2;
  q.zs_j           = 2.5;
  const sph::FluidFluxOptions options{false, false, false, 0.0};
  const auto                  f = sph::solid_pair_flux<false>(q, options);

  const auto   star = sph::acoustic_contact(0.3, 2.0 - 0.4, 3.0, -0.1, 1.0 + 0.2, 8.0);
  const double w    = 2.0 * q.vol_i * q.vol_j * q.g;
  const double zs   = q.zs_i + q.zs_j;
  const double t_y  = (q.zs_j * 0.25 + q.zs_i * -0.15 + q.zs_i * q.zs_j * (0.5 - -0.2)) / zs;
  const double v_y  = (q.zs_i * -0.2 + q.zs_j * 0.5 + -0.15 - 0.25) / zs;
  EXPECT_NEAR(f.force[0], -w * star.pressure, 1e-14 * w);
  EXPECT_NEAR(f.force[1], w * t_y, 1e-14 * w);
  EXPECT_NEAR(f.v_star[0], star.velocity, 1e-14);
  EXPECT_NEAR(f.v_star[1], v_y, 1e-14);
  EXPECT_NEAR(f.power, f.force[0] * star.velocity + f.force[1] * v_y, 1e-14 * w);

  // Unbonded (different bodies): no shear traction, the mean tangential velocity; tension
  // is cut off.
  auto u     = q;
  u.unbonded = 1.0;
  const auto fu = sph::solid_pair_flux<false>(u, options);
  EXPECT_NEAR(fu.force[1], 0.0, 1e-300);
  EXPECT_NEAR(fu.v_star[1], 0.5 * (-0.2 + 0.5), 1e-15);
  EXPECT_NEAR(fu.force[0], -w * std::max(star.pressure, 0.0), 1e-14 * w);
  // No shear strength on either side (two fluids): the same.
  auto z  = q;
  z.zs_i  = 0.0;
  z.zs_j  = 0.0;
  const auto fz = sph::solid_pair_flux<false>(z, options);
  EXPECT_NEAR(fz.v_star[1], 0.5 * (-0.2 + 0.5), 1e-15);
  EXPECT_NEAR(fz.force[1], 0.0, 1e-300);
}

TEST(PairKernels, FirstOrderFluidFluxIsTheAcousticContact)
{
  std::mt19937 rng(3);
  auto         q = random_pair(rng);
  q.unbonded     = 0.0;
  const sph::FluidFluxOptions options{false, false, false, 0.0};
  const auto                  f    = sph::fluid_pair_flux<false, 2>(q, options);
  const double                u_i  = q.v_i[0] * q.e[0] + q.v_i[1] * q.e[1];
  const double                u_j  = q.v_j[0] * q.e[0] + q.v_j[1] * q.e[1];
  const auto                  star = sph::acoustic_contact(u_i, q.p_i, q.rho_i * q.c_i, u_j, q.p_j, q.rho_j * q.c_j);
  const double                w    = 2.0 * q.vol_i * q.vol_j * q.g;
  for (unsigned int c = 0; c < 2; ++c)
    EXPECT_NEAR(f.force[c], -w * star.pressure * q.e[c], 1e-14 * w * std::abs(star.pressure));
  EXPECT_NEAR(f.power, -w * star.pressure * star.velocity, 1e-13 * std::abs(f.power));
  EXPECT_NEAR(f.density_rate_i, 2.0 * q.rho_i * q.vol_j * (u_i - star.velocity) * q.g,
              1e-13 * std::abs(f.density_rate_i));
  EXPECT_NEAR(f.density_rate_j, 2.0 * q.rho_j * q.vol_i * (star.velocity - u_j) * q.g,
              1e-13 * std::abs(f.density_rate_j));

  // Seen from j (i and j exchanged, e reversed): the opposite force (momentum is conserved
  // pair by pair) at the same contact velocity U* e, so the opposite power (sum_i Q_i = 0: the
  // kinetic energy's work returns to the internal energy).
  auto s = q;
  std::swap(s.v_i, s.v_j);
  std::swap(s.p_i, s.p_j);
  std::swap(s.c_i, s.c_j);
  std::swap(s.rho_i, s.rho_j);
  std::swap(s.vol_i, s.vol_j);
  s.e           = {-q.e[0], -q.e[1]};
  const auto fj = sph::fluid_pair_flux<false, 2>(s, options);
  for (unsigned int c = 0; c < 2; ++c)
    EXPECT_NEAR(fj.force[c], -f.force[c], 1e-14 * w * std::abs(star.pressure));
  EXPECT_NEAR(fj.power, -f.power, 1e-13 * std::abs(f.power));

  // Different bodies in tension carry nothing; in compression the same as bonded.
  auto t     = q;
  t.p_i      = -1.0;
  t.p_j      = -2.0;
  t.v_i      = {0.0, 0.0};
  t.v_j      = {0.0, 0.0};
  t.unbonded = 1.0;
  const auto ft = sph::fluid_pair_flux<false, 2>(t, options);
  EXPECT_NEAR(ft.force[0], 0.0, 1e-300);
  EXPECT_NEAR(ft.force[1], 0.0, 1e-300);
  auto c       = q;
  c.unbonded   = 1.0;
  const auto fc = sph::fluid_pair_flux<false, 2>(c, options);
  if (star.pressure > 0.0)
    {
      EXPECT_NEAR(fc.force[0], f.force[0], 1e-300);
    }
}

TEST(PairKernels, SecondOrderReconstructsALinearFieldExactly)
{
  // p = 1 + G . x and v = A x, uniform gradients: both particles reconstruct to the contact
  // point the same values, p(x_mid) and v(x_mid) . e, and the contact solution is that state.
  const std::array<double, 2> G{3.0, -2.0};
  const std::array<double, 4> A{0.5, 0.2, -0.1, 0.3}; // A[a * 2 + b] = d v_a / d x_b
  const std::array<double, 2> x_i{0.1, 0.2}, x_j{0.115, 0.21};
  sph::FluidPair<2, double>   q;
  const double                dx = x_j[0] - x_i[0], dy = x_j[1] - x_i[1];
  q.d = std::hypot(dx, dy);
  q.e = {dx / q.d, dy / q.d};
  q.g = 50.0;
  const auto p_at = [&](const std::array<double, 2> &x) { return 1.0 + G[0] * x[0] + G[1] * x[1]; };
  const auto v_at = [&](const std::array<double, 2> &x) {
    return std::array<double, 2>{A[0] * x[0] + A[1] * x[1], A[2] * x[0] + A[3] * x[1]};
  };
  q.p_i = p_at(x_i);
  q.p_j = p_at(x_j);
  q.v_i = v_at(x_i);
  q.v_j = v_at(x_j);
  q.c_i = q.c_j = 2.0;
  q.rho_i       = 1.0;
  q.rho_j       = 1.5;
  q.vol_i = q.vol_j = 1e-4;
  q.grad_p_i = q.grad_p_j = G;
  q.grad_v_i = q.grad_v_j = A;
  q.contact_radius        = 1.0;
  q.unbonded              = 0.0;
  const std::array<double, 2> mid{0.5 * (x_i[0] + x_j[0]), 0.5 * (x_i[1] + x_j[1])};
  const double                p_mid = p_at(mid);
  const auto                  v_mid = v_at(mid);
  const double                u_mid = v_mid[0] * q.e[0] + v_mid[1] * q.e[1];
  for (const bool minmod : {false, true})
    {
      const auto   f = sph::fluid_pair_flux<true, 2>(q, sph::FluidFluxOptions{minmod, false, false, 0.0});
      const double w = 2.0 * q.vol_i * q.vol_j * q.g;
      // f = -w p* e: p* = p_mid; the power f . U* e = -w p* U*: U* = u_mid.
      EXPECT_NEAR(-f.force[0] / (w * q.e[0]), p_mid, 1e-12);
      EXPECT_NEAR(f.power / (-w * p_mid), u_mid, 1e-12);
    }
}
