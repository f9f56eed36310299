// Physical constants and the paper's fixed numbers (Escobar et al. 2023, JFM 975 A?; "the paper").
#pragma once

namespace granjump {

inline constexpr double gravity_m_s2 = 9.81;  // g, as in the paper (fig. 1 caption)
inline constexpr double pi = 3.14159265358979323846;

enum class Dimension { two_d, three_d };

inline const char* to_string(Dimension dim) { return dim == Dimension::two_d ? "2d" : "3d"; }

// Random close packing measured by the paper (sec. 2.2): 0.83 in 2-D (areal), 0.64 in 3-D.
inline constexpr double random_close_packing(Dimension dim) { return dim == Dimension::two_d ? 0.83 : 0.64; }

// Free-surface threshold phi_lim (sec. 2.2): 0.15 in 2-D, 0.11 in 3-D.
inline constexpr double phi_lim_default(Dimension dim) { return dim == Dimension::two_d ? 0.15 : 0.11; }

}  // namespace granjump
