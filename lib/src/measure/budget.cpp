// The jump's control-volume momentum budget from snapshots and contact side files; see budget.h.
#include "granjump/measure/budget.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "granjump/core/errors.h"
#include "granjump/core/flow.h"
#include "granjump/measure/measure.h"
#include "granjump/measure/stress_cg.h"

namespace granjump::measure {

void BudgetOptions::validate() const {
  auto fin = [](double v) { return std::isfinite(v); };
  if (!(fin(x_start_m) && fin(x_end_m) && x_end_m > x_start_m))
    throw InputError(fmt::format("momentum budget between x = {} and {} m: expected finite x1 < x2 (--budget-between)",
                                 x_start_m, x_end_m));
  if (!(fin(slope_deg) && slope_deg > -90 && slope_deg < 90))
    throw InputError(fmt::format("slope = {} deg: expected -90 < slope < 90 deg", slope_deg));
  if (!(fin(support_m) && support_m > 0))
    throw InputError(fmt::format("kernel support = {} m: expected > 0 m", support_m));
  if (!(fin(spacing_m) && spacing_m > 0))
    throw InputError(fmt::format("node spacing = {} m: expected > 0 m", spacing_m));
  if (!(fin(rho_p_kg_m3) && rho_p_kg_m3 > 0))
    throw InputError(fmt::format("rho_p = {} kg/m^3: expected > 0 kg/m^3", rho_p_kg_m3));
  if (!(fin(phi_lim) && phi_lim > 0 && phi_lim < 1))
    throw InputError(fmt::format("phi_lim = {}: expected 0 < phi_lim < 1", phi_lim));
}

namespace {

// Trapezoid of f over [0, top] on nodes z (uniform, z[0] <= 0), linear in the last partial cell.
double integrate_from_base(const std::vector<double>& z, const std::vector<double>& f, double top) {
  double sum = 0;
  for (std::size_t k = 0; k + 1 < z.size(); ++k) {
    double z0 = z[k], z1 = z[k + 1], f0 = f[k], f1 = f[k + 1];
    if (z1 <= 0) continue;
    if (z0 >= top) break;
    if (z0 < 0) f0 = f0 + (f1 - f0) * (0 - z0) / (z1 - z0), z0 = 0;  // from the base
    if (z1 > top) f1 = f0 + (f1 - f0) * (top - z0) / (z1 - z0), z1 = top;
    sum += 0.5 * (f0 + f1) * (z1 - z0);
  }
  return sum;
}

double trapezoid(const std::vector<double>& z, const std::vector<double>& f) {
  double sum = 0;
  for (std::size_t k = 0; k + 1 < z.size(); ++k) sum += 0.5 * (f[k] + f[k + 1]) * (z[k + 1] - z[k]);
  return sum;
}

BudgetEnd measure_end(const SnapshotSet& set, const std::vector<ContactSnapshot>* contacts, double x,
                      const KernelMarginal& kernel, const PlaneOptions& po, const BudgetOptions& o) {
  const double c = o.support_m, g = gravity_m_s2, cz = std::cos(degrees_to_radians(o.slope_deg));
  double z_top = 0;
  for (const auto& s : set.snapshots)
    for (const auto& gr : s.grains)
      if (std::abs(gr.x - x) < c) z_top = std::max(z_top, gr.z);
  BudgetEnd e;
  e.x_m = x;
  std::vector<std::array<double, 2>> points;
  for (double z = -c; z <= z_top + c + 1e-12; z += o.spacing_m) points.push_back({x, z}), e.z_m.push_back(z);
  const std::size_t nz = points.size();
  std::vector<double> rho(nz, 0), phi(nz, 0), jx(nz, 0), jz(nz, 0), pxx(nz, 0), pzz(nz, 0);
  PlaneFlux mean{};
  const double inv_t = 1.0 / static_cast<double>(set.snapshots.size());
  for (std::size_t s = 0; s < set.snapshots.size(); ++s) {
    const ContactSnapshot* cs = contacts ? &(*contacts)[s] : nullptr;
    const auto pts = stress_at(set.snapshots[s], cs, points, po);
    for (std::size_t k = 0; k < nz; ++k) {
      rho[k] += pts[k].rho * inv_t, phi[k] += pts[k].phi * inv_t;
      jx[k] += pts[k].jx * inv_t, jz[k] += pts[k].jz * inv_t;
      pxx[k] += (pts[k].kxx + pts[k].cxx) * inv_t, pzz[k] += (pts[k].kzz + pts[k].czz) * inv_t;
    }
    const PlaneFlux f = plane_flux(set.snapshots[s], cs, Axis::x, x, kernel, po);
    e.flux_x_per_snapshot.push_back(f.kinetic_nn + f.contact_nn);
    e.flux_z_per_snapshot.push_back(f.kinetic_tn + f.contact_tn);
    mean.mass += f.mass * inv_t, mean.kinetic_nn += f.kinetic_nn * inv_t, mean.kinetic_tn += f.kinetic_tn * inv_t;
    mean.kinetic_tt += f.kinetic_tt * inv_t, mean.contact_nn += f.contact_nn * inv_t;
    mean.contact_tn += f.contact_tn * inv_t, mean.contact_tt += f.contact_tt * inv_t;
  }
  std::vector<double> u(nz, 0), ux2(nz, 0), uz2(nz, 0);
  for (std::size_t k = 0; k < nz; ++k)
    if (rho[k] > 0) u[k] = jx[k] / rho[k], ux2[k] = jx[k] * jx[k] / rho[k], uz2[k] = jz[k] * jz[k] / rho[k];
  // pxx, pzz: kinetic part about the mean velocity
  for (std::size_t k = 0; k < nz; ++k) pxx[k] -= ux2[k], pzz[k] -= uz2[k];
  // free surface: first downward crossing of phi_lim above the lowest node z >= 0 with phi >= phi_lim
  std::size_t k = 0;
  while (k < nz && (e.z_m[k] < -1e-12 || phi[k] < o.phi_lim)) ++k;
  if (k == nz)
    throw InputError(
        fmt::format("momentum budget: the section x = {:.4g} m holds no flow (phi < phi_lim = {} at every "
                    "height): move the control volume (--budget-between)",
                    x, o.phi_lim));
  while (k < nz && phi[k] >= o.phi_lim) ++k;
  e.h_m = k == nz ? e.z_m.back() : e.z_m[k - 1] + (phi[k - 1] - o.phi_lim) / (phi[k - 1] - phi[k]) * o.spacing_m;
  e.mass_holdup = integrate_from_base(e.z_m, rho, e.h_m);
  e.u_m_s = integrate_from_base(e.z_m, u, e.h_m) / e.h_m;
  e.phi = integrate_from_base(e.z_m, phi, e.h_m) / e.h_m;
  e.momentum_flux = trapezoid(e.z_m, ux2);
  e.kinetic_stress_xx = mean.kinetic_nn - e.momentum_flux;
  e.kinetic_stress_zz = mean.kinetic_tt - trapezoid(e.z_m, uz2);
  e.momentum_flux_z = mean.kinetic_tn;
  const double mass_all = trapezoid(e.z_m, rho), mass_flux = trapezoid(e.z_m, jx);
  e.shape_factor = mass_flux != 0 ? mass_all * e.momentum_flux / (mass_flux * mass_flux) : 0;
  e.flux_over_closure = e.mass_holdup > 0 && e.u_m_s != 0 ? e.momentum_flux / (e.mass_holdup * e.u_m_s * e.u_m_s) : 0;
  e.rho = rho, e.u_m_s_profile = u, e.phi_profile = phi;
  if (contacts) {
    e.contact_xx = mean.contact_nn, e.contact_zz = mean.contact_tt, e.contact_zx = mean.contact_tn;
    const double sxx = e.kinetic_stress_xx + *e.contact_xx, szz = e.kinetic_stress_zz + *e.contact_zz;
    if (szz > 0) e.k = sxx / szz;
    if (e.mass_holdup > 0) e.k_hydrostatic = sxx / (0.5 * g * cz * e.mass_holdup * e.h_m);  // (k/2) rho g cos h^2
    e.pxx = pxx, e.pzz = pzz;
  }
  return e;
}

}  // namespace

MomentumBudget momentum_budget(const SnapshotSet& set, const std::vector<ContactSnapshot>* contacts,
                               const std::string& missing, const BudgetOptions& o) {
  o.validate();
  if (set.snapshots.empty()) throw InputError(fmt::format("{}: no snapshots", set.source));
  if (contacts && contacts->size() != set.snapshots.size())
    throw InputError(
        fmt::format("momentum budget: {} contact side files for {} snapshots", contacts->size(), set.snapshots.size()));
  MomentumBudget b;
  b.dim = set.dim;
  const bool three_d = set.dim == Dimension::three_d;
  b.force_unit = three_d ? "N/m" : "N";
  b.mass_unit = three_d ? "kg/m" : "kg";
  b.slope_deg = o.slope_deg, b.support_m = o.support_m;
  b.x_start_m = o.x_start_m, b.x_end_m = o.x_end_m, b.length_m = o.x_end_m - o.x_start_m;
  b.snapshots = set.snapshots.size();
  b.contacts = contacts != nullptr;
  b.contacts_missing = contacts ? "" : missing;
  const KernelMarginal kernel(set.dim, o.support_m);
  PlaneOptions po;
  po.dim = set.dim, po.support_m = o.support_m, po.rho_p_kg_m3 = o.rho_p_kg_m3, po.width_m = o.width_m;
  po.volume_fraction_2d = o.volume_fraction_2d, po.slab_thickness_m = o.slab_thickness_m;
  b.start = measure_end(set, contacts, o.x_start_m, kernel, po, o);
  b.end = measure_end(set, contacts, o.x_end_m, kernel, po, o);

  const double inv_t = 1.0 / static_cast<double>(b.snapshots);
  RegionSums mean{};
  std::vector<double> t, p, pz;
  std::vector<RegionSums> per;
  double contacts_total = 0;
  for (std::size_t s = 0; s < b.snapshots; ++s) {
    const ContactSnapshot* cs = contacts ? &(*contacts)[s] : nullptr;
    const RegionSums r = region_sums(set.snapshots[s], cs, o.x_start_m, o.x_end_m, kernel, po);
    mean.mass += r.mass * inv_t, mean.base_fx += r.base_fx * inv_t, mean.base_fz += r.base_fz * inv_t;
    mean.wall_fx += r.wall_fx * inv_t, mean.wall_fz += r.wall_fz * inv_t;
    b.base_contacts_per_snapshot += static_cast<double>(r.base_contacts) * inv_t;
    if (cs) contacts_total += static_cast<double>(cs->contacts.size());
    t.push_back(set.snapshots[s].time_s), p.push_back(r.momentum_x), pz.push_back(r.momentum_z);
    per.push_back(r);
  }
  b.contacts_per_snapshot = contacts_total * inv_t;
  const double zeta = degrees_to_radians(o.slope_deg), g = gravity_m_s2;
  b.held_mass = mean.mass;
  b.held_mass_trapezoid = b.length_m * 0.5 * (b.start.mass_holdup + b.end.mass_holdup);

  // Along the slope (paper sec. 4.3; manuals/theory.md sec. 3): fluxes in minus out, weight, base, walls.
  b.flux_in = b.start.momentum_flux;
  b.flux_out = -b.end.momentum_flux;
  b.kinetic_stress = b.start.kinetic_stress_xx - b.end.kinetic_stress_xx;
  b.gravity = g * std::sin(zeta) * b.held_mass;
  b.gravity_normal = -g * std::cos(zeta) * b.held_mass;
  b.flux_normal = b.start.momentum_flux_z - b.end.momentum_flux_z;
  // -dP/dt: least-squares slope of the control volume's momentum over the snapshot times [force_unit]
  const bool times_are_seconds = set.source_kind != "csv directory";
  auto minus_slope = [&](const std::vector<double>& y) -> std::optional<double> {
    if (!times_are_seconds || b.snapshots < 2) return std::nullopt;
    double tm = 0, ym = 0;
    for (std::size_t s = 0; s < t.size(); ++s)
      tm += t[s] / static_cast<double>(t.size()), ym += y[s] / static_cast<double>(t.size());
    double stt = 0, sty = 0;
    for (std::size_t s = 0; s < t.size(); ++s) stt += (t[s] - tm) * (t[s] - tm), sty += (t[s] - tm) * (y[s] - ym);
    if (!(stt > 0)) return std::nullopt;
    return -sty / stt;
  };
  b.storage = minus_slope(p);
  b.storage_normal = minus_slope(pz);
  if (!b.storage)
    b.warnings.push_back(times_are_seconds ? "one snapshot: the storage term -dP/dt is not measured (taken as 0)"
                                           : "snapshot times are file indices (a bare CSV directory): the storage term "
                                             "-dP/dt is not measured (taken as 0)");
  if (contacts) {
    b.contact_stress = *b.start.contact_xx - *b.end.contact_xx;
    b.base_shear = mean.base_fx;
    b.other_walls = mean.wall_fx;
    b.base_normal = mean.base_fz;
    b.flux_normal += *b.start.contact_zx - *b.end.contact_zx;
    b.residual = b.flux_in + b.flux_out + b.kinetic_stress + *b.contact_stress + b.gravity + *b.base_shear +
                 *b.other_walls + b.storage.value_or(0.0);
    if (b.flux_in > 0) b.residual_over_flux_in = *b.residual / b.flux_in;
    b.residual_normal =
        b.flux_normal + b.gravity_normal + *b.base_normal + mean.wall_fz + b.storage_normal.value_or(0.0);
    // the snapshot mean's standard error: the budget of each snapshot (its own fluxes, weight and wall forces)
    if (b.snapshots >= 2) {
      const double sx = std::sin(zeta) * g, sz = std::cos(zeta) * g, n = static_cast<double>(b.snapshots);
      double mx = 0, mz = 0, qx = 0, qz = 0;
      for (std::size_t s = 0; s < b.snapshots; ++s) {
        const double rx = b.start.flux_x_per_snapshot[s] - b.end.flux_x_per_snapshot[s] + sx * per[s].mass +
                          per[s].base_fx + per[s].wall_fx;
        const double rz = b.start.flux_z_per_snapshot[s] - b.end.flux_z_per_snapshot[s] - sz * per[s].mass +
                          per[s].base_fz + per[s].wall_fz;
        mx += rx / n, mz += rz / n, qx += rx * rx / n, qz += rz * rz / n;
      }
      b.residual_standard_error = std::sqrt(std::max(0.0, qx - mx * mx) * n / (n - 1) / n);
      b.residual_normal_standard_error = std::sqrt(std::max(0.0, qz - mz * mz) * n / (n - 1) / n);
    }
    if (*b.base_normal > 0) b.mu_eff = -*b.base_shear / *b.base_normal;
    if (b.base_contacts_per_snapshot == 0)
      b.warnings.push_back("the contact side files hold no base contact (j = -1) in the control volume");
  }
  return b;
}

namespace {

std::string num(double v) { return fmt::format("{:.6g}", v); }
std::string opt(const std::optional<double>& v, const char* missing = "unavailable") {
  return v ? num(*v) : std::string(missing);
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json end_json(const BudgetEnd& e) {
  return {{"x_m", e.x_m},
          {"h_m", e.h_m},
          {"u_m_s", e.u_m_s},
          {"phi", e.phi},
          {"mass_holdup", e.mass_holdup},
          {"momentum_flux", e.momentum_flux},
          {"kinetic_stress_xx", e.kinetic_stress_xx},
          {"kinetic_stress_zz", e.kinetic_stress_zz},
          {"contact_stress_xx", optional_json(e.contact_xx)},
          {"contact_stress_zz", optional_json(e.contact_zz)},
          {"contact_stress_zx", optional_json(e.contact_zx)},
          {"shape_factor", e.shape_factor},
          {"flux_over_closure", e.flux_over_closure},
          {"k", optional_json(e.k)},
          {"k_hydrostatic", optional_json(e.k_hydrostatic)},
          {"profile",
           {{"z_m", e.z_m},
            {"rho", e.rho},
            {"u_m_s", e.u_m_s_profile},
            {"phi", e.phi_profile},
            {"pxx", e.pxx},
            {"pzz", e.pzz}}}};
}

}  // namespace

std::string MomentumBudget::to_json() const {
  nlohmann::json j;
  const bool three_d = dim == Dimension::three_d;
  j["units"] = {{"force", force_unit},
                {"mass", mass_unit},
                {"mass_holdup", three_d ? "kg/m^2" : "kg/m"},
                {"stress_profile", three_d ? "Pa" : "N/m"},
                {"per", three_d ? "unit width (width average)" : "plane of grains (2-D)"}};
  j["equation"] = "paper sec. 4.3 (augmented Belanger, Mejean et al. 2017); manuals/theory.md sec. 3";
  j["control_volume"] = {{"x_start_m", x_start_m}, {"x_end_m", x_end_m}, {"length_m", length_m}};
  j["snapshots"] = snapshots;
  j["contacts"] = {{"available", contacts},
                   {"missing_reason", contacts ? nlohmann::json(nullptr) : nlohmann::json(contacts_missing)},
                   {"per_snapshot", contacts_per_snapshot},
                   {"base_contacts_in_volume_per_snapshot", base_contacts_per_snapshot}};
  j["start"] = end_json(start);
  j["end"] = end_json(end);
  j["held_mass"] = held_mass;
  j["held_mass_trapezoid"] = held_mass_trapezoid;
  j["x_momentum"] = {{"flux_in", flux_in},
                     {"flux_out", flux_out},
                     {"kinetic_stress", kinetic_stress},
                     {"contact_stress", optional_json(contact_stress)},
                     {"gravity", gravity},
                     {"base_shear", optional_json(base_shear)},
                     {"other_walls", optional_json(other_walls)},
                     {"storage", optional_json(storage)},
                     {"residual", optional_json(residual)},
                     {"residual_over_flux_in", optional_json(residual_over_flux_in)},
                     {"residual_standard_error", optional_json(residual_standard_error)}};
  j["z_momentum"] = {{"flux", flux_normal},
                     {"gravity", gravity_normal},
                     {"base_normal", optional_json(base_normal)},
                     {"storage", optional_json(storage_normal)},
                     {"residual", optional_json(residual_normal)},
                     {"residual_standard_error", optional_json(residual_normal_standard_error)}};
  j["mu_eff"] = optional_json(mu_eff);
  j["warnings"] = warnings;
  return j.dump(2);
}

std::string MomentumBudget::to_json_without_jump(const std::string& source, const std::string& reason) const {
  nlohmann::json j;
  j["source"] = source;
  j["jump"] = nullptr;
  j["jump_absent_reason"] = reason;
  j["budget"] = nlohmann::json::parse(to_json());
  return j.dump(2) + "\n";
}

BudgetOptions budget_options(const SnapshotSet& set, const MeasureOptions& m, double x1, double x2) {
  m.validate();
  BudgetOptions o;
  o.x_start_m = x1, o.x_end_m = x2;
  const auto slope = m.slope_deg ? m.slope_deg : set.slope_deg;
  if (!slope)
    throw InputError(
        fmt::format("{}: slope not given: expected slope_deg in snapshots.toml or --slope-deg", set.source));
  o.slope_deg = *slope;
  const double d = m.d_m ? *m.d_m : set.d_m ? *set.d_m : set.mean_diameter_m();
  if (!(d > 0)) throw InputError(fmt::format("{}: grain diameter d = {} m: expected d > 0 m", set.source, d));
  o.support_m = m.support_over_d * d;
  o.spacing_m = m.spacing_over_d * d;
  o.rho_p_kg_m3 = m.rho_p_kg_m3 ? *m.rho_p_kg_m3 : set.rho_p_kg_m3.value_or(2500.0);
  o.phi_lim = m.phi_lim.value_or(phi_lim_default(set.dim));
  o.volume_fraction_2d = m.volume_fraction_2d;
  o.slab_thickness_m = d;
  if (set.dim == Dimension::three_d) {
    const auto w = m.width_m ? m.width_m : set.width_m;
    if (!w)
      throw InputError(
          fmt::format("{}: 3-D periodic width not given: expected width_m in snapshots.toml or --width", set.source));
    o.width_m = *w;
  }
  o.validate();
  return o;
}

std::string MomentumBudget::text_report() const {
  const std::string& F = force_unit;
  const std::string per = dim == Dimension::three_d ? "per unit width" : "per plane of grains";
  const char* no = "unavailable (no contacts)";
  std::string s;
  s += fmt::format("\nMomentum budget, x = {:.4f} .. {:.4f} m (L = {:.4f} m), {} [{}]\n", x_start_m, x_end_m, length_m,
                   per, F);
  s += "  along the slope; the balance the augmented Belanger closure models (paper sec. 4.3, manuals/theory.md sec. "
       "3)\n";
  if (!contacts) s += fmt::format("  contact terms unavailable: {}\n", contacts_missing);
  s += fmt::format("  {:<44} {:>14}\n", "term", fmt::format("[{}]", F));
  auto row = [&](const std::string& name, const std::string& v) { s += fmt::format("  {:<44} {:>14}\n", name, v); };
  row("momentum flux in, int rho u^2 dz at x1", num(flux_in));
  row("momentum flux out, -int rho u^2 dz at x2", num(flux_out));
  row("kinetic stress, int P^k_xx dz x1 - x2", num(kinetic_stress));
  row("contact stress, int P^c_xx dz x1 - x2", opt(contact_stress, no));
  row("weight, g sin(zeta) M_held", num(gravity));
  row("basal shear, base forces along x", opt(base_shear, no));
  row("other walls and gates", opt(other_walls, no));
  row("storage, -dP/dt", opt(storage, "not measured"));
  row("residual (sum)", opt(residual, no));
  if (residual_standard_error) row("  standard error of the snapshot mean", num(*residual_standard_error));
  if (residual_over_flux_in) row("  residual / flux in [%]", fmt::format("{:.3g}", 100 * *residual_over_flux_in));
  s += fmt::format("  normal to the base [{}]: weight {}, base normal force {}, fluxes {}, storage {}, residual {}", F,
                   num(gravity_normal), opt(base_normal, no), num(flux_normal), opt(storage_normal, "not measured"),
                   opt(residual_normal, no));
  s += residual_normal_standard_error ? fmt::format(" (standard error {})\n", num(*residual_normal_standard_error))
                                      : std::string("\n");
  s += fmt::format("  effective basal friction mu_eff = -T/N           {}\n", opt(mu_eff, no));
  const std::string mh = dim == Dimension::three_d ? "kg/m^2" : "kg/m";
  s += fmt::format("  held mass M_held {} {} (trapezoid of the ends' rho h: {} {}, ratio {:.4g})\n", num(held_mass),
                   mass_unit, num(held_mass_trapezoid), mass_unit,
                   held_mass_trapezoid > 0 ? held_mass / held_mass_trapezoid : 0.0);
  s += fmt::format("  {:<44} {:>12} {:>12}\n", "section", "start", "end");
  auto both = [&](const std::string& name, const std::string& a, const std::string& b2) {
    s += fmt::format("  {:<44} {:>12} {:>12}\n", name, a, b2);
  };
  both("x [m]", num(start.x_m), num(end.x_m));
  both("h [m] (phi_lim, unfiltered column)", num(start.h_m), num(end.h_m));
  both("u [m/s], phi [-]", num(start.u_m_s) + ", " + num(start.phi), num(end.u_m_s) + ", " + num(end.phi));
  both(fmt::format("rho h = int_0^h rho dz [{}]", mh), num(start.mass_holdup), num(end.mass_holdup));
  both("shape factor int rho int rho u^2 / (int rho u)^2", num(start.shape_factor), num(end.shape_factor));
  both("int rho u^2 dz / (rho h u^2) (closure's flux)", num(start.flux_over_closure), num(end.flux_over_closure));
  both("k = int P_xx dz / int P_zz dz", opt(start.k, "-"), opt(end.k, "-"));
  both("k_hydrostatic = int P_xx dz / (g cos rho h^2 / 2)", opt(start.k_hydrostatic, "-"), opt(end.k_hydrostatic, "-"));
  s += fmt::format("  {} snapshots", snapshots);
  if (contacts)
    s += fmt::format(", {:.1f} contacts per snapshot, {:.1f} base contacts in the volume", contacts_per_snapshot,
                     base_contacts_per_snapshot);
  s += "\n";
  for (const auto& w : warnings) s += fmt::format("  warning: {}\n", w);
  return s;
}

MomentumBudget momentum_budget(const SnapshotSet& set, const MeasureOptions& m, double x1, double x2) {
  std::string why;
  const auto contacts = read_contact_side_files(set, why);
  return momentum_budget(set, contacts ? &*contacts : nullptr, why, budget_options(set, m, x1, x2));
}

std::optional<ClosureTerms> closure_terms(const MomentumBudget& b) {
  if (!b.contacts || !b.start.k_hydrostatic || !b.end.k_hydrostatic || !b.base_shear || !b.residual ||
      !b.residual_standard_error)
    return std::nullopt;
  const double q1 = b.start.mass_holdup * b.start.u_m_s;
  const double weight_normal = gravity_m_s2 * std::cos(degrees_to_radians(b.slope_deg)) * b.held_mass;
  if (!(q1 > 0) || !(b.held_mass_trapezoid > 0) || !(weight_normal > 0) || !(b.flux_in > 0)) return std::nullopt;
  ClosureTerms t;
  t.k_in = *b.start.k_hydrostatic, t.k_out = *b.end.k_hydrostatic;
  t.flux_in = b.start.flux_over_closure;
  t.flux_out = b.end.momentum_flux * b.end.mass_holdup / (q1 * q1);
  t.holdup = b.held_mass / b.held_mass_trapezoid;
  t.mu = -*b.base_shear / weight_normal;
  t.residual = *b.residual / b.flux_in;
  t.residual_se = *b.residual_standard_error / b.flux_in;
  for (double v : {t.k_in, t.k_out, t.flux_in, t.flux_out, t.holdup, t.mu, t.residual, t.residual_se})
    if (!std::isfinite(v)) return std::nullopt;
  return t;
}

}  // namespace granjump::measure
