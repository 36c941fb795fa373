#include "case_file.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <deque>
#include <mutex>
#include <unordered_map>

#include "screwprop/optimize/solver.hpp"

namespace screwprop {
using nlohmann::json;

namespace {
struct ColumnTable {
  std::mutex m;
  std::unordered_map<std::string, std::uint32_t> ids;
  std::deque<std::string> names;  // a deque: references stay valid while it grows
};
ColumnTable& columns() {
  static ColumnTable t;
  return t;
}

struct Invalid {
  std::string why;
};

const json& member(const json& j, const char* key, json::value_t type) {
  const auto it = j.find(key);
  if (it == j.end()) throw Invalid{fmt::format("missing key '{}'", key)};
  const bool number = type == json::value_t::number_float;
  if (number ? !it->is_number() : it->type() != type) throw Invalid{fmt::format("'{}' is not {}", key, json(type).type_name())};
  return *it;
}
std::string text(const json& j, const char* key) { return member(j, key, json::value_t::string).get<std::string>(); }

// A JSON string's content, escaped, without its quotes.
void put_raw(std::string& out, std::string_view s) {
  std::size_t plain = 0;  // the common case: nothing to escape, appended at once
  while (plain < s.size() && s[plain] != '"' && s[plain] != '\\' && static_cast<unsigned char>(s[plain]) >= 0x20) ++plain;
  out.append(s.data(), plain);
  s.remove_prefix(plain);
  for (const char ch : s) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) fmt::format_to(std::back_inserter(out), "\\u{:04x}", static_cast<int>(ch));
        else out += ch;
    }
  }
}
void put_string(std::string& out, std::string_view s) {
  out += '"';
  put_raw(out, s);
  out += '"';
}

// The label of an array element that names itself (a constraint, a sensitivity's parameter, a check).
std::optional<std::string> element_label(const json& e) {
  if (!e.is_object()) return std::nullopt;
  for (const char* k : {"name", "parameter"})
    if (const auto it = e.find(k); it != e.end() && it->is_string()) return it->get<std::string>();
  return std::nullopt;
}
}  // namespace

std::uint32_t output_column(std::string_view name) {
  ColumnTable& t = columns();
  std::lock_guard<std::mutex> g(t.m);
  const auto [it, added] = t.ids.try_emplace(std::string(name), static_cast<std::uint32_t>(t.names.size()));
  if (added) t.names.emplace_back(name);
  return it->second;
}

const std::string& output_column_name(std::uint32_t id) {
  ColumnTable& t = columns();
  std::lock_guard<std::mutex> g(t.m);
  return t.names.at(id);
}

void flatten_outputs(const json& j, std::vector<Cell>& cells, const std::string& prefix) {
  for (const auto& [key, v] : j.items()) {
    const std::string name = prefix + key;
    if (v.is_null()) continue;
    if (v.is_object()) {
      flatten_outputs(v, cells, name + ".");
    } else if (v.is_array()) {
      bool labelled = !v.empty();
      for (const auto& e : v) labelled = labelled && element_label(e).has_value();
      if (labelled) {
        for (const auto& e : v) {
          json rest = e;
          const std::string label = *element_label(e);
          rest.erase(e.contains("name") && e.at("name").is_string() ? "name" : "parameter");
          flatten_outputs(rest, cells, name + "." + label + ".");
        }
      } else {
        std::string joined;
        for (const auto& e : v) joined += (joined.empty() ? "" : ";") + (e.is_string() ? e.get<std::string>() : e.dump());
        cells.push_back({output_column(name), true, 0, std::move(joined)});
      }
    } else if (v.is_string()) {
      cells.push_back({output_column(name), true, 0, v.get<std::string>()});
    } else if (v.is_boolean()) {
      cells.push_back({output_column(name), false, v.get<bool>() ? 1.0 : 0.0, {}});
    } else {
      cells.push_back({output_column(name), false, v.get<double>(), {}});
    }
  }
}

const char* primary_output(std::string_view kind) {
  if (kind == "check") return "utilization";
  if (kind == "sweep") return "best_max_payload_kg";
  if (kind == "uncertainty") return "reliable_payload_kg";
  if (kind == "replay") return "payload_kg";
  return "max_payload_kg";
}

std::string CaseDescription::label() const {
  std::string out;
  for (std::size_t k = 0; k < sets.size(); ++k) (((out += k ? ";" : "") += sets[k].first) += '=') += sets[k].second;
  return out;
}
std::string CaseDescription::substrate_label() const { return fmt::format("{}", fmt::join(substrate_names, "+")); }
std::string CaseDescription::solver_name() const { return solver_value ? std::string(solver_info(*solver_value).name) : ""; }

void put_number(std::string& out, double x) {
  if (std::isfinite(x)) {
    char buf[40];
    out.append(buf, fmt::format_to(buf, FMT_COMPILE("{}"), x));
  } else if (!std::isnan(x)) {
    out += x > 0 ? "inf" : "-inf";
  }
}
void put_index(std::string& out, long long i) {
  const fmt::format_int f(i);
  out.append(f.data(), f.size());
}
void put_fixed6(std::string& out, double x) {
  char buf[400];  // a finite double in %.6f: at most 309 digits before the point
  out.append(buf, fmt::format_to_n(buf, sizeof buf, FMT_COMPILE("{:.6f}"), x).out);
}

void put_id(std::string& out, const BatchCase& c) { c.append_id(out); }

void append_case_record(std::string& out, const BatchCase& c, RecordParts& parts, std::string_view status, std::string_view outputs,
                        std::string_view error, double seconds) {
  if (parts.group != c.group) {
    // What every record of the group repeats: study, kind, file, substrates, solver.
    parts.group = c.group;
    std::string& mid = parts.middle;
    mid = "\",\"study\":";
    put_string(mid, c.study());
    mid += ",\"kind\":";
    put_string(mid, study_kind_name(c.kind()));
    mid += ",\"file\":";
    put_string(mid, c.file());
    mid += ",\"substrates\":[";
    const auto& substrates = c.substrates();
    for (std::size_t k = 0; k < substrates.size(); ++k) {
      if (k) mid += ',';
      put_string(mid, substrates[k]);
    }
    mid += "],\"solver\":";
    put_string(mid, c.solver() ? solver_info(*c.solver()).name : std::string_view());
    mid += ",\"overrides\":[";
  }
  out.reserve(out.size() + 256 + outputs.size() + error.size());
  out += "{\"index\":";
  put_index(out, c.index);
  out += ",\"id\":\"";
  put_id(out, c);  // hex digits and dashes: nothing to escape
  out += parts.middle;
  for (std::size_t k = 0; k < c.set_count(); ++k) {
    if (k) out += ',';
    out += '"';
    put_raw(out, c.key(k));
    out += '=';
    put_raw(out, c.value(k));
    out += '"';
  }
  out += "],\"status\":";
  put_string(out, status);
  out += ",\"outputs\":";
  out += outputs;
  out += ",\"error\":";
  if (error.empty()) out += "null";
  else put_string(out, error);
  if (!(std::isfinite(seconds) && seconds >= 0)) seconds = 0;
  if (seconds != parts.seconds) {
    parts.seconds = seconds;
    parts.seconds_text = ",\"seconds\":";
    put_number(parts.seconds_text, seconds);
    parts.seconds_text += "}\n";
  }
  out += parts.seconds_text;
}

std::string case_record_line(const BatchCase& c, std::string_view status, std::string_view outputs, std::string_view error,
                             double seconds) {
  std::string out;
  RecordParts parts;
  append_case_record(out, c, parts, status, outputs, error, seconds);
  return out;
}

std::string inputs_line(const InputFiles& files) {
  std::string out = "{\"inputs\":{";
  bool first = true;
  for (const auto& [file, hash] : files) {
    if (!first) out += ',';
    first = false;
    put_string(out, file);
    out += ':';
    put_string(out, hash);
  }
  return out + "}}\n";
}

namespace {
InputFiles read_inputs(const json& j) {
  InputFiles files;
  for (const auto& [file, hash] : member(j, "inputs", json::value_t::object).items()) {
    if (!hash.is_string()) throw Invalid{fmt::format("input hash of {} is not a string", file)};
    files[file] = hash.get<std::string>();
  }
  return files;
}
}  // namespace

CaseRecordCheck read_case_record(const std::string& line, const std::shared_ptr<const InputFiles>& inputs_before) {
  CaseRecordCheck out;
  json j;
  try {
    j = json::parse(line);
  } catch (const std::exception&) {
    return {std::nullopt, nullptr, false, false, "not JSON (truncated?)"};
  }
  try {
    if (!j.is_object()) throw Invalid{"not a JSON object"};
    if (j.size() == 1 && j.contains("inputs")) {
      out.inputs_line = true;
      out.inputs = std::make_shared<const InputFiles>(read_inputs(j));
      return out;
    }
    CaseRecord rec;
    CaseDescription& c = rec.description;
    Outcome& o = rec.outcome;
    const json& index = j.find("index") != j.end() ? j.at("index") : json();
    if (!index.is_number_integer() || index.get<long long>() < 0 || index.get<long long>() > 2'000'000'000)
      throw Invalid{"'index' is not a whole number >= 0"};
    c.index = o.index = index.get<int>();
    c.id_text = text(j, "id");
    const auto dash = c.id_text.rfind('-');
    if (dash == std::string::npos || dash == 0) throw Invalid{fmt::format("its id '{}' is not <slot>-<content>", c.id_text)};
    c.slot_text = c.id_text.substr(0, dash);
    if (c.slot_text.rfind(fmt::format("{:06d}-", c.index), 0) != 0) throw Invalid{fmt::format("its id '{}' is not of index {}", c.id_text, c.index)};
    c.study_name = text(j, "study");
    const std::string kind = text(j, "kind");
    bool known = false;
    for (const auto& choice : EnumTable<StudyKind>::choices)
      if (choice.name == kind) c.kind_value = choice.value, known = true;
    if (!known) throw Invalid{fmt::format("'kind' {} is not a study kind", kind)};
    c.file_name = text(j, "file");
    for (const auto& s : member(j, "substrates", json::value_t::array)) {
      if (!s.is_string()) throw Invalid{"'substrates' holds a non-string"};
      c.substrate_names.push_back(s.get<std::string>());
    }
    // "substrate" and "parameters" are of the earlier layout, which repeated what "substrates" and
    // "overrides" say: checked where present.
    if (j.contains("substrate") && c.substrate_label() != text(j, "substrate")) throw Invalid{"'substrate' does not join 'substrates'"};
    const std::string solver = text(j, "solver");
    if (!solver.empty()) {
      c.solver_value = parse_solver(solver);
      if (!c.solver_value) throw Invalid{fmt::format("'solver' {} is not a solver", solver)};
    }
    for (const auto& s : member(j, "overrides", json::value_t::array)) {
      if (!s.is_string()) throw Invalid{"'overrides' holds a non-string"};
      const std::string kv = s.get<std::string>();
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw Invalid{fmt::format("override '{}' is not key=value", kv)};
      c.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
    if (j.contains("parameters") && c.label() != text(j, "parameters")) throw Invalid{"'parameters' does not match 'overrides'"};
    o.status = text(j, "status");
    const json& outputs = member(j, "outputs", json::value_t::object);
    const auto err = j.find("error");
    if (err == j.end()) throw Invalid{"missing key 'error'"};
    if (!err->is_null() && !err->is_string()) throw Invalid{"'error' is neither null nor a string"};
    o.error = err->is_string() ? err->get<std::string>() : "";
    if (o.status == "error" && o.error.empty()) throw Invalid{"status 'error' without an error"};
    o.seconds = member(j, "seconds", json::value_t::number_float).get<double>();
    if (!(o.seconds >= 0)) throw Invalid{"'seconds' is negative"};
    // The files it read: its own "inputs" (the earlier layout), or those of the inputs line before it.
    out.own_inputs = j.contains("inputs");
    if (out.own_inputs) rec.input_files = std::make_shared<const InputFiles>(read_inputs(j));
    else if (inputs_before) rec.input_files = inputs_before;
    else throw Invalid{"missing key 'inputs', and no inputs line before it"};
    flatten_outputs(outputs, o.cells);
    out.record = std::move(rec);
  } catch (const Invalid& e) {
    out.problem = e.why;
  } catch (const std::exception& e) {
    out.problem = e.what();
  }
  return out;
}

}  // namespace screwprop
