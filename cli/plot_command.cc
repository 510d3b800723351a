// `phri plot`: figures with gnuplot (PNG and/or SVG) from the files phri writes.
//
//   phri plot sim --log LOG.csv [--scenario NAME|FILE] --out-dir DIR
//       the trajectory on the map and the paper's Fig. 12, 13, 14–15, 16, 17 equivalents
//   phri plot admittance --out-dir DIR          Fig. 3: u_VIFH step responses for several M_h, D_h
//   phri plot fit --simulated FIT.csv --out-dir DIR   identification: measured vs simulated,
//   residuals phri plot pareto --front FRONT.csv --out-dir DIR  tuning: comfort vs error, chosen
//   point marked
//
// Each figure is a gnuplot script written next to the image (so a user can restyle it) and run
// with `gnuplot`; a failing gnuplot is an error naming the script. Images are drawn under a
// temporary name and renamed, so a failed run never leaves a half-drawn image.
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "phri/model/admittance.h"
#include "phri/sim/scenario.h"
#include "phri/util/atomic_file.h"
#include "phri/util/share_path.h"

namespace phri::cli {
namespace {

namespace fs = std::filesystem;

struct PlotOptions {
  std::string out_dir = "figures";
  std::string format = "png";  // png | svg | both
  std::string log, scenario, simulated, front;
  bool ran_without_gaussian = false;  // the log was made with --no-gaussian
};

std::vector<std::string> Formats(const std::string& format) {
  if (format == "png") return {"png"};
  if (format == "svg") return {"svg"};
  if (format == "both") return {"png", "svg"};
  throw std::invalid_argument("--format: expected png, svg or both, got '" + format + "'");
}

std::string Terminal(const std::string& format) {
  return format == "png" ? "set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'"
                         : "set terminal svg size 1000,600 enhanced font 'DejaVu Sans,11'";
}

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> HeaderColumns(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::string header;
  if (!std::getline(in, header) || header.empty()) {
    throw std::runtime_error(path + ": empty file, expected a CSV header");
  }
  std::vector<std::string> names;
  std::stringstream ss(header);
  for (std::string name; std::getline(ss, name, ',');) names.push_back(name);
  return names;
}

/// Checks that the CSV file's header has the columns.
void RequireColumns(const std::string& path, const std::vector<std::string>& columns) {
  const std::vector<std::string> names = HeaderColumns(path);
  for (const auto& c : columns) {
    if (std::find(names.begin(), names.end(), c) == names.end()) {
      throw std::runtime_error(path + ":1: missing column '" + c +
                               "' (expected a file written by phri)");
    }
  }
}

/// Creates --out-dir: called only once the inputs are known to be good, just before the first
/// write, so that a refused command leaves no directory behind.
void Prepare(const PlotOptions& o) {
  std::error_code error;
  fs::create_directories(o.out_dir, error);
  if (error) {
    throw std::runtime_error("--out-dir " + o.out_dir +
                             ": cannot create the directory: " + error.message());
  }
}

/// Writes `body` (the plot commands) as DIR/NAME.FORMAT.gp once per format and runs gnuplot.
std::vector<std::string> RunGnuplot(const PlotOptions& o, const std::string& name,
                                    const std::string& body) {
  std::vector<std::string> images;
  for (const std::string& format : Formats(o.format)) {
    const std::string image = (fs::path(o.out_dir) / (name + "." + format)).string();
    const std::string script = image + ".gp";
    const std::string tmp_image = image + ".tmp." + format;
    std::ostringstream gp;
    gp << "# Made by phri plot; rerun with: gnuplot " << script << "\n"
       << Terminal(format) << "\nset output " << Quote(tmp_image) << "\n"
       << "set datafile separator ','\nset datafile columnheaders\nset grid\n"
          "set key top right opaque\n"
       << body << "\nunset output\n";
    WriteFileAtomically(script, gp.str());
    const std::string command = "gnuplot " + Quote(script) + " 2>&1";
    const int status = std::system(command.c_str());
    if (status != 0 || !fs::exists(tmp_image)) {
      std::error_code ignored;
      fs::remove(tmp_image, ignored);
      throw std::runtime_error("gnuplot failed on " + script + " (exit status " +
                               std::to_string(WEXITSTATUS(status)) + "); is gnuplot installed?");
    }
    fs::rename(tmp_image, image);
    images.push_back(image);
  }
  return images;
}

/// The map's primitives as gnuplot data: one polyline per block, blank-line separated.
std::string MapData(const WorldMap& map) {
  std::ostringstream out;
  out.precision(10);
  out << "x,y\n";
  for (const Edge& e : map.edges()) {
    out << e.a.x << "," << e.a.y << "\n" << e.b.x << "," << e.b.y << "\n\n";
  }
  for (const Disc& d : map.discs()) {
    for (int i = 0; i <= 48; ++i) {
      const double a = 2.0 * 3.14159265358979323846 * i / 48;
      out << d.centre.x + d.radius * std::cos(a) << "," << d.centre.y + d.radius * std::sin(a)
          << "\n";
    }
    out << "\n";
  }
  return out.str();
}

std::vector<std::string> PlotSimulation(const PlotOptions& o) {
  RequireColumns(o.log, {"t", "x", "y", "u", "u_vifh", "f_h", "f_n", "f_t", "u_err", "theta_err"});
  const std::string log = Quote(o.log);
  std::vector<std::string> images;
  auto add = [&](const std::string& name, const std::string& body) {
    for (auto& image : RunGnuplot(o, name, body)) images.push_back(image);
  };
  auto series = [&](const std::string& y, const std::string& style, const std::string& title) {
    return log + " using (column('t')):(" + y + ") with lines " + style + " title " + Quote(title);
  };

  std::string map_plot;
  if (o.scenario.empty()) Prepare(o);
  if (!o.scenario.empty()) {
    const std::string path =
        ResolveShareFile(o.scenario, "scenarios", ".yaml", CurrentExecutablePath());
    const Scenario scenario = LoadScenario(path);
    Prepare(o);
    const std::string map_file = (fs::path(o.out_dir) / "map.csv").string();
    WriteFileAtomically(map_file, MapData(scenario.map));
    map_plot = Quote(map_file) + " using 1:2 with lines lw 3 lc rgb 'black' title 'map', ";
  }
  add("trajectory",
      "set title 'Trajectory on the map'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n"
      "set size ratio -1\nset key outside right top\nplot " +
          map_plot + log +
          " using (column('x')):(column('y')) with lines lw 2 lc rgb '#1f77b4' title 'robot'");
  add("fig12_uvifh_fh",
      "set title 'u_{VIFH} and f_H (Fig. 12)'\nset xlabel 't [s]'\n"
      "set ylabel 'm/s (f_H normalised)'\nplot " +
          series("column('u_vifh')", "lw 2", "u_{VIFH}") + ", " +
          series("column('f_h')/100.0*0.7", "dt 2", "f_H / 100 N · 0.7 m/s"));
  add("fig13_uvifh_ur_fn",
      "set title 'u_{VIFH}, u_R and f_N (Fig. 13)'\nset xlabel 't [s]'\nset ylabel 'm/s'\nplot " +
          series("column('u_vifh')", "lw 2", "u_{VIFH}") + ", " +
          series("column('u')", "dt 3 lw 2", "u_R") + ", " +
          series("column('f_n')*0.7", "dt 2", "f_N · 0.7 m/s"));
  add("fig14_u_err",
      "set title 'Speed error ũ (Fig. 14)'\nset xlabel 't [s]'\nset ylabel 'ũ [m/s]'\nplot " +
          series("column('u_err')", "lw 2", "ũ"));
  add("fig15_theta_err",
      "set title 'Orientation error θ̃ (Fig. 15)'\nset xlabel 't [s]'\nset ylabel 'θ̃ [rad]'\n"
      "plot " +
          series("column('theta_err')", "lw 2", "θ̃"));

  // f_n_alt / f_t_alt: the same scans evaluated with the other Gaussian-zone setting.
  const std::vector<std::string> names = HeaderColumns(o.log);
  const bool has_alt = std::find(names.begin(), names.end(), "f_n_alt") != names.end();
  const std::string run_title =
      o.ran_without_gaussian ? "without Gaussian zone (as run)" : "with Gaussian zone (as run)";
  const std::string alt_title = o.ran_without_gaussian ? "with Gaussian zone (same scans)"
                                                       : "without Gaussian zone (same scans)";
  auto alt = [&](const char* column) {
    return has_alt ? ", " + series(std::string("column('") + column + "')", "dt 2 lw 2", alt_title)
                   : std::string();
  };
  add("fig16_fn_gaussian",
      "set title 'Normal force f_N with and without the Gaussian zone (Fig. 16)'\n"
      "set xlabel 't [s]'\nset ylabel 'f_N'\nplot " +
          series("column('f_n')", "lw 2", run_title) + alt("f_n_alt"));
  add("fig17_ft_gaussian",
      "set title 'Tangential force f_T with and without the Gaussian zone (Fig. 17)'\n"
      "set xlabel 't [s]'\nset ylabel 'f_T'\nplot " +
          series("column('f_t')", "lw 2", run_title) + alt("f_t_alt"));
  return images;
}

std::vector<std::string> PlotAdmittance(const PlotOptions& o) {
  // Fig. 3: f_H = 1 (one force scale), θ̃ = 0, D_h = 1 with several M_h, and D_h < 1.
  const std::vector<std::pair<double, double>> cases = {{0.05, 1.0}, {0.1, 1.0}, {0.3, 1.0},
                                                        {0.5, 1.0},  {0.1, 0.8}, {0.1, 0.6}};
  std::ostringstream data;
  data << "t";
  for (auto [m, d] : cases) data << ",M" << m << "_D" << d;
  data << "\n";
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    data << t;
    for (auto [m, d] : cases) data << "," << AdmittanceStepResponse({m, d, 1.0}, 1.0, t);
    data << "\n";
  }
  Prepare(o);
  const std::string data_file = (fs::path(o.out_dir) / "fig3_admittance.csv").string();
  WriteFileAtomically(data_file, data.str());
  std::string plot =
      "set title 'u_{VIFH} step responses, f_H = 1, θ̃ = 0 (Fig. 3)'\n"
      "set xlabel 't [s]'\nset ylabel 'u_{VIFH} [m/s]'\nset key bottom right\nplot ";
  for (size_t i = 0; i < cases.size(); ++i) {
    std::ostringstream title;
    title << "M_h=" << cases[i].first << ", D_h=" << cases[i].second;
    plot += (i ? ", " : "") + Quote(data_file) + " using 1:" + std::to_string(i + 2) +
            " with lines lw 2 title " + Quote(title.str());
  }
  return RunGnuplot(o, "fig3_admittance", plot);
}

std::vector<std::string> PlotFit(const PlotOptions& o) {
  RequireColumns(o.simulated, {"t", "u", "omega", "u_sim", "omega_sim"});
  Prepare(o);
  const std::string f = Quote(o.simulated);
  auto line = [&](const std::string& y, const std::string& style, const std::string& title) {
    return f + " using (column('t')):(" + y + ") with lines " + style + " title " + Quote(title);
  };
  std::vector<std::string> images =
      RunGnuplot(o, "fit_velocities",
                 "set multiplot layout 2,1 title 'Measured vs simulated (output error)'\n"
                 "set ylabel 'u [m/s]'\nplot " +
                     line("column('u')", "lw 1", "measured") + ", " +
                     line("column('u_sim')", "lw 2", "simulated") +
                     "\nset xlabel 't [s]'\nset ylabel 'ω [rad/s]'\nplot " +
                     line("column('omega')", "lw 1", "measured") + ", " +
                     line("column('omega_sim')", "lw 2", "simulated") + "\nunset multiplot");
  for (auto& i : RunGnuplot(o, "fit_residuals",
                            "set multiplot layout 2,1 title 'Residuals (measured − simulated)'\n"
                            "set ylabel 'u [m/s]'\nplot " +
                                line("column('u')-column('u_sim')", "lw 1", "u") +
                                "\nset xlabel 't [s]'\nset ylabel 'ω [rad/s]'\nplot " +
                                line("column('omega')-column('omega_sim')", "lw 1", "ω") +
                                "\nunset multiplot")) {
    images.push_back(i);
  }
  return images;
}

std::vector<std::string> PlotPareto(const PlotOptions& o) {
  RequireColumns(o.front, {"comfort", "error", "feasible", "on_front", "chosen"});
  Prepare(o);
  const std::string f = Quote(o.front);
  auto where = [&](const char* flag) {
    return f + " using (column('" + flag + "') > 0 ? column('comfort') : 1/0):(column('error'))";
  };
  return RunGnuplot(o, "pareto",
                    "set title 'Comfort vs error (1 = the paper gains)'\n"
                    "set xlabel 'comfort cost'\nset ylabel 'error cost'\nplot " +
                        where("feasible") +
                        " with points pt 7 ps 0.5 lc rgb '#999999' title 'evaluated (feasible)', " +
                        where("on_front") +
                        " with linespoints pt 7 lw 2 lc rgb '#1f77b4' title 'Pareto front', " +
                        where("chosen") +
                        " with points pt 3 ps 3 lw 3 lc rgb '#d62728' title 'chosen'");
}

void AddCommon(CLI::App* cmd, PlotOptions* o) {
  cmd->add_option("--out-dir", o->out_dir, "Directory for the images and their gnuplot scripts")
      ->capture_default_str();
  cmd->add_option("--format", o->format, "png, svg or both")
      ->check(CLI::IsMember({"png", "svg", "both"}))
      ->capture_default_str();
}

void Print(const std::vector<std::string>& images) {
  for (const auto& image : images) std::cout << image << "\n";
}

}  // namespace

void RegisterPlotCommand(CLI::App& app) {
  auto* plot = app.add_subcommand(
      "plot",
      "Draw figures with gnuplot (PNG/SVG): a simulation log (trajectory and the paper's "
      "Fig. 12-17), the admittance (Fig. 3), an identification fit, a tuning Pareto front. Each "
      "image comes with the gnuplot script that made it.");
  plot->require_subcommand(1);
  auto o = std::make_shared<PlotOptions>();

  auto* sim = plot->add_subcommand("sim", "Figures of a `phri simulate` log");
  sim->add_option("--log", o->log, "Log written by phri simulate --out")
      ->required()
      ->check(CLI::ExistingFile);
  sim->add_option("--scenario", o->scenario, "Scenario NAME|FILE, to draw the map");
  sim->add_flag("--ran-without-gaussian", o->ran_without_gaussian,
                "The log was made with phri simulate --no-gaussian (labels of Fig. 16-17)");
  AddCommon(sim, o.get());
  sim->callback([o] { Print(PlotSimulation(*o)); });

  auto* adm = plot->add_subcommand("admittance", "Fig. 3: u_VIFH step responses");
  AddCommon(adm, o.get());
  adm->callback([o] { Print(PlotAdmittance(*o)); });

  auto* fit = plot->add_subcommand("fit", "Measured vs simulated velocities and residuals");
  fit->add_option("--simulated", o->simulated, "CSV written by phri identify --simulated")
      ->required()
      ->check(CLI::ExistingFile);
  AddCommon(fit, o.get());
  fit->callback([o] { Print(PlotFit(*o)); });

  auto* pareto = plot->add_subcommand("pareto", "Tuning trade-off: comfort vs error");
  pareto->add_option("--front", o->front, "Pareto CSV written by phri tune")
      ->required()
      ->check(CLI::ExistingFile);
  AddCommon(pareto, o.get());
  pareto->callback([o] { Print(PlotPareto(*o)); });
}

}  // namespace phri::cli
