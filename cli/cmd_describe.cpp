// `mbgen describe FILE [--json] [--descriptor OUT]`: the resolved model, as a table or in the
// resolved-model format; the topology hash and, on request, the binary descriptor
// (docs/descriptor.md).
#include "cli_common.hpp"

#include "mbgen/support/output_files.hpp"
#include "mbgen/topology/descriptor_io.hpp"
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

// The descriptor of a topology whose types are all built in; none (and why) otherwise.
struct DescriptorResult {
  std::vector<std::uint8_t> bytes;
  std::string refusal;   // the encoder's first message when there is no descriptor
};

DescriptorResult try_descriptor(const std::string& path, const ResolvedModel& model) {
  DescriptorResult r;
  if (model.modules.empty()) return r;   // a resolved-model file: nothing to describe
  try {
    r.bytes = encode_descriptor_file(path);
  } catch (const InputError& e) {
    r.refusal = e.messages().empty() ? std::string("refused") : e.messages().front();
  }
  return r;
}

void print_hash_line(const DescriptorResult& d, const std::string& written_to) {
  if (!d.bytes.empty()) {
    std::cout << fmt::format("Topology hash {}, descriptor {} bytes{} (docs/descriptor.md).\n",
                             topology_hash_text(topology_hash(d.bytes)), d.bytes.size(),
                             written_to.empty() ? "" : ", written to " + written_to);
  } else if (!d.refusal.empty()) {
    std::cout << "No topology hash or descriptor: " << d.refusal << '\n';
  }
}

// --descriptor OUT: the bytes, all or nothing; a file the descriptor cannot carry is refused.
void write_descriptor(const std::string& path, const std::string& out) {
  const std::vector<std::uint8_t> bytes = encode_descriptor_file(path);
  write_file_atomically(out, std::string(bytes.begin(), bytes.end()));
}

}  // namespace

int run_describe(const std::string& path, bool json, const std::string& descriptor_out) {
  const ResolvedModel model = load_model(path);
  if (!descriptor_out.empty()) write_descriptor(path, descriptor_out);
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
  print_hash_line(try_descriptor(path, model), descriptor_out);
  return kExitOk;
}

void add_describe_command(CLI::App& root, Commands& commands) {
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto descriptor = std::make_shared<std::string>();
  CLI::App* app = root.add_subcommand(
      "describe", "Print the resolved model: a table of modules (or joints) and the topology hash, or its JSON");
  add_model_file_argument(*app, *path);
  app->add_flag("--json", *json,
                "Print the resolved model in the resolved-model JSON format (docs/cli.md), which "
                "every command also reads");
  app->add_option("--descriptor", *descriptor,
                  "Also write the organism's binary topology descriptor to this file, all or "
                  "nothing (docs/descriptor.md); only built-in module types")
      ->type_name("OUT");
  commands.push_back(
      {app, [path, json, descriptor] { return run_describe(*path, *json, *descriptor); }});
}

}  // namespace mbgen::cli
