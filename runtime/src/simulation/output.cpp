// The simulator's outputs: metrics, CSV, JSON summary, table, files and the gnuplot figure.
#include "mbgen/simulation/simulation.hpp"
#include "mbgen/simulation/plant_interface.hpp"

#include "mbgen/support/process.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

namespace mbgen::sim {

namespace {

// Column i's metrics over the rows where the joint is present (all rows without
// reconfigurations, computed as they always were).
void column_metrics(const SimulationResult& r, const Eigen::MatrixXd& e, int i, double t_last,
                    Metrics& m) {
  const int rows = r.samples();
  int present = 0, steady_rows = 0;
  double squares = 0.0;
  for (int k = 0; k < rows; ++k) {
    if (std::isnan(e(k, i))) continue;
    ++present;
    squares += e(k, i) * e(k, i);
    if (r.t[static_cast<std::size_t>(k)] >= t_last) {
      m.steady_state_error(i) += e(k, i);
      ++steady_rows;
    }
  }
  if (steady_rows > 0 && !r.diverged) {
    m.steady_state_error(i) /= steady_rows;
  } else {
    m.steady_state_error(i) = HUGE_VAL;
  }
  if (present == rows) {
    m.rms_error(i) = std::sqrt(e.col(i).squaredNorm() / rows);
    m.max_error(i) = e.col(i).maxCoeff();
    m.peak_torque(i) = r.tau.col(i).cwiseAbs().maxCoeff();
    return;
  }
  m.rms_error(i) = present ? std::sqrt(squares / present) : HUGE_VAL;
  m.max_error(i) = m.peak_torque(i) = present ? 0.0 : HUGE_VAL;
  for (int k = 0; k < rows; ++k) {
    if (std::isnan(e(k, i))) continue;
    m.max_error(i) = std::max(m.max_error(i), e(k, i));
    m.peak_torque(i) = std::max(m.peak_torque(i), std::abs(r.tau(k, i)));
  }
}

DisturbanceMetric disturbance_metric(const SimulationResult& r, const Scenario& scenario,
                                     const Eigen::MatrixXd& e, const Disturbance& dist) {
  const int rows = r.samples();
  DisturbanceMetric dm;
  dm.disturbance = dist;
  // The window: from the sample that applied it to the next disturbance of the same joint.
  double t_end = HUGE_VAL;
  for (const Disturbance& other : scenario.disturbances)
    if (other.joint == dist.joint && other.t > dist.t) t_end = std::min(t_end, other.t);
  const double eps = 1e-9 * scenario.control_dt;
  int first = -1, last = -1, last_above = -1;
  for (int k = 0; k < rows; ++k) {
    const double t = r.t[static_cast<std::size_t>(k)];
    if (t < dist.t - eps || t >= t_end - eps) continue;
    if (first < 0) first = k;
    last = k;
    if (e(k, dist.joint) >= 0.1 * std::abs(dist.delta)) last_above = k;
  }
  if (first >= 0 && last_above != last && !(r.diverged && last == rows - 1)) {
    const int settled = last_above < 0 ? first : last_above + 1;
    dm.recovery_time = r.t[static_cast<std::size_t>(settled)] - dist.t;
    if (*dm.recovery_time < 0.0) dm.recovery_time = 0.0;
  }
  return dm;
}

ReconfigurationMetric reconfiguration_metric(const SimulationResult& r, const Eigen::MatrixXd& e,
                                             std::size_t event) {
  const ReconfigurationRecord& rec = r.reconfigurations[event];
  const long rows = r.samples();
  const long k0 = rec.sample;
  const long end = event + 1 < r.reconfigurations.size()
                       ? std::min(rows, r.reconfigurations[event + 1].sample)
                       : rows;
  ReconfigurationMetric m;
  m.torque_step = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rec.persisting.size()));
  long last_above = -1;
  for (std::size_t p = 0; p < rec.persisting.size(); ++p) {
    const int c = rec.persisting[p];
    m.persisting.push_back(r.joint_names[static_cast<std::size_t>(c)]);
    if (k0 >= rows || k0 < 1) continue;
    m.torque_step(static_cast<Eigen::Index>(p)) = std::abs(r.tau(k0, c) - r.tau(k0 - 1, c));
    const double threshold = e(k0 - 1, c) + kRecoveryMargin;
    for (long k = k0; k < end; ++k)
      if (!(e(k, c) < threshold)) last_above = std::max(last_above, k);
  }
  const bool never = last_above == end - 1 || k0 >= rows || (r.diverged && end == rows);
  if (!never) {
    const long settled = last_above < 0 ? k0 : last_above + 1;
    m.recovery_time = r.t[static_cast<std::size_t>(settled)] - rec.t;
  }
  return m;
}

}  // namespace

Metrics compute_metrics(const SimulationResult& r, const Scenario& scenario) {
  const int n = r.dof();
  const int rows = r.samples();
  Metrics m;
  m.rms_error = Eigen::VectorXd::Zero(n);
  m.max_error = Eigen::VectorXd::Zero(n);
  m.steady_state_error = Eigen::VectorXd::Zero(n);
  m.peak_torque = Eigen::VectorXd::Zero(n);
  if (rows == 0) return m;
  const Eigen::MatrixXd e = (r.q_des - r.q).cwiseAbs();
  // The last 10 % of the run (of the planned duration; a diverged run has no steady state).
  const double t_last = 0.9 * scenario.duration - 1e-9 * scenario.control_dt;
  for (int i = 0; i < n; ++i) column_metrics(r, e, i, t_last, m);
  for (const Disturbance& dist : scenario.disturbances)
    m.disturbances.push_back(disturbance_metric(r, scenario, e, dist));
  for (std::size_t event = 0; event < r.reconfigurations.size(); ++event)
    m.reconfigurations.push_back(reconfiguration_metric(r, e, event));
  return m;
}

namespace {

// A CSV cell: 12 significant digits, empty where the joint is absent (NaN).
void csv_cell(fmt::memory_buffer& line, double v) {
  if (std::isnan(v)) return;
  fmt::format_to(std::back_inserter(line), "{:.12g}", v);
}

}  // namespace

std::string csv_text(const SimulationResult& r) {
  const int n = r.dof();
  // Column blocks by joint index; across reconfigurations, where indices change, by module id.
  const bool by_id = !r.reconfigurations.empty();
  std::string out = "t";
  for (int i = 0; i < n; ++i) {
    const std::string key = by_id ? r.joint_names[static_cast<std::size_t>(i)] : std::to_string(i);
    out += fmt::format(",q_des_{0},q_{0},qd_{0},y_{0},q_est_{0},qd_est_{0},tau_{0}", key);
  }
  out += '\n';
  fmt::memory_buffer line;
  for (int k = 0; k < r.samples(); ++k) {
    line.clear();
    fmt::format_to(std::back_inserter(line), "{:.12g}", r.t[static_cast<std::size_t>(k)]);
    for (int i = 0; i < n; ++i) {
      for (const Eigen::MatrixXd* m :
           {&r.q_des, &r.q, &r.qd, &r.y, &r.q_est, &r.qd_est, &r.tau}) {
        line.push_back(',');
        csv_cell(line, (*m)(k, i));
      }
    }
    line.push_back('\n');
    out.append(line.data(), line.size());
  }
  return out;
}

namespace {

std::string json_double(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.17g}", v);
}

std::string json_array(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + json_double(v(i));
  return s + "]";
}

std::string json_string(const std::string& text) {
  std::string s = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      s += '\\';
      s += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      s += fmt::format("\\u{:04x}", static_cast<int>(static_cast<unsigned char>(c)));
    } else {
      s += c;
    }
  }
  return s + "\"";
}

std::string json_strings(const std::vector<std::string>& names) {
  std::string s = "[";
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + json_string(names[i]);
  return s + "]";
}

// "joints" (the columns: module ids) and "reconfigurations" (docs/simulation-output.md).
std::string json_reconfigurations(const Metrics& m, const SimulationResult& r) {
  std::string out = fmt::format("  \"joints\": {},\n  \"reconfigurations\": [",
                                json_strings(r.joint_names));
  for (std::size_t e = 0; e < r.reconfigurations.size(); ++e) {
    const ReconfigurationRecord& rec = r.reconfigurations[e];
    const ReconfigurationMetric& rm = m.reconfigurations[e];
    out += fmt::format(
        "{}\n    {{ \"t\": {}, \"from\": {}, \"to\": {}, \"model\": {}, \"dof_before\": {}, "
        "\"dof_after\": {}, \"persisting\": {}, \"torque_step\": {}, \"recovery_time\": {}, "
        "\"bandwidth\": {}, \"ekf_bandwidth\": {} }}",
        e ? "," : "", json_double(rec.t), json_string(rec.from), json_string(rec.to),
        json_string(rec.model), rec.dof_before, rec.dof_after, json_strings(rm.persisting),
        json_array(rm.torque_step), rm.recovery_time ? json_double(*rm.recovery_time) : "null",
        json_double(rec.bandwidth), json_double(rec.ekf_bandwidth));
  }
  return out + "\n  ],\n";
}

}  // namespace

std::string json_summary(const Metrics& m, const Scenario& s, const SimulationResult& r,
                         const std::string& model_name) {
  std::string out = "{\n";
  out += fmt::format("  \"controller\": {},\n", json_string(control::strategy_name(s.controller)));
  out += fmt::format("  \"estimator\": {},\n", json_string(control::estimator_name(s.estimator)));
  out += fmt::format("  \"duration\": {},\n", json_double(s.duration));
  out += fmt::format("  \"dt\": {},\n", json_double(s.dt));
  out += fmt::format("  \"rms_error\": {},\n", json_array(m.rms_error));
  out += fmt::format("  \"max_error\": {},\n", json_array(m.max_error));
  out += fmt::format("  \"steady_state_error\": {},\n", json_array(m.steady_state_error));
  out += fmt::format("  \"peak_torque\": {},\n", json_array(m.peak_torque));
  out += "  \"disturbances\": [";
  for (std::size_t d = 0; d < m.disturbances.size(); ++d) {
    const DisturbanceMetric& dm = m.disturbances[d];
    out += fmt::format("{}\n    {{ \"t\": {}, \"joint\": {}, \"delta\": {}, \"recovery_time\": {} }}",
                       d ? "," : "", json_double(dm.disturbance.t), dm.disturbance.joint,
                       json_double(dm.disturbance.delta),
                       dm.recovery_time ? json_double(*dm.recovery_time) : "null");
  }
  out += m.disturbances.empty() ? "],\n" : "\n  ],\n";
  if (!r.reconfigurations.empty()) out += json_reconfigurations(m, r);
  out += fmt::format("  \"required_torque\": {},\n", json_array(r.feasibility.required_torque));
  out += fmt::format("  \"feasible\": {},\n", r.feasibility.feasible ? "true" : "false");
  out += fmt::format("  \"bandwidth\": {},\n", json_double(r.bandwidth));
  if (s.estimator == control::kEkfEstimator)
    out += fmt::format("  \"ekf_bandwidth\": {},\n", json_double(r.ekf_bandwidth));
  out += fmt::format("  \"gain_rule\": {},\n",
                     json_string(r.joint_bandwidth.empty() ? "bandwidth" : "load"));
  if (!r.joint_bandwidth.empty()) {
    out += fmt::format("  \"joint_bandwidth\": {},\n",
                       json_array(Eigen::Map<const Eigen::VectorXd>(
                           r.joint_bandwidth.data(),
                           static_cast<Eigen::Index>(r.joint_bandwidth.size()))));
  }
  out += fmt::format("  \"control_dt\": {},\n", json_double(s.control_dt));
  out += fmt::format("  \"trajectory\": {},\n",
                     json_string(s.trajectory ? s.trajectory->name() : ""));
  out += fmt::format("  \"noise\": {},\n", json_double(s.noise_variance));
  out += fmt::format("  \"seed\": {},\n", s.seed);
  out += fmt::format("  \"model\": {},\n", json_string(model_name));
  out += fmt::format("  \"diverged\": {}", r.diverged ? "true" : "false");
  if (s.plant) out += s.plant->json_members();
  if (r.local) {
    const LocalDesign& d = *r.local;
    std::string eig = "[", ranks = "[";
    for (std::size_t k = 0; k < d.hautus.eigenvalues.size(); ++k) {
      eig += fmt::format("{}[{}, {}]", k ? ", " : "", json_double(d.hautus.eigenvalues[k].real()),
                         json_double(d.hautus.eigenvalues[k].imag()));
      ranks += fmt::format("{}{}", k ? ", " : "", d.hautus.rank[k]);
    }
    std::string closed = "[";
    for (int k = 0; k < d.lqr.closed_loop_eigenvalues.size(); ++k) {
      closed += fmt::format("{}[{}, {}]", k ? ", " : "",
                            json_double(d.lqr.closed_loop_eigenvalues(k).real()),
                            json_double(d.lqr.closed_loop_eigenvalues(k).imag()));
    }
    out += ",\n  \"local_design\": {\n";
    out += fmt::format("    \"operating_point\": {},\n", json_array(d.q_s));
    out += fmt::format("    \"controllable\": {},\n", d.hautus.controllable ? "true" : "false");
    out += fmt::format("    \"open_loop_eigenvalues\": {}],\n", eig);
    out += fmt::format("    \"hautus_rank\": {}],\n", ranks);
    out += fmt::format("    \"required_rank\": {},\n", d.hautus.required_rank);
    out += fmt::format("    \"closed_loop_eigenvalues\": {}],\n", closed);
    out += fmt::format("    \"riccati_residual\": {}\n  }}", json_double(d.lqr.riccati_residual));
  }
  out += "\n}\n";
  return out;
}

std::string metrics_table(const Metrics& m, const Scenario& s, const SimulationResult& r,
                          const std::string& model_name) {
  std::string out = fmt::format(
      "{}: {} controller, estimator {}, {} trajectory, {} s (plant step {} s, control step {} "
      "s), noise variance {}{}\n\n",
      model_name, control::strategy_name(s.controller), control::estimator_name(s.estimator),
      s.trajectory ? s.trajectory->name() : "?", s.duration, s.dt, s.control_dt,
      s.noise_variance, r.diverged ? ", DIVERGED" : "");
  std::size_t width = 5;
  for (const std::string& name : r.joint_names) width = std::max(width, name.size());
  out += fmt::format("  {:>3}  {:<{}}  {:>12}  {:>12}  {:>12}  {:>12}  {:>12}  {:>12}\n", "#",
                     "joint", width, "rms error", "max error", "steady state", "peak torque",
                     "required", "effort");
  for (int i = 0; i < m.rms_error.size(); ++i) {
    out += fmt::format("  {:>3}  {:<{}}  {:>12.4e}  {:>12.4e}  {:>12.4e}  {:>12.4e}  {:>12.4e}  "
                       "{:>12.4g}\n",
                       i, r.joint_names[static_cast<std::size_t>(i)], width, m.rms_error(i),
                       m.max_error(i), m.steady_state_error(i), m.peak_torque(i),
                       r.feasibility.required_torque(i), r.effort(i));
  }
  out += fmt::format("\n  the trajectory is {}feasible: the torque it needs by inverse dynamics "
                     "(\"required\") is {}within the effort limits\n",
                     r.feasibility.feasible ? "" : "NOT ", r.feasibility.feasible ? "" : "not ");
  if (!m.disturbances.empty()) {
    out += "\n  disturbances:\n";
    for (const DisturbanceMetric& dm : m.disturbances) {
      out += fmt::format("    t = {} s, joint {}, delta {:+} rad: {}\n", dm.disturbance.t,
                         dm.disturbance.joint, dm.disturbance.delta,
                         dm.recovery_time ? fmt::format("recovered in {:.3f} s",
                                                        *dm.recovery_time)
                                          : std::string("not recovered (error stays above 10 %)"));
    }
  }
  for (std::size_t e = 0; e < r.reconfigurations.size(); ++e) {
    const ReconfigurationRecord& rec = r.reconfigurations[e];
    const ReconfigurationMetric& rm = m.reconfigurations[e];
    out += fmt::format("\n  reconfiguration at t = {} s: {} ({} joints) -> {} ({} joints), "
                       "controller model {}; largest torque step {:.4g} N m; {}\n",
                       rec.t, rec.from, rec.dof_before, rec.to, rec.dof_after, rec.model,
                       rm.torque_step.size() ? rm.torque_step.maxCoeff() : 0.0,
                       rm.recovery_time ? fmt::format("tracking recovered in {:.3f} s",
                                                      *rm.recovery_time)
                                        : std::string("tracking NOT recovered"));
  }
  if (r.local) {
    const LocalDesign& d = *r.local;
    out += fmt::format("\n  local stabilization at q_s = [{}]: Hautus test {} (rank of "
                       "[lambda I - A | B] = {} required at every eigenvalue of A: [{}]); LQR "
                       "Riccati residual {:.2e}, slowest closed-loop pole {:.4g}\n",
                       fmt::join(d.q_s.data(), d.q_s.data() + d.q_s.size(), ", "),
                       d.hautus.controllable ? "passed" : "FAILED", d.hautus.required_rank,
                       fmt::join(d.hautus.rank, ", "), d.lqr.riccati_residual,
                       d.lqr.closed_loop_eigenvalues.real().maxCoeff());
  }
  if (s.plant) out += s.plant->summary();
  return out;
}

namespace {

// A plot takes gnuplot well under a second; a hung gnuplot must not hang mbgen.
constexpr int kGnuplotSeconds = 300;

}  // namespace

std::string gnuplot_script(const SimulationResult& r, const std::string& csv_path,
                           const std::string& png_path, const std::string& title) {
  const int n = r.dof();
  const int panels = n + 1;
  const int height = std::min(8000, 180 * panels + 80);
  std::string s;
  s += fmt::format("set terminal pngcairo size 1000,{} font 'Sans,9'\n", height);
  s += fmt::format("set output {}\n", gnuplot_quote(png_path));
  s += "set datafile separator ','\nset key outside right top\nset grid\n";
  s += "set lmargin 12\nset rmargin 22\n";
  if (!r.reconfigurations.empty() && r.samples() > 1)   // every joint's panel over the whole run
    s += fmt::format("set xrange [{:.9g}:{:.9g}]\n", r.t.front(), r.t.back());
  s += fmt::format("set multiplot layout {},1 title {}\n", panels, gnuplot_quote(title));
  std::string arrows;
  for (const Disturbance& d : r.disturbances_applied) {
    arrows += fmt::format("set arrow from {0:.9g}, graph 0 to {0:.9g}, graph 1 nohead dt 2 lw 1.5 "
                          "lc rgb '#d62728'\n", d.t);
  }
  for (const ReconfigurationRecord& rec : r.reconfigurations) {   // solid grey: the topology
    arrows += fmt::format("set arrow from {0:.9g}, graph 0 to {0:.9g}, graph 1 nohead lw 1.5 "
                          "lc rgb '#7f7f7f'\n", rec.t);
  }
  auto column = [](int joint, int offset) { return 2 + 7 * joint + offset; };
  for (int i = 0; i < n; ++i) {
    s += "unset arrow\n" + arrows;
    // Joint names are module ids: printed as they are (noenhanced), not with "_" as subscript.
    s += fmt::format("set ylabel {} noenhanced\n",
                     gnuplot_quote(fmt::format("{} [rad]", r.joint_names[static_cast<std::size_t>(i)])));
    s += i + 1 < panels ? "unset xlabel\n" : "";
    s += fmt::format(
        "plot {0} using 1:{1} with lines lw 2 lc rgb '#1f77b4' title 'desired', "
        "'' using 1:{2} with lines lw 1.5 lc rgb '#ff7f0e' title 'actual', "
        "'' using 1:{3} with lines lw 1 dt 3 lc rgb '#2ca02c' title 'controller'\n",
        gnuplot_quote(csv_path), column(i, 0), column(i, 1), column(i, 4));
  }
  s += "unset arrow\n" + arrows;
  s += "set ylabel 'error q_{des} - q [rad]' enhanced\nset xlabel 't [s]'\n";
  s += "plot ";
  for (int i = 0; i < n; ++i) {
    s += fmt::format("{}{} using 1:(${} - ${}) with lines lw 1.5 title {} noenhanced", i ? ", " : "",
                     i ? "''" : gnuplot_quote(csv_path), column(i, 0), column(i, 1),
                     gnuplot_quote(r.joint_names[static_cast<std::size_t>(i)]));
  }
  s += "\nunset multiplot\nset output\n";
  return s;
}

void render_gnuplot(const std::function<std::string(const std::string&)>& script_for,
                    const std::string& png_path) {
  if (find_program("gnuplot").empty()) {
    throw std::runtime_error("--plot needs gnuplot, which is not on PATH: install it (Debian and "
                             "Ubuntu: apt-get install gnuplot-nox, or the package gnuplot)");
  }
  const std::string suffix = std::to_string(static_cast<long>(::getpid()));
  const std::string temporary_png = png_path + ".tmp" + suffix + ".png";
  const std::string script_path = png_path + ".tmp" + suffix + ".gp";
  write_file_atomically(script_path, script_for(temporary_png));
  const ToolRun run = run_tool({"gnuplot", script_path}, "", kGnuplotSeconds);
  const std::string output = run.out + run.err;
  std::remove(script_path.c_str());
  if (run.timed_out || run.exit_code != 0) {
    std::remove(temporary_png.c_str());
    throw std::runtime_error("gnuplot failed to draw " + png_path + ": " + output);
  }
  if (std::rename(temporary_png.c_str(), png_path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary_png.c_str());
    throw std::runtime_error("cannot write " + png_path + ": " + reason);
  }
}

void render_plot(const SimulationResult& r, const std::string& csv_path,
                 const std::string& png_path, const std::string& title) {
  render_gnuplot(
      [&](const std::string& png) { return gnuplot_script(r, csv_path, png, title); }, png_path);
}

std::string gnuplot_quote(const std::string& text) {
  std::string s = "'";
  for (char c : text) s += c == '\'' ? std::string("''") : std::string(1, c);
  return s + "'";
}

}  // namespace mbgen::sim
