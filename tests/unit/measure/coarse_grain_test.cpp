// Known answers of the coarse graining: kernel normalisation, a random packing of known phi,
// a lattice moving at constant velocity.
#include "granjump/measure/coarse_grain.h"

#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "granjump/core/errors.h"
#include "synthetic.h"

namespace granjump::measure {
namespace {

// int_a^b f(x) dx by GSL adaptive quadrature.
template <class F>
double integrate(F f, double a, double b) {
  gsl_function gf;
  gf.function = [](double x, void* p) { return (*static_cast<F*>(p))(x); };
  gf.params = &f;
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(500);
  double result = 0, err = 0;
  gsl_integration_qags(&gf, a, b, 1e-13, 1e-11, 500, ws, &result, &err);
  gsl_integration_workspace_free(ws);
  return result;
}

TEST(LucyKernel, IntegratesToOneIn2dAnd3d) {
  for (double c : {0.01, 0.1, 2.5}) {
    EXPECT_NEAR(integrate([c](double r) { return 2 * pi * r * lucy_kernel_2d(r, c); }, 0, c), 1.0, 1e-10);
    EXPECT_NEAR(integrate([c](double r) { return 4 * pi * r * r * lucy_kernel_3d(r, c); }, 0, c), 1.0, 1e-10);
    EXPECT_NEAR(integrate([c](double r) { return 2 * pi * r * lucy_kernel_3d_projected(r, c); }, 0, c), 1.0, 1e-9);
    EXPECT_EQ(lucy_kernel_2d(c, c), 0.0);
    EXPECT_EQ(lucy_kernel_3d(1.5 * c, c), 0.0);
  }
}

TEST(LucyKernel, CentralValuesAndShape) {
  const double c = 0.1;
  EXPECT_NEAR(lucy_kernel_2d(0, c), 5 / (pi * c * c), 1e-9);
  EXPECT_NEAR(lucy_kernel_3d(0, c), 105 / (16 * pi * c * c * c), 1e-9);
  // (1 + 3q)(1 - q)^3 at q = 1/2: 2.5 / 8.
  EXPECT_NEAR(lucy_kernel_2d(0.05, c) / lucy_kernel_2d(0, c), 2.5 / 8, 1e-12);
}

TEST(LucyKernel, ProjectedClosedFormMatchesQuadratureAlongTheWidth) {
  const double c = 0.1;
  for (double rho : {0.0, 0.013, 0.05, 0.08, 0.0999}) {
    const double half = std::sqrt(c * c - rho * rho);
    const double numeric =
        2 * integrate([&](double s) { return lucy_kernel_3d(std::hypot(rho, s), c); }, 0, half);
    EXPECT_NEAR(lucy_kernel_3d_projected(rho, c), numeric, 1e-9 * lucy_kernel_3d_projected(0, c)) << rho;
  }
}

TEST(LucyKernel, FractionAboveTheBase) {
  const double c = 0.1;
  for (auto dim : {Dimension::two_d, Dimension::three_d}) {
    EXPECT_NEAR(kernel_fraction_above_base(dim, 0, c), 0.5, 1e-9);
    EXPECT_EQ(kernel_fraction_above_base(dim, c, c), 1.0);
    // Symmetry: f(z) + f(-z) = 1.
    EXPECT_NEAR(kernel_fraction_above_base(dim, 0.03, c) + kernel_fraction_above_base(dim, -0.03, c), 1.0, 1e-9);
    EXPECT_GT(kernel_fraction_above_base(dim, 0.05, c), kernel_fraction_above_base(dim, 0.02, c));
  }
}

// Over the nodes at least one support from every edge of the packing: the mean, the worst height
// of the along-x averaged profile phi(z) (the packing is homogeneous along x), the worst node.
struct PhiStats {
  double mean = 0, worst_row = 0, worst_node = 0;
  int nodes = 0;
};
PhiStats interior_phi(const CoarseFields& f, double x_lo, double x_hi, double z_lo, double z_hi, double truth) {
  PhiStats s;
  for (std::size_t k = 0; k < f.grid.nz; ++k) {
    const double z = f.grid.z(k);
    if (z < z_lo || z > z_hi) continue;
    double row = 0;
    int n = 0;
    for (std::size_t i = 0; i < f.grid.nx; ++i) {
      const double x = f.grid.x(i);
      if (x < x_lo || x > x_hi) continue;
      const double phi = f.phi[f.grid.at(i, k)];
      row += phi, ++n;
      s.worst_node = std::max(s.worst_node, std::abs(phi / truth - 1));
    }
    s.mean += row, s.nodes += n;
    s.worst_row = std::max(s.worst_row, std::abs(row / n / truth - 1));
  }
  s.mean /= s.nodes;
  return s;
}

TEST(CoarseGrain, RandomPackingOfKnownPhi2d) {
  const double d = 0.04, r = 0.02, s = 0.05, c = 2.5 * d;  // phi = pi r^2 / s^2 = 0.503 (areal)
  const double truth = pi * r * r / (s * s);
  std::mt19937_64 rng(7);
  SnapshotSet set;
  set.dim = Dimension::two_d;
  for (int t = 0; t < 10; ++t)
    set.snapshots.push_back(testing::stratified_packing(
        false, r, s, 0, 3, 1, [](double) { return 1.0; }, [](double) { return 0.0; }, rng));
  CoarseGrainOptions o;
  o.support_m = c, o.spacing_m = 0.25 * d, o.x_min_m = 0, o.x_max_m = 3;
  const CoarseFields f = coarse_grain(set, o);
  const PhiStats st = interior_phi(f, c, 3 - c, c, 1.0 - c, truth);
  EXPECT_GT(st.nodes, 10000);
  EXPECT_NEAR(st.mean / truth, 1.0, 0.01);
  EXPECT_LT(st.worst_row, 0.01) << "phi(z) within 1 % at every interior height";
  EXPECT_LT(st.worst_node, 0.1) << "no interior node far off";
  // Near the base, uncorrected, the kernel is cut off: phi at z = 0 reads about half.
  EXPECT_NEAR(f.phi[f.grid.at(f.grid.nx / 2, 0)] / truth, 0.5, 0.1);
}

TEST(CoarseGrain, BoundaryCorrectionRestoresPhiAtTheBase) {
  const double d = 0.04, r = 0.02, s = 0.05, c = 2.5 * d;
  std::mt19937_64 rng(11);
  SnapshotSet set;
  set.dim = Dimension::two_d;
  for (int t = 0; t < 10; ++t)
    set.snapshots.push_back(testing::stratified_packing(
        false, r, s, 0, 3, 1, [](double) { return 1.0; }, [](double) { return 0.0; }, rng));
  CoarseGrainOptions o;
  o.support_m = c, o.spacing_m = 0.25 * d, o.x_min_m = 0, o.x_max_m = 3, o.boundary_correction = true;
  const CoarseFields f = coarse_grain(set, o);
  // Depth integral of phi over the layer equals the grains' area per unit length (mass conservation),
  // with the correction; the grains' centres start at z = r, so compare with the actual areas.
  double area = 0;
  for (const auto& snap : set.snapshots)
    for (const auto& g : snap.grains)
      if (g.x > 1 && g.x < 2) area += pi * g.r * g.r;
  area /= 10.0;  // per snapshot, over 1 m of chute
  double column_integral = 0;
  int columns = 0;
  for (std::size_t i = 0; i < f.grid.nx; ++i) {
    if (f.grid.x(i) < 1.2 || f.grid.x(i) > 1.8) continue;
    double sum = 0;
    for (std::size_t k = 0; k + 1 < f.grid.nz; ++k)
      sum += 0.5 * (f.phi[f.grid.at(i, k)] + f.phi[f.grid.at(i, k + 1)]) * f.grid.dz_m;
    column_integral += sum, ++columns;
  }
  column_integral /= columns;
  // Uncorrected the integral is exact (the kernel integrates to one); corrected it adds back what the
  // kernel put below the base, so it exceeds the area by at most that share.
  EXPECT_GT(column_integral / area, 1.0);
  EXPECT_LT(column_integral / area, 1.03);
  // And phi at the base node now reads near the interior value (the centres start at z = r, so a little low).
  EXPECT_NEAR(f.phi[f.grid.at(f.grid.nx / 2, 0)] / (pi * r * r / (s * s)), 1.0, 0.2);
}

TEST(CoarseGrain, RandomPackingOfKnownPhi3dAveragedAcrossTheWidth) {
  const double d = 0.04, r = 0.02, s = 0.045, c = 2.5 * d;
  const double truth = 4.0 / 3.0 * pi * r * r * r / (s * s * s);  // 0.368
  const int ny = 9;
  std::mt19937_64 rng(3);
  SnapshotSet set;
  set.dim = Dimension::three_d;
  for (int t = 0; t < 10; ++t)
    set.snapshots.push_back(testing::stratified_packing(
        true, r, s, 0, 2, ny, [](double) { return 0.6; }, [](double) { return 0.0; }, rng));
  CoarseGrainOptions o;
  o.support_m = c, o.spacing_m = 0.25 * d, o.x_min_m = 0, o.x_max_m = 2, o.width_m = ny * s;
  const CoarseFields f = coarse_grain(set, o);
  const PhiStats st = interior_phi(f, c, 2 - c, c, 0.6 - c, truth);
  EXPECT_GT(st.nodes, 3000);
  EXPECT_NEAR(st.mean / truth, 1.0, 0.01);
  EXPECT_LT(st.worst_row, 0.01);
  EXPECT_LT(st.worst_node, 0.1);
}

TEST(CoarseGrain, LatticeAtConstantVelocityGivesThatVelocity) {
  for (auto dim : {Dimension::two_d, Dimension::three_d}) {
    SnapshotSet set;
    set.dim = dim;
    Snapshot snap;
    // Polydisperse grains on a lattice: mass weighting must not matter for a uniform velocity.
    for (int i = 0; i < 60; ++i)
      for (int k = 0; k < 8; ++k) {
        Grain g;
        g.r = 0.017 + 0.006 * ((i * 7 + k * 3) % 5) / 4.0;
        g.x = 0.04 * i + 0.02, g.z = 0.04 * k + 0.02, g.y = 0.02;
        g.vx = 1.7, g.vz = -0.3;
        snap.grains.push_back(g);
      }
    set.snapshots = {snap, snap};
    CoarseGrainOptions o;
    o.support_m = 0.1, o.spacing_m = 0.01, o.x_min_m = 0, o.x_max_m = 2.4, o.width_m = 0.04;
    const CoarseFields f = coarse_grain(set, o);
    int nodes = 0;
    for (std::size_t n = 0; n < f.phi.size(); ++n)
      if (f.mass_weight[n] > 0) {
        ++nodes;
        ASSERT_NEAR(f.ux[n], 1.7, 1e-12);
        ASSERT_NEAR(f.uz[n], -0.3, 1e-12);
      }
    EXPECT_GT(nodes, 9000);  // the nodes within c of a grain: 241 columns x 41 rows at most
    for (double v : f.slip_grain)
      if (std::isfinite(v)) {
        EXPECT_NEAR(v, 1.7, 1e-12);
      }
  }
}

TEST(CoarseGrain, OnlyNodesNearGrainsAreComputedAndTheGridStopsAboveTheFlow) {
  SnapshotSet set;
  set.dim = Dimension::two_d;
  Snapshot snap;
  Grain g;
  g.r = 0.02, g.x = 1.0, g.z = 0.3;
  snap.grains.push_back(g);
  set.snapshots = {snap};
  CoarseGrainOptions o;
  o.support_m = 0.1, o.spacing_m = 0.01, o.x_min_m = 0, o.x_max_m = 2;
  const CoarseFields f = coarse_grain(set, o);
  EXPECT_EQ(f.grid.nz, 41u);  // up to z = 0.3 + c
  // A grain touches the nodes inside its support only: pi c^2 / spacing^2 ~ 314 of them.
  EXPECT_NEAR(static_cast<double>(f.kernel_evaluations), pi * 0.1 * 0.1 / (0.01 * 0.01), 15);
  // Its area is conserved: the node sum times the cell area is pi r^2.
  double sum = 0;
  for (double v : f.phi) sum += v;
  EXPECT_NEAR(sum * 0.01 * 0.01, pi * 0.02 * 0.02, 1e-3 * pi * 0.02 * 0.02);
}

TEST(CoarseGrain, RejectsBadOptions) {
  SnapshotSet set;
  set.dim = Dimension::three_d;
  set.snapshots.resize(1);
  CoarseGrainOptions o;
  o.support_m = 0.1, o.spacing_m = 0.01, o.x_min_m = 0, o.x_max_m = 1;
  EXPECT_THROW(coarse_grain(set, o), InputError);  // 3-D without width
  o.width_m = 0.4, o.support_m = -1;
  EXPECT_THROW(coarse_grain(set, o), InputError);
}

}  // namespace
}  // namespace granjump::measure
