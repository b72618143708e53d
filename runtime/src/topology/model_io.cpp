// Reading model files: JSON text -> a topology or a resolved model, every refusal an InputError.
#include "mbgen/topology/model_io.hpp"

#include "json_checks.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <sys/stat.h>

namespace mbgen {

namespace {

std::string file_size_message(const std::string& path, long long bytes) {
  return fmt::format("{}: {} bytes, more than the limit of {} bytes for a model file", path, bytes,
                     kMaxModelFileBytes);
}

std::string joined(const std::vector<std::string>& messages) {
  std::string text;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    if (i > 0) text += '\n';
    text += messages[i];
  }
  return text;
}

using json_checks::Json;

/// Where the parser is, kept up to date by its callback, so that duplicate keys and number
/// overflows (which nlohmann reports without a position) can be named by their JSON path. Each
/// frame holds its own key or index only: the path is built when a message needs it, so memory
/// stays linear in the depth (which check_text_bounds has already capped).
class PathTracker {
 public:
  bool on_event(nlohmann::json::parse_event_t event, Json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        frames_.push_back({event == Event::object_start, {}, {}, 0});
        break;
      case Event::object_end:
      case Event::array_end:
        if (!frames_.empty()) frames_.pop_back();
        element_done();
        break;
      case Event::key: {
        Frame& frame = frames_.back();
        frame.key = parsed.get<std::string>();
        if (!frame.keys.insert(frame.key).second) {
          duplicates_.push_back(child_path() +
                                ": key given twice in the same object (JSON objects must not "
                                "repeat a key; the reader would silently keep one)");
        }
        break;
      }
      case Event::value:
        element_done();
        break;
    }
    return true;
  }

  /// The path of the value being parsed now.
  std::string child_path() const {
    std::string path;
    for (const Frame& frame : frames_)
      path = frame.object ? json_checks::key_path(path, frame.key)
                          : json_checks::index_path(path, frame.next_index);
    return path;
  }
  const std::vector<std::string>& duplicates() const { return duplicates_; }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;
    std::size_t next_index;
  };
  void element_done() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().next_index;
  }
  std::vector<Frame> frames_;
  std::vector<std::string> duplicates_;
};

/// "line L, column C: <what>" from nlohmann's "... parse error at line L, column C: <what>".
std::string parse_error_text(const nlohmann::json::parse_error& e) {
  const std::string what = e.what();
  const std::size_t at = what.find("at line ");
  if (at != std::string::npos) {
    const std::size_t colon = what.find(": ", at);
    if (colon != std::string::npos) {
      return what.substr(at + 3, colon - at - 3) + ": not valid JSON: " + what.substr(colon + 2);
    }
  }
  return "byte " + std::to_string(e.byte) + ": not valid JSON: " + what;
}

// Refuses, before parsing, what no model file needs and a hostile one uses: a NUL byte (the
// bytes after it would be ignored) and nesting deeper than kMaxJsonDepth (the parser's memory
// grows with it). One pass, tracking strings so that brackets inside them do not count.
void check_text_bounds(const std::string& text, const std::string& label) {
  long line = 1, column = 0;
  int depth = 0;
  bool in_string = false, escaped = false;
  auto refuse = [&](const std::string& what) {
    throw InputError({fmt::format("{}: line {}, column {}: {}", label, line, column, what)});
  };
  for (const char c : text) {
    ++column;
    if (c == '\0') refuse("a NUL byte (a model file is text; nothing after it would be read)");
    if (c == '\n') {
      ++line;
      column = 0;
    }
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        refuse(fmt::format("nested deeper than {} levels (the limit; model files need a few)",
                           kMaxJsonDepth));
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace

Json parse_model_json(const std::string& text, const std::string& label) {
  if (static_cast<long long>(text.size()) > kMaxModelFileBytes)
    throw InputError({file_size_message(label, static_cast<long long>(text.size()))});
  check_text_bounds(text, label);
  PathTracker tracker;
  Json doc;
  try {
    doc = Json::parse(text, [&tracker](int, nlohmann::json::parse_event_t event, Json& parsed) {
      return tracker.on_event(event, parsed);
    });
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError({label + ": " + parse_error_text(e)});
  } catch (const nlohmann::json::out_of_range& e) {
    // nlohmann refuses a number beyond the range of a double (1e999) this way.
    std::string what = e.what();
    const std::size_t close = what.find("] ");
    if (close != std::string::npos) what = what.substr(close + 2);
    const std::string path = tracker.child_path();
    throw InputError({label + ": " + (path.empty() ? std::string() : path + ": ") +
                      "not a finite number (" + what + ")"});
  }
  if (!tracker.duplicates().empty()) {
    std::vector<std::string> messages;
    for (const std::string& d : tracker.duplicates()) messages.push_back(label + ": " + d);
    throw InputError(messages);
  }
  return doc;
}

InputError::InputError(std::vector<std::string> messages)
    : std::runtime_error(joined(messages)), messages_(std::move(messages)) {}

ResolvedModel load_model_text(const std::string& text, const std::string& label) {
  const Json doc = parse_model_json(text, label);
  // A resolved model is recognised by its top-level "joints"; anything else is a topology.
  if (doc.is_object() && doc.find("joints") != doc.end()) return parse_resolved_model(doc, label);
  return resolve_topology(doc, label);
}

ResolvedModel load_model_file(const std::string& path) {
  return load_model_text(read_model_file(path), path);
}

std::string read_model_file(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0)
    throw InputError({path + ": cannot open: " + std::strerror(errno)});
  if (S_ISDIR(info.st_mode)) throw InputError({path + ": cannot open: it is a directory"});
  if (!S_ISREG(info.st_mode))
    throw InputError({path + ": cannot read: not a regular file (a device, pipe or socket "
                      "could be endless; give a file)"});
  if (info.st_size > kMaxModelFileBytes) throw InputError({file_size_message(path, info.st_size)});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path + ": cannot open: " + std::strerror(errno)});
  // Read in chunks, at most one chunk beyond the limit: the file may have grown since stat.
  std::string text;
  text.reserve(static_cast<std::size_t>(info.st_size));
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (static_cast<long long>(text.size()) > kMaxModelFileBytes)
      throw InputError({file_size_message(path, static_cast<long long>(text.size()))});
  }
  if (in.bad()) throw InputError({path + ": cannot read: " + std::strerror(errno)});
  return text;
}

}  // namespace mbgen
