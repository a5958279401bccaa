// Reading typed values out of a TOML table (toml++) for the caregiver's config and the
// simulator's scenarios: every problem is noted as "FILE:LINE:COLUMN: 'table.key' ..." with
// what is allowed, unknown keys are errors, and all problems are collected, not just the first.
// (toml++'s value_or would quietly give the default on a wrong type.)
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>
#include <opencv2/core/types.hpp>

namespace idog::devices {

class TableReader {
 public:
  TableReader(const toml::table& table, std::string where, std::string source,
              std::vector<std::string>& errors)
      : table_(table), where_(std::move(where)), source_(std::move(source)), errors_(errors) {}

  void Number(const std::string& key, double& out, double lo, double hi);
  void OptionalNumber(const std::string& key, std::optional<double>& out, double lo, double hi);
  void Integer(const std::string& key, int& out, int lo, int hi);
  void Unsigned(const std::string& key, std::uint64_t& out);
  void String(const std::string& key, std::string& out, const std::vector<std::string>& allowed);
  // A string that must not be empty (a device path, a file): `what` says what is allowed.
  void NonEmptyString(const std::string& key, std::string& out, const std::string& what);
  void Bool(const std::string& key, bool& out);
  // An array of at most `max_items` non-empty strings.
  void StringList(const std::string& key, std::vector<std::string>& out, std::size_t max_items);
  void Pair(const std::string& key, std::optional<cv::Point2d>& out, double lo, double hi);
  // A sub-table; null (and an error if present but not a table).
  const toml::table* Table(const std::string& key);
  void Require(const std::string& key);
  // Every key not read (nor named in `also_known`) is unknown.
  void RejectUnknown(const std::vector<std::string>& also_known = {});
  void Error(const toml::node& n, const std::string& key, const std::string& what);
  // A problem with this table's `key` found after reading it (a rule on its value): noted at
  // the key's line, or at the table's when the file does not set it.
  void Error(const std::string& key, const std::string& what);
  // A rule between keys of this table: `what` noted at the first of `keys` the file sets.
  void Error(std::initializer_list<const char*> keys, const std::string& what);
  bool Has(const std::string& key) const { return table_.contains(key); }
  const std::string& source() const { return source_; }
  std::vector<std::string>& errors() const { return errors_; }

 private:
  std::string Known() const;
  std::string Where(const toml::node& n) const;

  const toml::table& table_;
  std::string where_, source_;
  std::vector<std::string>& errors_;
  std::vector<std::string> seen_;
};

// A TOML syntax error said for the caregiver who wrote the file ("this key is already set
// above: keep one line for it"), from toml++'s description; "" when it is not one we know.
std::string SyntaxInWords(const std::string& toml_description);
// Parses TOML text; on a syntax error returns nullopt and notes "FILE:LINE:COLUMN: " and the
// error in words, with toml++'s own after it.
std::optional<toml::table> ParseToml(const std::string& text, const std::string& source,
                                     std::vector<std::string>& errors);

}  // namespace idog::devices
