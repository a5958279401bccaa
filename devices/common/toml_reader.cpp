#include "devices/common/toml_reader.hpp"

#include <algorithm>
#include <sstream>

namespace idog::devices {

std::string TableReader::Where(const toml::node& n) const {
  return source_ + ":" + std::to_string(n.source().begin.line) + ":" +
         std::to_string(n.source().begin.column) + ": ";
}

void TableReader::Error(const toml::node& n, const std::string& key, const std::string& what) {
  const std::string name = where_.empty() ? key : where_ + "." + key;
  errors_.push_back(Where(n) + "'" + name + "' " + what);
}

void TableReader::Error(const std::string& key, const std::string& what) {
  const toml::node* n = table_.get(key);
  Error(n ? *n : static_cast<const toml::node&>(table_), key, what);
}

void TableReader::Error(std::initializer_list<const char*> keys, const std::string& what) {
  for (const char* key : keys) {
    if (const toml::node* n = table_.get(key)) {
      errors_.push_back(Where(*n) + what);
      return;
    }
  }
  errors_.push_back(Where(table_) + what);
}

void TableReader::Number(const std::string& key, double& out, double lo, double hi) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return;
  std::optional<double> v;
  if (const auto* f = n->as_floating_point()) v = f->get();
  if (const auto* i = n->as_integer()) v = static_cast<double>(i->get());
  if (!v) return Error(*n, key, "must be a number");
  if (!(*v >= lo && *v <= hi)) {
    std::ostringstream os;
    os << "is " << *v << "; allowed: " << lo << " to " << hi;
    return Error(*n, key, os.str());
  }
  out = *v;
}

void TableReader::OptionalNumber(const std::string& key, std::optional<double>& out, double lo,
                                 double hi) {
  if (!table_.get(key)) {
    seen_.push_back(key);
    return;
  }
  double v = 0;
  const std::size_t before = errors_.size();
  Number(key, v, lo, hi);
  if (errors_.size() == before) out = v;
}

void TableReader::Integer(const std::string& key, int& out, int lo, int hi) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return;
  const auto* i = n->as_integer();
  if (!i) return Error(*n, key, "must be a whole number");
  if (i->get() < lo || i->get() > hi) {
    return Error(*n, key,
                 "is " + std::to_string(i->get()) + "; allowed: " + std::to_string(lo) + " to " +
                     std::to_string(hi));
  }
  out = static_cast<int>(i->get());
}

void TableReader::Unsigned(const std::string& key, std::uint64_t& out) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return;
  const auto* i = n->as_integer();
  if (!i || i->get() < 0) return Error(*n, key, "must be a whole number, 0 or more");
  out = static_cast<std::uint64_t>(i->get());
}

void TableReader::String(const std::string& key, std::string& out,
                         const std::vector<std::string>& allowed) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return;
  const auto* s = n->as_string();
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
  if (!list.empty()) list += "\"";
  if (!s) return Error(*n, key, allowed.empty() ? "must be a string" : "must be one of " + list);
  // No name or path holds a NUL: the C calls that take them would silently cut it there.
  if (s->get().find('\0') != std::string::npos) {
    return Error(*n, key, "holds a NUL character (\\u0000); remove it");
  }
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end()) {
    return Error(*n, key, "is \"" + s->get() + "\"; allowed: " + list);
  }
  out = s->get();
}

void TableReader::StringList(const std::string& key, std::vector<std::string>& out,
                             std::size_t max_items) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return;
  const auto* a = n->as_array();
  const std::string what = "must be a list of at most " + std::to_string(max_items) +
                           " texts, such as [\"idog.local\", \"192.168.1.20\"]";
  if (!a || a->size() > max_items) return Error(*n, key, what);
  std::vector<std::string> items;
  for (const toml::node& item : *a) {
    const auto* s = item.as_string();
    if (!s || s->get().empty() || s->get().find('\0') != std::string::npos) {
      return Error(item, key, what);
    }
    items.push_back(s->get());
  }
  out = std::move(items);
}

void TableReader::NonEmptyString(const std::string& key, std::string& out,
                                 const std::string& what) {
  const std::size_t before = errors_.size();
  std::string v = out;
  String(key, v, {});
  if (!table_.get(key)) return;  // Absent: the default stands (Require says if it may not).
  if (errors_.size() != before) return;
  if (v.empty()) return Error(*table_.get(key), key, "is empty; allowed: " + what);
  out = v;
}

void TableReader::Bool(const std::string& key, bool& out) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return;
  const auto* b = n->as_boolean();
  if (!b) return Error(*n, key, "must be true or false");
  out = b->get();
}

void TableReader::Pair(const std::string& key, std::optional<cv::Point2d>& out, double lo,
                       double hi) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return;
  const auto* a = n->as_array();
  if (!a || a->size() != 2) return Error(*n, key, "must be a pair of numbers, like [0.4, 0.6]");
  double v[2];
  for (std::size_t i = 0; i < 2; ++i) {
    const auto d = (*a)[i].value<double>();
    if (!d || !(*d >= lo && *d <= hi)) {
      std::ostringstream os;
      os << "must hold numbers from " << lo << " to " << hi;
      return Error(*n, key, os.str());
    }
    v[i] = *d;
  }
  out = cv::Point2d(v[0], v[1]);
}

const toml::table* TableReader::Table(const std::string& key) {
  seen_.push_back(key);
  const toml::node* n = table_.get(key);
  if (!n) return nullptr;
  if (!n->is_table()) {
    Error(*n, key, "must be a table, [" + (where_.empty() ? key : where_ + "." + key) + "]");
    return nullptr;
  }
  return n->as_table();
}

void TableReader::Require(const std::string& key) {
  if (!table_.get(key)) {
    errors_.push_back(Where(table_) + (where_.empty() ? "the file" : "[" + where_ + "]") +
                      " needs '" + key + "'");
  }
}

std::string TableReader::Known() const {
  std::string s;
  for (const auto& k : seen_) s += (s.empty() ? "" : ", ") + k;
  return s;
}

void TableReader::RejectUnknown(const std::vector<std::string>& also_known) {
  for (const auto& [k, v] : table_) {
    const std::string key(k.str());
    if (std::find(seen_.begin(), seen_.end(), key) != seen_.end() ||
        std::find(also_known.begin(), also_known.end(), key) != also_known.end()) {
      continue;
    }
    std::string known = Known();
    for (const auto& a : also_known) known += (known.empty() ? "" : ", ") + a;
    Error(v, key, "is not a known key" + (known.empty() ? std::string() : "; known: " + known));
  }
}

std::string SyntaxInWords(const std::string& d) {
  const auto has = [&](const char* w) { return d.find(w) != std::string::npos; };
  if (has("could not determine value type") || has("expected value"))
    return "a value must be a number, true or false, a list in [ ], or text in double quotes "
           "(voice = \"en\")";
  if (has("cannot redefine existing table") || has("cannot redefine existing array"))
    return "this section is already in the file: put all its keys under one heading";
  if (has("cannot redefine existing"))
    return "this key is already set above: keep one line for it";
  if (has("table header") && has("expected ']'"))
    return "a section's name ends with ']' on the same line, as in [audio]";
  if (has("expected a comment or whitespace"))
    return "only a note (# ...) may follow a value on its line; put each key = value on a line "
           "of its own";
  if (has("unterminated") || has("parsing string"))
    return "the text in quotes has no closing quote on its line, or holds a character that "
           "must be written with a backslash (\\\\ for \\, \\\" for \")";
  if (has("bare key") || has("expected key") || has("expected '='") || has("key-value"))
    return "each line is a key = value, a [section] or a note (# ...); a key is letters, digits, "
           "'_' and '-'";
  return "";
}

std::optional<toml::table> ParseToml(const std::string& text, const std::string& source,
                                     std::vector<std::string>& errors) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const std::string said(e.description());
    const std::string words = SyntaxInWords(said);
    errors.push_back(source + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": " +
                     (words.empty() ? said : words + " (TOML: " + said + ")"));
    return std::nullopt;
  }
}

}  // namespace idog::devices
