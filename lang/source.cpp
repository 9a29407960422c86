#include "lang/source.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include "runtime/text.hpp"

namespace ppi::lang {

namespace fs = std::filesystem;

Span join(const Span& a, const Span& b) {
  if (!a.valid()) return b;
  if (!b.valid()) return a;
  return Span{a.file, std::min(a.begin, b.begin), std::max(a.end, b.end)};
}

FileId SourceManager::add(std::string name, fs::path path, std::string key, std::string text) {
  File f;
  f.name = std::move(name);
  f.path = std::move(path);
  f.key = key;
  f.text = std::move(text);
  f.line_starts.push_back(0);
  for (std::size_t i = 0; i < f.text.size(); ++i)
    if (f.text[i] == '\n') f.line_starts.push_back(static_cast<std::uint32_t>(i + 1));
  const auto id = static_cast<FileId>(files_.size());
  files_.push_back(std::move(f));
  by_key_.emplace(std::move(key), id);
  return id;
}

FileId SourceManager::add_file(std::string name, std::string text) {
  std::string key = "mem:" + fs::path(name).lexically_normal().generic_string();
  if (auto it = by_key_.find(key); it != by_key_.end()) return it->second;
  if (text.size() >= 0xFFFFFFF0u) text.resize(0xFFFFFFF0u);
  fs::path path = name;
  return add(std::move(name), std::move(path), std::move(key), std::move(text));
}

std::optional<std::string> SourceManager::memory_key(const fs::path& p) const {
  std::string key = "mem:" + p.lexically_normal().generic_string();
  if (by_key_.count(key)) return key;
  return std::nullopt;
}

std::optional<FileId> SourceManager::load(const fs::path& path, std::string* error,
                                          std::optional<std::string> display_name) {
  auto fail = [&](std::string why) -> std::optional<FileId> {
    if (error) *error = std::move(why);
    return std::nullopt;
  };
  if (auto key = memory_key(path)) return by_key_.at(*key);
  if (!disk_access_) return fail("No such file or directory");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return fail("No such file or directory");
  if (fs::is_directory(st)) return fail("Is a directory");
  fs::path canonical = fs::weakly_canonical(path, ec);
  std::string key = "disk:" + (ec ? path.lexically_normal().generic_string() : canonical.generic_string());
  if (auto it = by_key_.find(key); it != by_key_.end()) return it->second;
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot be opened for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text(text::without_bom(ss.view()));  // a leading byte-order mark is not part of the spec
  if (text.size() >= 0xFFFFFFF0u) return fail("larger than 4 GiB");
  return add(display_name ? std::move(*display_name) : path.string(), path, std::move(key), std::move(text));
}

fs::path SourceManager::relative_to(FileId from, std::string_view written) const {
  fs::path w{std::string(written)};
  if (w.is_absolute() || from >= files_.size()) return w;
  return (files_[from].path.parent_path() / w).lexically_normal();
}

std::optional<FileId> SourceManager::load_relative(FileId from, std::string_view written, std::string* error) {
  fs::path w{std::string(written)};
  fs::path disk = relative_to(from, written);
  std::string display = w.is_absolute() || from >= files_.size()
                            ? w.string()
                            : (fs::path(files_[from].name).parent_path() / w).lexically_normal().string();
  return load(disk, error, std::move(display));
}

std::optional<fs::path> SourceManager::resolve(FileId from, std::string_view written,
                                               std::span<const fs::path> search) const {
  auto exists = [&](const fs::path& p) {
    if (memory_key(p)) return true;
    if (!disk_access_) return false;
    std::error_code ec;
    return fs::is_regular_file(p, ec);
  };
  fs::path w{std::string(written)};
  if (written.empty()) return std::nullopt;
  if (w.is_absolute()) return exists(w) ? std::optional<fs::path>(w) : std::nullopt;
  if (fs::path p = relative_to(from, written); exists(p)) return p;
  for (const fs::path& dir : search)
    if (fs::path p = (dir / w).lexically_normal(); exists(p)) return p;
  return std::nullopt;
}

LineCol SourceManager::line_col(FileId id, std::uint32_t offset) const {
  const File& f = files_.at(id);
  offset = std::min<std::uint32_t>(offset, static_cast<std::uint32_t>(f.text.size()));
  auto it = std::upper_bound(f.line_starts.begin(), f.line_starts.end(), offset);
  const auto line = static_cast<int>(it - f.line_starts.begin());
  return {line, static_cast<int>(offset - f.line_starts[static_cast<std::size_t>(line - 1)]) + 1};
}

SourcePos SourceManager::position(const Span& span) const {
  if (!span.valid() || span.file >= files_.size()) return {};
  const LineCol lc = line_col(span.file, span.begin);
  return {files_[span.file].name, lc.line, lc.col};
}

SourcePos SourceManager::end_position(const Span& span) const {
  if (!span.valid() || span.file >= files_.size()) return {};
  const LineCol lc = line_col(span.file, span.end);
  return {files_[span.file].name, lc.line, lc.col};
}

std::string_view SourceManager::line(FileId id, int line) const { return source_line_of(files_.at(id).text, line); }

std::string_view SourceManager::slice(const Span& span) const {
  if (!span.valid() || span.file >= files_.size()) return {};
  std::string_view t = files_[span.file].text;
  if (span.begin > t.size()) return {};
  return t.substr(span.begin, std::min<std::size_t>(span.end, t.size()) - span.begin);
}

void SourceManager::set_included_from(FileId id, const Span& where) {
  File& f = files_.at(id);
  if (!f.included_from.valid()) f.included_from = where;
}

std::vector<fs::path> problem_search_path(std::span<const fs::path> flag_dirs) {
  std::vector<fs::path> out(flag_dirs.begin(), flag_dirs.end());
  if (const char* env = std::getenv(kProblemPathVariable)) {
    std::string_view s = env;
    while (!s.empty()) {
      const std::size_t colon = s.find(':');
      std::string_view entry = s.substr(0, colon);
      if (!entry.empty()) out.emplace_back(std::string(entry));
      if (colon == std::string_view::npos) break;
      s.remove_prefix(colon + 1);
    }
  }
  return out;
}

}  // namespace ppi::lang
