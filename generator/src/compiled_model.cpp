#include "mbgen/generator/compiled_model.hpp"

#include "mbgen/generator/templates.hpp"
#include "mbgen/support/process.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace mbgen::generator {

namespace fs = std::filesystem;

namespace {

std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

// The largest generated model compiles in about a minute at -O2; a hung compiler must not hang
// the caller.
constexpr int kCompileSeconds = 3600;

fs::path default_cache_dir() {
  if (const std::string dir = environment("MBGEN_CACHE_DIR"); !dir.empty()) return dir;
  if (const std::string dir = environment("XDG_CACHE_HOME"); !dir.empty()) return fs::path(dir) / "mbgen";
  if (const std::string home = environment("HOME"); !home.empty())
    return fs::path(home) / ".cache" / "mbgen";
  return fs::temp_directory_path() / "mbgen-cache";
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// Calls a generated C function of A inputs and B outputs, void f(const S*..., S*...), whatever A
// and B are (the registry's functions have one to three of each).
template <typename S, std::size_t... I, std::size_t... O>
void invoke_as(void* fn, const S* const* in, S* const* out, std::index_sequence<I...>,
               std::index_sequence<O...>) {
  using Function = void (*)(std::conditional_t<true, const S*, decltype(I)>...,
                            std::conditional_t<true, S*, decltype(O)>...);
  reinterpret_cast<Function>(fn)(in[I]..., out[O]...);
}

template <typename S, std::size_t A, std::size_t... O>
void invoke_with_inputs(void* fn, const S* const* in, S* const* out, std::size_t b,
                        std::index_sequence<O...>) {
  // One candidate per output count 1..3; the one with b outputs runs.
  ((b == O + 1 ? invoke_as<S>(fn, in, out, std::make_index_sequence<A>(),
                              std::make_index_sequence<O + 1>())
               : void()),
   ...);
}

template <typename S>
void invoke(void* fn, const S* const* in, std::size_t a, S* const* out, std::size_t b) {
  if (a < 1 || a > 3 || b < 1 || b > 3)
    throw std::logic_error("no generated function has this signature");
  const auto outputs = std::make_index_sequence<3>();
  if (a == 1) invoke_with_inputs<S, 1>(fn, in, out, b, outputs);
  if (a == 2) invoke_with_inputs<S, 2>(fn, in, out, b, outputs);
  if (a == 3) invoke_with_inputs<S, 3>(fn, in, out, b, outputs);
}

// A float model: round the inputs to float, widen the outputs back.
void invoke_float(void* fn, int n, const FunctionSpec& spec, const double* const* inputs,
                  double* const* outputs) {
  const int a = spec.inputs.size(), b = spec.outputs.size();
  std::vector<std::vector<float>> in_buffers, out_buffers;
  std::vector<const float*> in;
  std::vector<float*> out;
  for (int k = 0; k < a; ++k) in_buffers.emplace_back(inputs[k], inputs[k] + n);
  for (int k = 0; k < b; ++k)
    out_buffers.emplace_back(static_cast<std::size_t>(spec.outputs[k].size.of(n)));
  for (auto& buffer : in_buffers) in.push_back(buffer.data());
  for (auto& buffer : out_buffers) out.push_back(buffer.data());
  invoke<float>(fn, in.data(), in.size(), out.data(), out.size());
  for (int k = 0; k < b; ++k)
    std::copy(out_buffers[k].begin(), out_buffers[k].end(), outputs[k]);
}

}  // namespace

std::vector<GeneratedFile> blackfin_host_library_files() {
  std::vector<GeneratedFile> files;
  for (const auto& [name, text] : embedded_dsp_files()) files.push_back({name, text});
  return files;
}

std::shared_ptr<CompiledModel> CompiledModel::build(const ResolvedModel& model,
                                                    const GenerateOptions& generate_options,
                                                    const CompileOptions& compile_options) {
  std::shared_ptr<CompiledModel> compiled(new CompiledModel());
  compiled->code_ = generate(model, generate_options);
  compiled->n_ = model.nv();
  compiled->scalar_ = generate_options.scalar;
  compiled->prefix_ = compiled->code_.prefix;

  const bool blackfin = generate_options.target == Target::Blackfin;
  std::string compiler = compile_options.compiler;
  if (compiler.empty()) compiler = environment("CC");
  if (compiler.empty()) compiler = "cc";
  // Everything the compiler sees: the generated files, and for the Blackfin target the host
  // DSP library beside them.
  std::vector<GeneratedFile> sources = compiled->code_.files;
  if (blackfin) {
    const std::vector<GeneratedFile> dsp = blackfin_host_library_files();
    sources.insert(sources.end(), dsp.begin(), dsp.end());
  }
  std::string sources_text;
  for (const GeneratedFile& f : sources) sources_text += f.name + "\n" + f.text;
  const std::string key =
      sha256_hex(sources_text + compiler + compile_options.optimisation).substr(0, 24);

  const fs::path cache = compile_options.cache_dir.empty() ? default_cache_dir()
                                                           : fs::path(compile_options.cache_dir);
  fs::create_directories(cache);
  const fs::path library = cache / (compiled->prefix_ + "-" + key + ".so");
  if (!fs::exists(library)) {
    // Build in a private folder and rename into place, so that a concurrent or interrupted
    // build never leaves a half-written object where another process would load it.
    const fs::path work = cache / fmt::format("build-{}-{}", key, getpid());
    fs::create_directories(work);
    std::vector<std::string> argv = split_words(compiler);   // $CC may be "ccache gcc"
    if (argv.empty()) throw std::runtime_error("no C compiler: $CC is blank");
    for (const std::string& flag : {std::string("-std=c99"), compile_options.optimisation})
      for (const std::string& word : split_words(flag)) argv.push_back(word);
    argv.insert(argv.end(), {"-fPIC", "-shared", "-I" + work.string()});
    for (const GeneratedFile& f : sources) {
      write_file(work / f.name, f.text);
      if (f.name.size() > 2 && f.name.substr(f.name.size() - 2) == ".c")
        argv.push_back((work / f.name).string());
    }
    const fs::path temporary = work / "model.so";
    argv.insert(argv.end(), {"-o", temporary.string(), "-lm"});
    const std::string failed = "compiling the generated code failed (" + work.string() + "):\n";
    ToolRun run;
    try {
      run = run_tool(argv, "", kCompileSeconds);
    } catch (const std::exception& e) {
      throw std::runtime_error(failed + e.what());
    }
    if (run.timed_out)
      throw std::runtime_error(failed + fmt::format("timed out after {} s", kCompileSeconds));
    if (run.exit_code != 0) throw std::runtime_error(failed + run.out + run.err);
    fs::rename(temporary, library);
    std::error_code ignored;
    fs::remove_all(work, ignored);
  }
  compiled->path_ = library.string();
  compiled->handle_ = dlopen(compiled->path_.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!compiled->handle_)
    throw std::runtime_error(std::string("cannot load the generated model: ") + dlerror());
  for (int f = 0; f < kFunctionCount; ++f)
    compiled->functions_[f] = compiled->symbol(kEmittedFunctions[f].name);
  return compiled;
}

CompiledModel::~CompiledModel() {
  if (handle_) dlclose(handle_);
}

void* CompiledModel::symbol(const std::string& function) const {
  const std::string name = prefix_ + "_" + function;
  void* fn = dlsym(handle_, name.c_str());
  if (!fn) throw std::runtime_error("the generated model has no function " + name);
  return fn;
}

void CompiledModel::call(FunctionId function, std::initializer_list<const double*> inputs,
                         std::initializer_list<double*> outputs) const {
  const FunctionSpec& spec = function_spec(function);
  if (static_cast<int>(inputs.size()) != spec.inputs.size() ||
      static_cast<int>(outputs.size()) != spec.outputs.size())
    throw std::logic_error(std::string("wrong number of arrays for ") + spec.name);
  call(function, inputs.begin(), outputs.begin());
}

void CompiledModel::call(FunctionId function, const double* const* inputs,
                         double* const* outputs) const {
  const FunctionSpec& spec = function_spec(function);
  void* fn = functions_[static_cast<int>(function)];
  if (scalar_ == generator::Scalar::Float) return invoke_float(fn, n_, spec, inputs, outputs);
  invoke<double>(fn, inputs, static_cast<std::size_t>(spec.inputs.size()), outputs,
                 static_cast<std::size_t>(spec.outputs.size()));
}

}  // namespace mbgen::generator
