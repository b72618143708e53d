// `mbgen describe FILE [--json]`: the resolved model, as a table or in the resolved-model format.
#include "cli_common.hpp"

#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

namespace mbgen::cli {

namespace {

// Short, stable numbers for a table: 4 significant digits, rounding noise shown as 0.
std::string short_number(double x) {
  if (std::abs(x) < 5e-13) x = 0.0;
  return fmt::format("{:.4g}", x);
}

std::string short_vector(const Eigen::Vector3d& v) {
  return fmt::format("[{}, {}, {}]", short_number(v.x()), short_number(v.y()),
                     short_number(v.z()));
}

using Row = std::vector<std::string>;

// Left-aligned columns two spaces apart, a rule under the header.
void print_table(std::ostream& out, const Row& header, const std::vector<Row>& rows) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const Row& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  auto print_row = [&](const Row& row) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += c + 1 < row.size() ? fmt::format("{:<{}}  ", row[c], width[c]) : row[c];
    }
    out << line << '\n';
  };
  print_row(header);
  Row rule;
  for (std::size_t w : width) rule.push_back(std::string(w, '-'));
  print_row(rule);
  for (const Row& row : rows) print_row(row);
}

void print_module_table(std::ostream& out, const ResolvedModel& model) {
  std::vector<Row> rows;
  for (const ModuleInfo& m : model.modules) {
    const bool moving = m.joint >= 0 && m.joint < model.nv();
    const ResolvedJoint* joint = moving ? &model.joints[m.joint] : nullptr;
    rows.push_back({m.id, m.type, m.parent.empty() ? "world" : m.parent,
                    m.parent_dock.empty() ? "-" : m.parent_dock, m.dock.empty() ? "-" : m.dock,
                    short_number(m.rotation_deg), m.locked ? "yes" : "no",
                    joint ? std::to_string(m.joint) : "-",
                    joint ? short_vector(joint->axis) : "-",
                    joint ? short_vector(joint->point) : "-", fmt::format("{:.3f}", m.mass)});
  }
  print_table(out,
              {"module", "type", "parent", "parent dock", "dock", "rotation [deg]", "locked",
               "joint", "joint axis (world)", "joint point (world) [m]", "mass [kg]"},
              rows);
}

void print_joint_table(std::ostream& out, const ResolvedModel& model) {
  std::vector<Row> rows;
  for (const ResolvedJoint& j : model.joints) {
    const bool has_parent = j.parent >= 0 && j.parent < model.nv();
    rows.push_back({std::to_string(j.index), j.name,
                    has_parent ? fmt::format("{} ({})", j.parent, model.joints[j.parent].name)
                               : "world",
                    to_string(j.type), short_vector(j.axis), short_vector(j.point),
                    fmt::format("{:.3f}", j.body.mass)});
  }
  print_table(out,
              {"index", "name", "parent", "type", "axis (world)", "point (world) [m]",
               "body mass [kg]"},
              rows);
}

}  // namespace

int run_describe(const std::string& path, bool json) {
  const ResolvedModel model = load_model(path);
  if (json) {
    std::cout << to_json_text(model) << '\n';
    return kExitOk;
  }
  std::string what = model.modules.empty()
                         ? std::string("resolved model")
                         : count_noun(static_cast<long long>(model.modules.size()), "module",
                                      "modules");
  std::cout << fmt::format("{} ({}): {}, {}, total mass {:.3f} kg, gravity {} m/s^2\n\n",
                           model.name, file_label(path), what,
                           count_noun(model.nv(), "degree of freedom", "degrees of freedom"),
                           model.total_mass(), short_vector(model.gravity));
  if (model.modules.empty()) {
    print_joint_table(std::cout, model);
  } else {
    print_module_table(std::cout, model);
  }
  std::cout << "\nAxes and points are in world coordinates at q = 0; q follows the joint "
               "indices.\n";
  return kExitOk;
}

void add_describe_command(CLI::App& root, Commands& commands) {
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* app = root.add_subcommand(
      "describe", "Print the resolved model: a table of modules (or joints), or its JSON");
  add_model_file_argument(*app, *path);
  app->add_flag("--json", *json,
                "Print the resolved model in the resolved-model JSON format (docs/cli.md), which "
                "every command also reads");
  commands.push_back({app, [path, json] { return run_describe(*path, *json); }});
}

}  // namespace mbgen::cli
