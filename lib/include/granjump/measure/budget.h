// The jump's momentum budget measured from particle snapshots (issue 16 item 2; manuals/measure.md
// "Momentum budget"): every term of the control-volume balance along the slope between two sections
// x1 (jump start) and x2 (jump end), the balance that the augmented Belanger closure models (paper sec. 4.3,
// Mejean et al. 2017; manuals/theory.md sec. 3):
//   [int (rho u^2 + P_xx) dz]_x1 - [...]_x2 + g sin(zeta) M_held + T_base + F_walls - dP/dt = residual
// with the coarse-grained fields of stress_cg.h (same Lucy kernel as phi). Depth integrals run over
// every z (the kernel's support below the base included), so that, for a steady flow and complete
// contact data, the residual vanishes up to the time average's noise. Without contact side files the
// kinetic and weight terms are still measured and the contact and base terms are reported missing.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "granjump/core/constants.h"
#include "granjump/measure/coarse_grain.h"
#include "granjump/measure/contacts.h"
#include "granjump/measure/snapshots.h"

namespace granjump::measure {

struct BudgetOptions {
  double x_start_m = 0, x_end_m = 0;  // the control volume
  double slope_deg = 0;
  double support_m = 0;  // Lucy kernel support c
  double spacing_m = 0;  // node spacing of the end columns along z
  double rho_p_kg_m3 = 2500;
  double width_m = 0;     // 3-D periodic width
  double phi_lim = 0.15;  // free surface of the end columns
  VolumeFraction2d volume_fraction_2d = VolumeFraction2d::areal;
  double slab_thickness_m = 0;  // 2-D slab mode: d
  void validate() const;        // InputError naming the value and its range
};

// One end section: the time-averaged column (nodes every spacing from z = -c to one support above the
// highest grain) and its depth integrals. Units: 2-D per plane of grains, 3-D per unit width (unit strings
// in MomentumBudget).
struct BudgetEnd {
  double x_m = 0;
  double h_m = 0, u_m_s = 0, phi = 0;  // free surface at phi_lim; plain depth averages over [0, h]
  double mass_holdup = 0;              // int_0^h rho dz [kg/m (2-D), kg/m^2 (3-D)], the closure's rho h
  double momentum_flux = 0;            // int rho u_x^2 dz, mean flow of the time-averaged fields [N, N/m]
  double kinetic_stress_xx = 0;        // int P^k_xx dz = int sum m v_x^2 psi dz - momentum_flux
  double kinetic_stress_zz = 0;        // int P^k_zz dz
  double momentum_flux_z = 0;          // int sum m v_z v_x psi dz: z-momentum through the section
  double shape_factor = 0;             // Boussinesq int rho dz int rho u^2 dz / (int rho u dz)^2, all z: 1 for plug
                                       // flow (the closure assumes 1)
  double flux_over_closure = 0;        // momentum_flux / (mass_holdup u^2): the measured flux over the closure's
                                       // rho h u^2 with this section's h, u, phi
  std::optional<double> contact_xx, contact_zz, contact_zx;  // int P^c dz (contacts present)
  std::optional<double> k;                                   // int P_xx dz / int P_zz dz (kinetic + contact)
  std::optional<double> k_hydrostatic;  // int P_xx dz / (g cos(zeta) mass_holdup h / 2): the closure's k
  std::vector<double> flux_x_per_snapshot, flux_z_per_snapshot;        // int sum m v v psi dz + int P^c dz, x- and
                                                                       // z-momentum through the section, each snapshot
  std::vector<double> z_m, rho, u_m_s_profile, phi_profile, pxx, pzz;  // time-averaged column; pxx, pzz empty
                                                                       // without contacts [N/m (2-D), Pa (3-D)]
};

struct MomentumBudget {
  Dimension dim = Dimension::two_d;
  std::string force_unit, mass_unit;  // "N", "kg" (2-D: per plane) or "N/m", "kg/m" (3-D: per unit width)
  double slope_deg = 0, support_m = 0;
  double x_start_m = 0, x_end_m = 0, length_m = 0;
  std::size_t snapshots = 0;
  double contacts_per_snapshot = 0, base_contacts_per_snapshot = 0;
  bool contacts = false;
  std::string contacts_missing;  // why the contact terms are missing (contacts == false)

  BudgetEnd start, end;
  double held_mass = 0;            // int int rho dx dz over the control volume (all z) [kg, kg/m]
  double held_mass_trapezoid = 0;  // L (rho1 h1 + rho2 h2)/2 with the ends' mass_holdup (closure)

  // x-momentum (along the slope, positive downslope): forces on the control volume's content [force_unit]
  double flux_in = 0, flux_out = 0;      // +momentum_flux(x1), -momentum_flux(x2)
  double kinetic_stress = 0;             // kinetic_stress_xx(x1) - kinetic_stress_xx(x2)
  double gravity = 0;                    // g sin(zeta) held_mass
  std::optional<double> contact_stress;  // contact_xx(x1) - contact_xx(x2)
  std::optional<double> base_shear;      // sum of the base forces' x components (kernel-weighted)
  std::optional<double> other_walls;     // walls and gates other than the base
  std::optional<double> storage;         // -dP/dt of the control volume's momentum (least squares over time)
  std::optional<double> residual;        // sum of the terms
  std::optional<double> residual_over_flux_in;
  std::optional<double> residual_standard_error;  // of the snapshot mean: sd of the per-snapshot residual / sqrt(n)

  // z-momentum (normal to the base): the base carries the weight
  double gravity_normal = 0;             // -g cos(zeta) held_mass
  double flux_normal = 0;                // momentum_flux_z(x1) - momentum_flux_z(x2) (+ contact_zx)
  std::optional<double> base_normal;     // sum of the base forces' z components
  std::optional<double> storage_normal;  // -dP_z/dt
  std::optional<double> residual_normal;
  std::optional<double> residual_normal_standard_error;
  std::optional<double> mu_eff;  // -base_shear / base_normal over the jump

  std::vector<std::string> warnings;

  std::string to_json() const;  // keys in manuals/measure.md
  std::string text_report() const;
  // The whole output of `measure --budget-between` when no jump was found in the snapshots:
  // {"source", "jump": null, "jump_absent_reason", "budget"}.
  std::string to_json_without_jump(const std::string& source, const std::string& no_jump_reason) const;
};

// The budget in the closure's own terms (issue 16 item 3; manuals/theory.md sec. 3): the factors by which the
// measured terms differ from the paper's closure, each 1 there. With m = int rho dz and u the plain depth
// average of each end (1 = start, 2 = end), q1 = m1 u1 the closure's discharge:
//   k_in, k_out   int P_xx dz / (g cos(zeta) m h / 2) at each end (k_hydrostatic)
//   flux_in       int rho u^2 dz / (m1 u1^2)                 (flux_over_closure of the start)
//   flux_out      int rho u^2 dz * m2 / q1^2 at the end: the downstream flux over the closure's q1^2/m2
//   holdup        held mass / trapezoid of the ends' m
//   mu            -base shear / (g cos(zeta) held mass): the friction the closure's weight term needs
// residual and residual_se relative to the incoming momentum flux. Empty without contact terms.
struct ClosureTerms {
  double k_in = 0, k_out = 0, flux_in = 0, flux_out = 0, holdup = 0, mu = 0;
  double residual = 0, residual_se = 0;
};
std::optional<ClosureTerms> closure_terms(const MomentumBudget& b);

// contacts: one ContactSnapshot per snapshot (read_contact_side_files) or nullptr; `missing` says why
// there are none. InputError for bad options or an empty control volume.
MomentumBudget momentum_budget(const SnapshotSet& set, const std::vector<ContactSnapshot>* contacts,
                               const std::string& missing, const BudgetOptions& options);

}  // namespace granjump::measure
