// Outputs all or nothing (support/output_files.hpp).
#include "mbgen/support/output_files.hpp"

#include <fmt/format.h>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace mbgen {

namespace fs = std::filesystem;

namespace {

// A hidden name beside `target`, unique to this process and call.
std::string sibling_name(const std::string& target, const char* role, std::size_t index) {
  const fs::path path(target);
  return (path.parent_path() /
          fmt::format(".{}.mbgen-{}-{}-{}", path.filename().string(), role,
                      static_cast<long>(::getpid()), index))
      .string();
}

std::runtime_error cannot_write(const std::string& target, const std::string& reason) {
  return std::runtime_error("cannot write " + target + (reason.empty() ? "" : ": " + reason));
}

}  // namespace

OutputTransaction::~OutputTransaction() {
  if (!done_) rollback();
}

void OutputTransaction::make_parent_folders(const std::string& target) {
  const fs::path parent = fs::path(target).parent_path();
  if (parent.empty()) return;
  std::vector<fs::path> missing;
  for (fs::path p = parent; !p.empty() && !fs::exists(p); p = p.parent_path()) {
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  const fs::path existing = missing.empty() ? parent : missing.back().parent_path();
  std::error_code ignored;
  if (!existing.empty() && !fs::is_directory(existing, ignored))
    throw cannot_write(target, existing.string() + " is not a folder");
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    std::error_code error;
    if (!fs::create_directory(*it, error) && error)
      throw cannot_write(target, "cannot create the folder " + it->string() + ": " +
                                     error.message());
    created_folders_.push_back(it->string());
  }
}

std::string OutputTransaction::stage_path(const std::string& target) {
  if (target.empty()) throw cannot_write("an empty path", "");
  try {
    make_parent_folders(target);
  } catch (...) {
    rollback();
    throw;
  }
  Staged s;
  s.target = target;
  s.temporary = sibling_name(target, "new", staged_.size());
  s.backup = sibling_name(target, "old", staged_.size());
  staged_.push_back(s);
  return s.temporary;
}

std::string OutputTransaction::stage_text(const std::string& target, const std::string& text) {
  const std::string temporary = stage_path(target);
  std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
  const std::string reason = file ? "" : std::strerror(errno);
  if (file) {
    file << text;
    file.close();
  }
  if (!file) {
    rollback();
    throw cannot_write(target, reason);
  }
  return temporary;
}

void OutputTransaction::commit() {
  for (Staged& s : staged_) {
    const std::string problem = place(s);
    if (!problem.empty()) {
      const std::string target = s.target;   // rollback() forgets the staged files
      rollback();
      throw cannot_write(target, problem);
    }
  }
  for (const Staged& s : staged_)
    if (s.replaced) std::remove(s.backup.c_str());
  done_ = true;
}

// Moves one staged file into place (the old one aside first): "" or why it failed.
std::string OutputTransaction::place(Staged& s) {
  std::error_code error;
  if (!fs::exists(s.temporary, error)) return "nothing was produced";
  if (fs::is_directory(s.target, error)) return "it is a folder";
  if (fs::exists(s.target, error)) {
    if (std::rename(s.target.c_str(), s.backup.c_str()) != 0) return std::strerror(errno);
    s.replaced = true;
  }
  if (std::rename(s.temporary.c_str(), s.target.c_str()) != 0) return std::strerror(errno);
  s.placed = true;
  return "";
}

std::vector<std::string> OutputTransaction::targets() const {
  std::vector<std::string> out;
  for (const Staged& s : staged_) out.push_back(s.target);
  return out;
}

std::string OutputTransaction::with_target_names(std::string text) const {
  for (const Staged& s : staged_) {
    for (std::size_t at = text.find(s.temporary); at != std::string::npos;
         at = text.find(s.temporary, at + s.target.size())) {
      text.replace(at, s.temporary.size(), s.target);
    }
  }
  return text;
}

void OutputTransaction::rollback() noexcept {
  for (auto it = staged_.rbegin(); it != staged_.rend(); ++it) {
    if (it->placed) std::remove(it->target.c_str());
    if (it->replaced) std::rename(it->backup.c_str(), it->target.c_str());
    std::remove(it->temporary.c_str());
  }
  staged_.clear();
  for (auto it = created_folders_.rbegin(); it != created_folders_.rend(); ++it) {
    std::error_code ignored;
    fs::remove(*it, ignored);   // only if empty: it was created for us
  }
  created_folders_.clear();
  done_ = true;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  OutputTransaction output;
  output.stage_text(path, text);
  output.commit();
}

}  // namespace mbgen
