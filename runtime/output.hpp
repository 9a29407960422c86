#pragma once
// Result files are written atomically (temp file + rename) so an interrupted run never
// leaves a torn file and nothing already written is lost.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace ppi {

/// How hard write_file_atomic works for a file to survive a crash of the machine, not only of ppi.
enum class Durability {
  process,  ///< rename only: a killed process leaves the old or the new file, whole
  machine,  ///< also fsync the file before the rename and its directory after: a power cut too
};

/// Writes `content` to `path` via a temporary file in the same directory and a rename.
/// Creates missing parent directories. Throws std::runtime_error with the path on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content, Durability durability = Durability::process);

/// fsync of an existing file (appended traces before a checkpoint counts their bytes); a missing
/// file is no error.
void sync_file(const std::filesystem::path& path);

/// The whole content of `path` (bytes as they are), or nothing when it cannot be opened or read.
std::optional<std::string> read_file(const std::filesystem::path& path);

}  // namespace ppi
