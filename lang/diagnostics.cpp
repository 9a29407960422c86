#include "lang/diagnostics.hpp"

#include <algorithm>
#include <cctype>

#include <fmt/format.h>

namespace ppi::lang {

std::string_view to_string(Severity s) {
  switch (s) {
    case Severity::error: return "error";
    case Severity::warning: return "warning";
    case Severity::note: return "note";
  }
  return "error";
}

std::vector<Note> include_notes(const SourceManager& sources, FileId file) {
  std::vector<Note> out;
  // A file is included at most once along any chain (cycles are rejected), so this terminates;
  // the bound guards against a corrupted table.
  for (std::size_t guard = 0; file < sources.size() && guard < sources.size(); ++guard) {
    const Span& from = sources.included_from(file);
    if (!from.valid()) break;
    out.push_back({from, fmt::format("'{}' included from here", sources.name(file))});
    file = from.file;
  }
  return out;
}

namespace {

std::string render_one(const SourceManager& sources, const Span& span, Severity severity, std::string_view message) {
  if (!span.valid() || span.file >= sources.size()) return fmt::format("{}: {}", to_string(severity), message);
  const SourcePos pos = sources.position(span);
  return render_diagnostic(pos, to_string(severity), message, sources.line(span.file, pos.line));
}

}  // namespace

std::string render(const SourceManager& sources, const Diagnostic& d) {
  // Without a place in a spec (a command-line setting, say) it reads like the CLI's other errors.
  const bool placed = d.span.valid() && d.span.file < sources.size();
  std::string out = (placed ? "" : "ppi: ") + render_one(sources, d.span, d.severity, d.message);
  for (const Note& n : d.notes) {
    out += '\n';
    out += render_one(sources, n.span, Severity::note, n.message);
  }
  return out;
}

std::string render(const SourceManager& sources, std::span<const Diagnostic> ds) {
  std::string out;
  for (const Diagnostic& d : ds) {
    out += render(sources, d);
    out += '\n';
  }
  return out;
}

std::size_t error_count(std::span<const Diagnostic> ds) {
  return static_cast<std::size_t>(
      std::count_if(ds.begin(), ds.end(), [](const Diagnostic& d) { return d.severity == Severity::error; }));
}

namespace {

const Diagnostic* first_error(const std::vector<Diagnostic>& ds) {
  for (const Diagnostic& d : ds)
    if (d.severity == Severity::error) return &d;
  return ds.empty() ? nullptr : &ds.front();
}

SourcePos first_pos(const SourceManager& sources, const std::vector<Diagnostic>& ds) {
  const Diagnostic* d = first_error(ds);
  return d ? sources.position(d->span) : SourcePos{};
}

std::string first_message(const std::vector<Diagnostic>& ds) {
  const Diagnostic* d = first_error(ds);
  return d ? d->message : std::string("invalid spec");
}

std::string_view first_line(const SourceManager& sources, const std::vector<Diagnostic>& ds) {
  const Diagnostic* d = first_error(ds);
  if (!d || !d->span.valid() || d->span.file >= sources.size()) return {};
  return sources.line(d->span.file, sources.position(d->span).line);
}

}  // namespace

SpecError::SpecError(const SourceManager& sources, std::vector<Diagnostic> diagnostics)
    : InputError(first_pos(sources, diagnostics), first_message(diagnostics), first_line(sources, diagnostics)),
      diagnostics_(std::move(diagnostics)),
      rendered_(render(sources, diagnostics_)) {
  if (!rendered_.empty() && rendered_.back() == '\n') rendered_.pop_back();
}

std::optional<std::string_view> closest_match(std::string_view word, std::span<const std::string_view> candidates) {
  auto lower = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  // Optimal string alignment distance (Damerau–Levenshtein without repeated edits of a substring).
  auto distance = [&](std::string_view a, std::string_view b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= n; ++i)
      for (std::size_t j = 1; j <= m; ++j) {
        const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
        d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
        if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return d[n][m];
  };
  if (word.empty() || word.size() > 64) return std::nullopt;
  const std::size_t limit = word.size() <= 4 ? 1 : word.size() <= 8 ? 2 : 3;
  std::optional<std::string_view> best;
  std::size_t best_d = limit + 1;
  for (std::string_view c : candidates) {
    if (c.size() > word.size() + limit || word.size() > c.size() + limit) continue;
    const std::size_t dist = distance(word, c);
    if (dist < best_d) {
      best_d = dist;
      best = c;
    }
  }
  return best;
}

}  // namespace ppi::lang
