// What a run is judged by and written as: the metrics, the CSV and the JSON summary of
// docs/simulation-output.md, a readable table, and the gnuplot plot.
#pragma once

#include "mbgen/simulation/scenario.hpp"
#include "mbgen/support/output_files.hpp"
#include "mbgen/topology/model_io.hpp"

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace mbgen::sim {

struct SimulationResult;   // simulation.hpp

/// rad: how far above its error before a reconfiguration a persisting joint's error may be
/// and count as recovered (docs/simulation-output.md).
constexpr double kRecoveryMargin = 0.01;

struct DisturbanceMetric {
  Disturbance disturbance;                 // t as given
  std::optional<double> recovery_time;     // s; empty if the error never stays below 10 %
};

struct ReconfigurationMetric {
  std::vector<std::string> persisting;   // the persisting joints (module ids), new order
  Eigen::VectorXd torque_step;           // per persisting joint: |tau| jump at the event
  std::optional<double> recovery_time;   // s; empty if the errors never come back
};

struct Metrics {
  // Per column of the result (every joint that ever exists), over the samples it is present.
  Eigen::VectorXd rms_error, max_error, steady_state_error, peak_torque;
  std::vector<DisturbanceMetric> disturbances;
  std::vector<ReconfigurationMetric> reconfigurations;   // one per result.reconfigurations
};

/// The metrics of simulation-output.md. Errors are q_des - q of the true plant. A disturbance's
/// recovery window ends at the next disturbance of the same joint (or the end of the run). A
/// reconfiguration's torque step is |tau(k) - tau(k - 1)| at its sample k; its recovery window
/// ends at the next event (or the end of the run), and recovery is when every persisting
/// joint's error stays below its error at k - 1 plus kRecoveryMargin.
Metrics compute_metrics(const SimulationResult& result, const Scenario& scenario);

/// The CSV of simulation-output.md (numbers with 12 significant digits).
std::string csv_text(const SimulationResult& result);

/// The JSON summary of simulation-output.md; after its keys: control_dt, trajectory, noise,
/// seed, model, diverged, and for local stabilization the design (Hautus test, LQR).
std::string json_summary(const Metrics& metrics, const Scenario& scenario,
                         const SimulationResult& result, const std::string& model_name);

/// The same metrics as a readable table.
std::string metrics_table(const Metrics& metrics, const Scenario& scenario,
                          const SimulationResult& result, const std::string& model_name);

using mbgen::write_file_atomically;   // mbgen/support/output_files.hpp

/// The gnuplot script that plots `csv_path` into `png_path`: per joint desired against actual
/// (and the controller's estimate), then the errors of every joint; disturbances as vertical
/// lines.
std::string gnuplot_script(const SimulationResult& result, const std::string& csv_path,
                           const std::string& png_path, const std::string& title);

/// Renders the PNG with gnuplot (a subprocess; the script goes to a temporary file). Throws
/// std::runtime_error if gnuplot is missing (naming the Debian package) or fails.
void render_plot(const SimulationResult& result, const std::string& csv_path,
                 const std::string& png_path, const std::string& title);

/// The same for any figure: `script_for(png)` is the gnuplot script that draws into `png` (a
/// temporary name, renamed to `png_path` once gnuplot succeeded).
void render_gnuplot(const std::function<std::string(const std::string&)>& script_for,
                    const std::string& png_path);

/// `text` as a single-quoted gnuplot string.
std::string gnuplot_quote(const std::string& text);

}  // namespace mbgen::sim
