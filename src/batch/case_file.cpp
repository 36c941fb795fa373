#include "case_file.hpp"

#include <fmt/format.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace screwprop {
using nlohmann::json;

namespace {
// The output results.csv shows for each kind of study.
const char* primary_output(const std::string& kind) {
  if (kind == "check") return "utilization";
  if (kind == "sweep") return "best_max_payload_kg";
  if (kind == "uncertainty") return "reliable_payload_kg";
  if (kind == "replay") return "payload_kg";
  return "max_payload_kg";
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
}  // namespace

CaseFileCheck read_case_file(const std::filesystem::path& path) {
  CaseFileCheck out;
  std::ifstream f(path, std::ios::binary);
  if (!f) return {std::nullopt, "cannot be read"};
  std::stringstream s;
  s << f.rdbuf();
  json j;
  try {
    j = json::parse(s.str());
  } catch (const std::exception&) {
    return {std::nullopt, "not JSON (truncated?)"};
  }
  try {
    if (!j.is_object()) throw Invalid{"not a JSON object"};
    CaseRecord rec;
    ResultRow& r = rec.row;
    const json& index = j.find("index") != j.end() ? j.at("index") : json();
    if (!index.is_number_integer() || index.get<long long>() < 0 || index.get<long long>() > 2'000'000'000)
      throw Invalid{"'index' is not a whole number >= 0"};
    r.index = index.get<int>();
    r.id = text(j, "id");
    if (r.id != path.stem().string()) throw Invalid{fmt::format("its id '{}' is not its file name", r.id)};
    r.study = text(j, "study");
    r.kind = text(j, "kind");
    if (r.kind != "check" && r.kind != "payload" && r.kind != "sweep" && r.kind != "optimize" && r.kind != "replay" && r.kind != "uncertainty")
      throw Invalid{fmt::format("'kind' {} is not a study kind", r.kind)};
    r.file = text(j, "file");
    r.substrate = text(j, "substrate");
    r.solver = text(j, "solver");
    r.parameters = text(j, "parameters");
    r.status = text(j, "status");
    const json& outputs = member(j, "outputs", json::value_t::object);
    const auto err = j.find("error");
    if (err == j.end()) throw Invalid{"missing key 'error'"};
    if (!err->is_null() && !err->is_string()) throw Invalid{"'error' is neither null nor a string"};
    r.error = err->is_string() ? err->get<std::string>() : "";
    if (r.status == "error" && r.error.empty()) throw Invalid{"status 'error' without an error"};
    r.seconds = member(j, "seconds", json::value_t::number_float).get<double>();
    if (!(r.seconds >= 0)) throw Invalid{"'seconds' is negative"};
    if (j.contains("inputs"))  // absent in the case files of screwprop before content-addressed ids
      for (const auto& [file, hash] : member(j, "inputs", json::value_t::object).items()) {
        if (!hash.is_string()) throw Invalid{fmt::format("input hash of {} is not a string", file)};
        rec.input_files[file] = hash.get<std::string>();
      }
    r.primary_output = primary_output(r.kind);
    const auto primary = outputs.find(r.primary_output);
    r.primary_value = primary != outputs.end() && !primary->is_null() ? primary->dump() : "";
    r.outputs = outputs.dump();
    out.record = std::move(rec);
  } catch (const Invalid& e) {
    out.problem = e.why;
  } catch (const std::exception& e) {
    out.problem = e.what();
  }
  return out;
}

}  // namespace screwprop
