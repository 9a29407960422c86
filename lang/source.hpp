#pragma once
// The texts a spec is made of. A SourceManager owns every file of one run (the spec, the files it
// includes, an in-memory text such as a `--set` flag) and gives each an id; an AST node points
// into a file with a Span {file id, begin offset, end offset}, and the manager turns that back
// into the `file:line:col` of a diagnostic. It also resolves the paths a spec names: an
// `include "x.ppl"` relative to the including file, and a problem file relative to the spec and
// then a search path (`--problems DIR`, then the PPI_PROBLEM_PATH environment variable).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "runtime/diagnostic.hpp"

namespace ppi::lang {

/// Index of a file in its SourceManager.
using FileId = std::uint32_t;
inline constexpr FileId kNoFile = 0xFFFFFFFFu;

/// A half-open byte range [begin, end) of one file. A default Span is invalid (no file).
struct Span {
  FileId file = kNoFile;
  std::uint32_t begin = 0;
  std::uint32_t end = 0;

  bool valid() const { return file != kNoFile; }
  std::uint32_t size() const { return end - begin; }
  friend bool operator==(const Span&, const Span&) = default;
};

/// The span from the start of `a` to the end of `b` (both in the same file); an invalid operand
/// yields the other one.
Span join(const Span& a, const Span& b);

/// 1-based line and column; the column counts bytes, as in runtime/diagnostic.hpp.
struct LineCol {
  int line = 0;
  int col = 0;
  friend bool operator==(const LineCol&, const LineCol&) = default;
};

class SourceManager {
 public:
  /// Registers an in-memory text. `name` is how diagnostics name it and the path against which
  /// its includes resolve; an include that names it (after lexical normalisation) finds it
  /// before the disk is consulted. Registering a name twice replaces nothing: the first text wins
  /// and its id is returned.
  FileId add_file(std::string name, std::string text);

  /// Reads `path` (or returns the already loaded / in-memory file of that path). `display_name`
  /// is how diagnostics name it (default: `path` as given). Returns nullopt and sets *error to
  /// the reason when the file cannot be read (missing, a directory, larger than 4 GiB, disk
  /// access disabled).
  std::optional<FileId> load(const std::filesystem::path& path, std::string* error = nullptr,
                             std::optional<std::string> display_name = std::nullopt);

  /// Loads `written`, as written in file `from`, relative to the directory of `from` (an
  /// absolute path as is). The new file's display name is the includer's directory joined with
  /// `written`, so diagnostics show paths the user recognises.
  std::optional<FileId> load_relative(FileId from, std::string_view written, std::string* error = nullptr);

  /// Resolves `written` as written in `from`: an absolute path as is, otherwise relative to the
  /// directory of `from`, then relative to each directory of `search` in order. Returns the
  /// first candidate that exists as a regular file (or in memory), or nullopt.
  std::optional<std::filesystem::path> resolve(FileId from, std::string_view written,
                                               std::span<const std::filesystem::path> search = {}) const;

  /// The path `written` denotes relative to the directory of `from` (whether or not it exists).
  std::filesystem::path relative_to(FileId from, std::string_view written) const;

  /// When false, load() only finds in-memory files (the fuzzer and some tests).
  void set_disk_access(bool allowed) { disk_access_ = allowed; }

  std::size_t size() const { return files_.size(); }
  const std::string& name(FileId id) const { return files_.at(id).name; }
  std::string_view text(FileId id) const { return files_.at(id).text; }
  /// The path on disk (or the in-memory name) the file was read from.
  const std::filesystem::path& path(FileId id) const { return files_.at(id).path; }

  /// Line and column of a byte offset (an offset past the end maps to the end).
  LineCol line_col(FileId id, std::uint32_t offset) const;
  /// Diagnostic position of the start of `span` (line 0 for an invalid span).
  SourcePos position(const Span& span) const;
  /// Diagnostic position of the end of `span` (the column just past its last byte).
  SourcePos end_position(const Span& span) const;
  /// Line `line` (1-based) of file `id` without its line terminator, "" when out of range.
  std::string_view line(FileId id, int line) const;
  /// The text a span covers.
  std::string_view slice(const Span& span) const;

  /// Where a file was first included from (the span of the include's file name); invalid for a
  /// file nobody included.
  const Span& included_from(FileId id) const { return files_.at(id).included_from; }
  void set_included_from(FileId id, const Span& where);

 private:
  struct File {
    std::string name;
    std::filesystem::path path;
    std::string key;  // identity: canonical path on disk, or "mem:" + normalised name
    std::string text;
    std::vector<std::uint32_t> line_starts;
    Span included_from;
  };
  FileId add(std::string name, std::filesystem::path path, std::string key, std::string text);
  std::optional<std::string> memory_key(const std::filesystem::path& p) const;

  std::vector<File> files_;
  std::unordered_map<std::string, FileId> by_key_;
  bool disk_access_ = true;
};

/// Name of the environment variable holding extra problem directories (separated by ':').
inline constexpr const char* kProblemPathVariable = "PPI_PROBLEM_PATH";

/// The search path for problem files: the `--problems` directories first, then the entries of
/// $PPI_PROBLEM_PATH (empty entries skipped).
std::vector<std::filesystem::path> problem_search_path(std::span<const std::filesystem::path> flag_dirs);

}  // namespace ppi::lang
