#include "cli_common.hpp"

#include "mbgen/topology/model_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace mbgen::cli {

CLI::Option* add_model_file_argument(CLI::App& app, std::string& path) {
  return app.add_option("file", path, "Topology file, or resolved-model file (describe --json)")
      ->required()
      ->type_name("FILE");
}

std::string file_label(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  return name.empty() ? path : name;
}

ResolvedModel load_model(const std::string& path) {
  // Checked here so that a mistyped path gets the same plain message whatever the reader says.
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) {
    throw InputError({fmt::format("{}: no such file", path)});
  }
  if (std::filesystem::is_directory(status)) {
    throw InputError({fmt::format("{}: is a directory, not a topology file", path)});
  }
  if (!std::ifstream(path)) {
    throw InputError({fmt::format("{}: cannot open the file for reading", path)});
  }
  return load_model_file(path);
}

std::set<std::string>& number_list_options() {
  static std::set<std::string> names;
  return names;
}

std::vector<std::string> join_negative_values(std::vector<std::string> args) {
  std::vector<std::string> out;
  out.reserve(args.size());
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& next = i + 1 < args.size() ? args[i + 1] : std::string();
    const bool negative_number =
        next.size() >= 2 && next[0] == '-' &&
        (std::isdigit(static_cast<unsigned char>(next[1])) || next[1] == '.');
    if (number_list_options().count(args[i]) && negative_number) {
      out.push_back(args[i] + "=" + next);
      ++i;
    } else {
      out.push_back(args[i]);
    }
  }
  return out;
}

namespace {

std::string trim(const std::string& text) {
  const char* space = " \t\n\r";
  const auto first = text.find_first_not_of(space);
  if (first == std::string::npos) return std::string();
  const auto last = text.find_last_not_of(space);
  return text.substr(first, last - first + 1);
}

}  // namespace

Eigen::VectorXd parse_vector(const std::string& option, const std::string& text, int expected,
                             const std::string& meaning) {
  std::vector<double> values;
  if (!trim(text).empty()) {
    std::size_t start = 0;
    for (int item = 1;; ++item) {
      const std::size_t comma = text.find(',', start);
      const std::string raw =
          trim(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (raw.empty()) {
        throw UsageError(fmt::format("{}: item {} of \"{}\" is empty", option, item, text));
      }
      // from_chars takes no leading '+'; a user may well write one.
      const std::size_t skip = raw.size() > 1 && raw[0] == '+' && raw[1] != '-' ? 1 : 0;
      double value = 0.0;
      const char* first = raw.data() + skip;
      const char* last = raw.data() + raw.size();
      const auto [end, ec] = std::from_chars(first, last, value);
      if (ec == std::errc::result_out_of_range) {
        throw UsageError(fmt::format("{}: \"{}\" is out of the range of a double", option, raw));
      }
      if (ec != std::errc() || end != last) {
        throw UsageError(fmt::format("{}: \"{}\" is not a number", option, raw));
      }
      if (!std::isfinite(value)) {
        throw UsageError(fmt::format("{}: \"{}\" is not a finite number", option, raw));
      }
      values.push_back(value);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (static_cast<int>(values.size()) != expected) {
    throw UsageError(fmt::format("{}: expected {} ({}), got {}", option,
                                 count_noun(expected, "value", "values"), meaning, values.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), expected);
}

namespace {

// A CLI11 check from a predicate on the parsed number: "" if it holds, else `wanted`.
CLI::Validator number_check(bool (*holds)(double), const std::string& wanted,
                            const std::string& name) {
  return CLI::Validator(
      [holds, wanted](std::string& text) -> std::string {
        try {
          if (holds(parse_vector("", text, 1)(0))) return "";
        } catch (const UsageError&) {
        }
        return "\"" + text + "\" is not " + wanted;
      },
      "", name);
}

}  // namespace

CLI::Validator finite_number() {
  return number_check([](double) { return true; }, "a finite number", "FINITE");
}

CLI::Validator positive_number() {
  return number_check([](double v) { return v > 0.0; }, "a positive finite number", "POSITIVE");
}

CLI::Validator whole_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 20 &&
                            std::all_of(text.begin(), text.end(), [](char c) {
                              return std::isdigit(static_cast<unsigned char>(c)) != 0;
                            });
        std::uint64_t value = 0;
        const char* last = text.data() + text.size();
        if (digits && std::from_chars(text.data(), last, value).ptr == last) return "";
        return "\"" + text + "\" is not a whole number from 0 to 2^64 - 1";
      },
      "", "WHOLE");
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& text) -> std::string { return text.empty() ? "an empty path" : ""; }, "",
      "PATH");
}

std::string json_number(double value) {
  if (!std::isfinite(value)) throw std::domain_error("non-finite number");
  return fmt::format("{:.17g}", value);
}

void JsonObjectWriter::begin_member(const std::string& key) {
  text_ += text_.empty() ? "{\n" : ",\n";
  text_ += "  " + nlohmann::json(key).dump() + ": ";
}

std::string JsonObjectWriter::number(const std::string& where, double value) const {
  if (!std::isfinite(value)) {
    throw NonFiniteResult(fmt::format("{} = {} is not finite: the state is out of range or the "
                                      "model is degenerate (a singular mass matrix?)",
                                      where, value));
  }
  return json_number(value);
}

void JsonObjectWriter::add_string(const std::string& key, const std::string& value) {
  begin_member(key);
  text_ += nlohmann::json(value).dump();
}

void JsonObjectWriter::add_integer(const std::string& key, long long value) {
  begin_member(key);
  text_ += std::to_string(value);
}

void JsonObjectWriter::add_vector(const std::string& key, const Eigen::VectorXd& value) {
  begin_member(key);
  text_ += "[";
  for (Eigen::Index i = 0; i < value.size(); ++i) {
    if (i > 0) text_ += ", ";
    text_ += number(fmt::format("{}[{}]", key, i), value[i]);
  }
  text_ += "]";
}

void JsonObjectWriter::add_matrix(const std::string& key, const Eigen::MatrixXd& value) {
  begin_member(key);
  if (value.rows() == 0) {
    text_ += "[]";
    return;
  }
  text_ += "[\n";
  for (Eigen::Index i = 0; i < value.rows(); ++i) {
    text_ += "    [";
    for (Eigen::Index j = 0; j < value.cols(); ++j) {
      if (j > 0) text_ += ", ";
      text_ += number(fmt::format("{}[{}][{}]", key, i, j), value(i, j));
    }
    text_ += i + 1 < value.rows() ? "],\n" : "]\n";
  }
  text_ += "  ]";
}

void JsonObjectWriter::add_number(const std::string& key, double value) {
  begin_member(key);
  text_ += number(key, value);
}

void JsonObjectWriter::add_bool(const std::string& key, bool value) {
  begin_member(key);
  text_ += value ? "true" : "false";
}

void JsonObjectWriter::add_raw(const std::string& key, const std::string& json) {
  begin_member(key);
  text_ += json;
}

std::string JsonObjectWriter::str() const { return (text_.empty() ? "{" : text_) + "\n}\n"; }

std::string count_noun(long long count, const std::string& singular, const std::string& plural) {
  return fmt::format("{} {}", count, count == 1 ? singular : plural);
}

std::vector<std::string> strategy_names() {
  std::vector<std::string> names;
  for (int i = 0; i < control::kStrategyCount; ++i)
    names.push_back(control::strategy_names()[i].name);
  return names;
}

std::vector<std::string> estimator_names() {
  std::vector<std::string> names;
  for (int i = 0; i < control::kEstimatorCount; ++i)
    names.push_back(control::estimator_names()[i].name);
  return names;
}

control::StrategyKind parse_strategy(const std::string& option, const std::string& name) {
  control::StrategyKind kind;
  if (!control::parse_strategy(name.c_str(), &kind))
    throw UsageError(option + ": unknown controller " + name);
  return kind;
}

control::EstimatorKind parse_estimator(const std::string& option, const std::string& name) {
  control::EstimatorKind kind;
  if (!control::parse_estimator(name.c_str(), &kind))
    throw UsageError(option + ": unknown estimator " + name);
  return kind;
}

}  // namespace mbgen::cli
