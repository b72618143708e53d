// From a resolved model to C99 source files: the functions of the registry
// (function_registry.hpp), each derived and printed, and the files assembled from the templates
// of templates/model/.
#pragma once

#include "mbgen/generator/c_printer.hpp"
#include "mbgen/support/sha256.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <functional>
#include <string>
#include <vector>

namespace mbgen::generator {

enum class Target { Portable, Blackfin };

const char* target_name(Target target);

struct GenerateOptions {
  Scalar scalar = Scalar::Double;
  Target target = Target::Portable;
  bool symbolic_parameters = false;   // inertial parameters as a run-time input array
  /// A temporary used exactly once is printed inside its single use (docs/generator.md);
  /// false declares every temporary (the form the tests hold the inlined code against).
  bool inline_single_use = true;
  std::string command_line;           // how to regenerate, for the file header
  /// Progress: (stage, fraction done in [0, 1]). Called often; may be empty.
  std::function<void(const std::string&, double)> progress;
};

/// One emitted C function.
struct FunctionReport {
  std::string name;          // e.g. "mass_matrix"
  OpCounts ops;
  long temporaries = 0;      // the `const S tK = ...;` lines of the function
  long inlined = 0;          // temporaries used once and printed inside their single use
  double seconds = 0.0;      // derivation and printing time
};

struct GeneratedFile {
  std::string name;          // file name, e.g. "snake5_dynamics.c"
  std::string text;
};

struct GeneratedCode {
  std::string prefix;        // C identifier prefix, e.g. "snake5"
  std::string class_name;    // the C++ wrapper's class in namespace mbgen_generated: "Snake5Model"
  std::string size_macro;    // the header's macro of the model's size: "SNAKE5_DOF"
  std::string header_file;   // "snake5_dynamics.h": the macros and the prototypes
  std::string source_file;   // "snake5_dynamics.c": the functions
  std::string wrapper_file;  // "snake5_model.hpp": the C++ wrapper class
  std::string model_hash;    // sha256 of the resolved model's JSON
  std::vector<GeneratedFile> files;         // the three files above, in that order
  std::vector<FunctionReport> functions;    // registry order
};

/// Derives every function for `model` and fills the templates. Deterministic: the same model
/// and options give byte-identical files.
GeneratedCode generate(const ResolvedModel& model, const GenerateOptions& options);

/// A C identifier from a model name: letters, digits and single underscores, not starting with a
/// digit or an underscore. A name that had to change gets 8 hex digits of its SHA-256 appended,
/// so that two names never share an identifier ("a-b" and "a.b", two all-unicode names).
std::string c_identifier(const std::string& name);

/// The generator's version string.
const char* generator_version();

}  // namespace mbgen::generator
