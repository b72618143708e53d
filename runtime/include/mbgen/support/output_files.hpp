// Writing outputs all or nothing. A command that writes several files (generate's sources, a
// firmware folder, simulate's CSV and plot) stages every file first, each beside its target
// under a hidden temporary name, and only when all are staged renames them into place; a
// failure at any point (a full disk, a name too long, a target that is a folder) removes what
// was staged, puts back every file already replaced and removes the folders it created, so the
// outputs are exactly as they were. Files beside the targets are never touched. Messages name
// the target, never a temporary.
#pragma once

#include <string>
#include <vector>

namespace mbgen {

class OutputTransaction {
 public:
  OutputTransaction() = default;
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  /// Rolls back whatever was not committed.
  ~OutputTransaction();

  /// Stages `text` as the new content of `target` (folders created as needed) and returns
  /// where it is staged (for a program that reads it before the commit, such as gnuplot).
  /// Throws std::runtime_error naming the target; the transaction is then rolled back.
  std::string stage_text(const std::string& target, const std::string& text);
  /// The path where a program should write `target`'s new content (for files another program
  /// makes, such as gnuplot's PNG): staged like stage_text once it exists at commit.
  std::string stage_path(const std::string& target);
  /// Renames every staged file into place. Throws std::runtime_error naming the target that
  /// failed, after rolling everything back.
  void commit();
  /// The targets, in staging order.
  std::vector<std::string> targets() const;
  /// `text` with every staged name replaced by its target's: messages of other programs
  /// (gnuplot's) name what the user asked for, never a temporary.
  std::string with_target_names(std::string text) const;

 private:
  struct Staged {
    std::string target, temporary, backup;
    bool replaced = false, placed = false;
  };
  std::string place(Staged& s);
  void rollback() noexcept;
  void make_parent_folders(const std::string& target);
  std::vector<Staged> staged_;
  std::vector<std::string> created_folders_;   // deepest last
  bool done_ = false;
};

/// Writes `text` to `path` all or nothing (a one-file transaction): a reader never sees half a
/// file, and a failure leaves the old file as it was. Throws std::runtime_error naming the file.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace mbgen
