// The figure-4, -6 and -7 equivalents of the paper for a validation run, and h2 per closure (gnuplot, PNG).
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/platform/gnuplot.h"
#include "granjump/validation/closure_check.h"
#include "granjump/validation/validate.h"

namespace granjump {

namespace fs = std::filesystem;

namespace {

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.6g}", v) : std::string("NaN"); }

}  // namespace

std::vector<std::string> write_validation_plots(const ValidationRun& run, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw InputError(fmt::format("--plot {}: cannot create the directory", dir.string()));
  // one row per measured case; dim index 0 = 2-D, 1 = 3-D
  std::string data = "# dim F Fs L_over_dFs L_M_m L41_m L43_m L_over_h_M L43_over_h mu_b_over_mu case\n";
  std::size_t rows = 0;
  for (const auto& c : run.cases) {
    if (!c.has_result) continue;
    const CaseResult& r = c.result;
    const CasePrediction& p = c.prediction;
    const double h = r.h_m;
    data += fmt::format("{} {} {} {} {} {} {} {} {} {} {}\n", r.dim == Dimension::three_d ? 1 : 0, num(r.froude()),
                        num(r.froude_basal()), num(r.length_over_d() / r.froude_basal()), num(r.L_m), num(p.L_41_m),
                        num(p.L_43_m), num(r.length_over_h()), num(p.L_43_m / h), num(r.friction_ratio()), c.name);
    ++rows;
  }
  if (rows == 0) throw InputError(fmt::format("--plot {}: no measured case to plot", dir.string()));
  const fs::path dat = dir / "validation_cases.dat";
  write_file_atomically(dat, data);
  // h2 per closure (closure_check.h): one row per case with a measured h*; NaN where refused
  const auto h2 = check_h2(run.table(), run.coefficients_2d, run.coefficients_3d);
  std::string h2_data = "# dim h2_M_m";
  for (const Closure k : all_closures) h2_data += fmt::format(" h2_{}_m", to_string(k));
  h2_data += " case\n";
  std::array<std::size_t, closure_count> refused{};
  for (const auto& c : h2) {
    if (!std::isfinite(c.measured_m)) continue;
    h2_data += fmt::format("{} {}", c.dim == Dimension::three_d ? 1 : 0, num(c.measured_m));
    for (const Closure k : all_closures) {
      const H2Prediction& p = c.closure[static_cast<int>(k)];
      if (p.status == H2Status::refused) ++refused[static_cast<int>(k)];
      h2_data += fmt::format(" {}", num(p.h2_m));
    }
    h2_data += fmt::format(" {}\n", c.case_name);
  }
  const fs::path h2_dat = dir / "validation_h2.dat";
  write_file_atomically(h2_dat, h2_data);

  const std::vector<std::string> names = {"fig4_L_over_dFs_vs_F.png", "fig6_predicted_vs_measured_L.png",
                                          "fig7_predicted_vs_measured_L_over_h.png", "h2_predicted_vs_measured.png"};
  std::vector<fs::path> tmp;
  for (const auto& n : names) tmp.push_back(dir / ("." + n + ".tmp"));
  const auto& c2 = run.coefficients_2d;
  const auto& c3 = run.coefficients_3d;
  std::string gp = "set terminal pngcairo size 900,700 font ',11'\nset grid\nset key top right box opaque\n";
  gp += fmt::format("d = {}\n", gnuplot_quoted(dat));
  gp += "set datafile missing 'NaN'\n";
  // figure 4: L/(d F_s) = alpha/(F - 1), eq. (4.1)
  gp += fmt::format("set output {}\n", gnuplot_quoted(tmp[0]));
  gp += "set logscale xy\nset xlabel 'F (eq. 2.2)'\nset ylabel 'L / (d F_s)'\n";
  gp += "set title 'Figure-4 equivalent: L/(d F_s) against F; lines: (4.1) with the sets'' alpha'\n";
  gp += "set xrange [1.05:*]\nset samples 400\nset xtics (1.1, 1.2, 1.5, 2, 3, 5, 7, 10, 20)\n";
  gp += fmt::format("plot d u ($1==0?$2:NaN):4 w p pt 7 ps 1.4 lc rgb '#1f77b4' t '2-D cases', "
                    "d u ($1==1?$2:NaN):4 w p pt 9 ps 1.6 lc rgb '#d62728' t '3-D cases', "
                    "{:.6g}/(x-1) w l lw 2 lc rgb '#1f77b4' t '2-D: {} alpha = {:.3g}', "
                    "{:.6g}/(x-1) w l lw 2 dt 2 lc rgb '#d62728' t '3-D: {} alpha = {:.3g}'\n",
                    c2.alpha, c2.name, c2.alpha, c3.alpha, c3.name, c3.alpha);
  gp += "unset title\nset xrange [*:*]\nset xtics autofreq\n";
  // figure 6: predicted against measured L, (4.1) and (4.3)
  gp += fmt::format("set output {}\n", gnuplot_quoted(tmp[1]));
  gp += "set logscale xy\nset xlabel 'measured L [m]'\nset ylabel 'predicted L [m]'\n";
  gp += "set title 'Figure-6 equivalent: predicted against measured jump length (dotted: +-25 %)'\n";
  gp += "set key top left box opaque\n";
  gp += "plot d u ($1==0?$5:NaN):6 w p pt 6 ps 1.4 lc rgb '#1f77b4' t '2-D, (4.1)', "
        "d u ($1==0?$5:NaN):7 w p pt 7 ps 1.2 lc rgb '#1f77b4' t '2-D, (4.3)', "
        "d u ($1==1?$5:NaN):6 w p pt 8 ps 1.6 lc rgb '#d62728' t '3-D, (4.1)', "
        "d u ($1==1?$5:NaN):7 w p pt 9 ps 1.4 lc rgb '#d62728' t '3-D, (4.3)', "
        "x w l lw 2 lc rgb 'black' t 'P = M', 1.25*x w l dt 3 lc rgb 'gray40' notitle, "
        "x/1.25 w l dt 3 lc rgb 'gray40' notitle\n";
  // figure 7: predicted against measured L/h, (4.4), coloured by mu_b/mu
  gp += fmt::format("set output {}\n", gnuplot_quoted(tmp[2]));
  gp += "set xlabel 'measured L/h'\nset ylabel 'predicted L/h (4.4)'\nset cblabel 'mu_b / mu'\n";
  gp += "set title 'Figure-7 equivalent: predicted against measured L/h (circles 2-D, triangles 3-D)'\n";
  gp += "set palette defined (0 '#313695', 0.5 '#ffffbf', 1 '#a50026')\nset cbrange [0:1]\n";
  gp += "plot d u ($1==0?$8:NaN):9:10 w p pt 7 ps 1.6 lc palette t '2-D', "
        "d u ($1==1?$8:NaN):9:10 w p pt 9 ps 1.8 lc palette t '3-D', "
        "x w l lw 2 lc rgb 'black' t 'P = M'\n";
  // h2 predicted by each closure against h* measured at the jump end
  gp += fmt::format("set output {}\n", gnuplot_quoted(tmp[3]));
  gp += fmt::format("e = {}\n", gnuplot_quoted(h2_dat));
  gp += "unset logscale\nunset cblabel\nset xlabel 'measured h2 = h* at the jump end [m]'\n";
  gp += "set ylabel 'predicted h2 [m]'\nset key top left box opaque\nset xrange [0:*]\nset yrange [0:*]\n";
  gp += fmt::format(
      "set title 'h2 per closure (filled 2-D, open 3-D; dotted: +-15 %); no root: augmented {}, measured {}, size {} "
      "cases'\n",
      refused[static_cast<int>(Closure::augmented_measured_L)], refused[static_cast<int>(Closure::measured)],
      refused[static_cast<int>(Closure::size)]);
  // by position in all_closures, the order of the data columns
  const char* colours[closure_count] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd"};
  const int filled[closure_count] = {7, 5, 9, 11, 13}, open[closure_count] = {6, 4, 8, 10, 12};
  std::string plot = "plot ";
  for (std::size_t i = 0; i < all_closures.size(); ++i) {
    const Closure k = all_closures[i];
    plot += fmt::format("e u ($1==0?$2:NaN):{} w p pt {} ps 1.3 lc rgb '{}' t '{}', ", 3 + i, filled[i], colours[i],
                        to_string(k));
    plot += fmt::format("e u ($1==1?$2:NaN):{} w p pt {} ps 1.5 lc rgb '{}' notitle, ", 3 + i, open[i], colours[i]);
  }
  gp += plot +
        "x w l lw 2 lc rgb 'black' t 'P = M', 1.15*x w l dt 3 lc rgb 'gray40' notitle, "
        "x/1.15 w l dt 3 lc rgb 'gray40' notitle\n";
  gp += "unset output\n";
  const fs::path script = dir / "validation_plots.gp";
  write_file_atomically(script, gp);
  run_gnuplot(script);
  std::vector<std::string> written;
  for (std::size_t i = 0; i < names.size(); ++i) {
    fs::rename(tmp[i], dir / names[i]);
    written.push_back((dir / names[i]).string());
  }
  return written;
}

}  // namespace granjump
