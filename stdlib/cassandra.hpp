#pragma once
// Cassandra's .POMDP text format (as pomdp-solve and SARSOP accept it): reader and writer.
#include <iosfwd>
#include <string>
#include <string_view>

#include "runtime/pomdp.hpp"

namespace ppi {

/// Parses .POMDP text. `name` is the file name used in diagnostics. Every error is a
/// ppi::InputError rendered as `name:line:col: error: message` + source line + caret.
/// R(s,a,s',o) entries are reduced to R(s,a) by expectation over T and O; `values: cost`
/// negates them. Rows summing to 1 within 1e-5 are renormalised; others are errors.
Pomdp read_cassandra(std::string_view text, const std::string& name);

/// Reads a file; a missing or unreadable file is a ppi::UsageError.
Pomdp read_cassandra_file(const std::string& path);

/// Canonical .POMDP text that read_cassandra reads back to an identical model
/// (numbers printed with 17 significant digits).
void write_cassandra(std::ostream& out, const Pomdp& pomdp);
std::string to_cassandra(const Pomdp& pomdp);

}  // namespace ppi
