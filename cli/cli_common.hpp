// What every `mbgen` command shares: the command registry, exit codes, reading models with
// error reporting, parsing vectors given on the command line, and printing JSON numbers exactly.
#pragma once

#include "mbgen/control/control.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace mbgen::cli {

// 0 ok, 2 bad input or usage (the user can fix it), 1 anything else.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

/// A bad option value that CLI11 cannot see (a vector of the wrong length, a non-number...).
/// main prints "mbgen <command>: <message>" and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One subcommand: the CLI11 app that parses its arguments and the function that runs it once
/// parsing succeeded. Each cmd_*.cpp file adds one with an add_*_command function.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

using Commands = std::vector<Command>;

void add_check_command(CLI::App& root, Commands& commands);
void add_describe_command(CLI::App& root, Commands& commands);
void add_eval_command(CLI::App& root, Commands& commands);
void add_export_command(CLI::App& root, Commands& commands);

void add_generate_command(CLI::App& root, Commands& commands);
void add_simulate_command(CLI::App& root, Commands& commands);
void add_firmware_command(CLI::App& root, Commands& commands);
void add_profile_command(CLI::App& root, Commands& commands);
void add_analyze_command(CLI::App& root, Commands& commands);

/// What `mbgen generate` was asked for, with its defaults.
struct GenerateSettings {
  std::string file;
  std::string output_dir;        // empty: generated/<model name>
  std::string target = "portable";
  std::string scalar = "double";
  bool symbolic_params = false;
  bool stats = false;
  bool quiet = false;
};

// Command bodies, for reuse by other commands. Each returns the exit code.
int run_check(const std::string& path);
int run_describe(const std::string& path, bool json, const std::string& descriptor_out = "");
int run_generate(GenerateSettings settings);

/// Adds the positional FILE argument (a topology or a resolved-model file) to a command.
CLI::Option* add_model_file_argument(CLI::App& app, std::string& path);

/// Reads a topology or a resolved-model file. Throws InputError (exit 2) if the file is missing,
/// unreadable or invalid; the messages name the file.
ResolvedModel load_model(const std::string& path);

/// The name under which messages and summaries show a file (its file name without folders).
std::string file_label(const std::string& path);

/// Options whose value is a list of numbers: a value after them that starts with "-" (as in
/// `--q -0.5,1`) is a number, not an option. See join_negative_values.
std::set<std::string>& number_list_options();

/// CLI11 takes "-0.5,1" for a short option; rewrites `--q -0.5,1` as `--q=-0.5,1` for the
/// options in number_list_options().
std::vector<std::string> join_negative_values(std::vector<std::string> args);

/// Parses "0.1, -2,3e-4" into a vector of `expected` finite numbers. `option` names the option
/// in messages, `meaning` says what the values are. An empty text is the empty vector. Throws
/// UsageError.
Eigen::VectorXd parse_vector(const std::string& option, const std::string& text, int expected,
                             const std::string& meaning = "one per degree of freedom, in the "
                                                          "order of q");

/// Option checks with plain messages (CLI11's own print the range's bounds in 309 digits):
/// a finite number, a positive finite number, a whole number >= 0, a non-empty path.
CLI::Validator finite_number();
CLI::Validator positive_number();
CLI::Validator whole_number();
CLI::Validator non_empty_path();

/// A finite double with 17 significant digits ("{:.17g}"), which reads back to the same double.
/// Throws std::domain_error for inf and nan, which JSON cannot hold.
std::string json_number(double value);

/// Writes one JSON object, a member per line; matrices as arrays of rows, one row per line.
/// Numbers go through json_number; a non-finite one throws NonFiniteResult naming the entry.
class JsonObjectWriter {
 public:
  void add_string(const std::string& key, const std::string& value);
  void add_integer(const std::string& key, long long value);
  void add_vector(const std::string& key, const Eigen::VectorXd& value);
  void add_matrix(const std::string& key, const Eigen::MatrixXd& value);
  void add_number(const std::string& key, double value);
  void add_bool(const std::string& key, bool value);
  /// A value already written as JSON (null, a list of integers, a small object).
  void add_raw(const std::string& key, const std::string& json);
  /// The finished object, with a final newline.
  std::string str() const;

 private:
  void begin_member(const std::string& key);
  std::string number(const std::string& where, double value) const;
  std::string text_;
};

/// A result that JSON cannot hold (inf or nan): the state or the model is out of range.
class NonFiniteResult : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "1 degree of freedom", "12 degrees of freedom".
std::string count_noun(long long count, const std::string& singular, const std::string& plural);

/// The names --controller and --estimator take: the control code's tables (control/names.hpp).
std::vector<std::string> strategy_names();
std::vector<std::string> estimator_names();
/// The strategy or estimator of that name. Throws UsageError naming `option`.
control::StrategyKind parse_strategy(const std::string& option, const std::string& name);
control::EstimatorKind parse_estimator(const std::string& option, const std::string& name);

}  // namespace mbgen::cli
