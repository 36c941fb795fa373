// Content-addressed cases: a case's id hashes the content of every file it reads and every setting that
// changes its result, so a resumed batch can tell a finished case from one whose inputs have changed since.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "screwprop/batch/manifest.hpp"
#include "screwprop/config/errors.hpp"
#include "screwprop/config/problem_file.hpp"
#include "screwprop/config/replay_file.hpp"
#include "screwprop/optimize/solver.hpp"
#include "screwprop/version.hpp"

namespace screwprop {
namespace fs = std::filesystem;

namespace {
std::string file_hash(const std::string& path, const std::string& manifest) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(manifest, "", 0, fmt::format("cannot read {}, an input of the batch", path));
  std::stringstream s;
  s << f.rdbuf();
  return fmt::format("{:016x}", fnv1a(s.str()));
}

// Every setting of the uncertainty block, in full precision.
std::string uncertainty_text(const UncertaintySpec& u) {
  std::string out = fmt::format("samples={};seed={};reliability={:.17g}", u.samples, u.seed, u.reliability);
  for (const auto& [key, d] : u.distributions)
    out += fmt::format(";{}:{}:{:.17g}:{:.17g}", key, static_cast<int>(d.shape), d.cv, d.sd);
  // Settings added later, written only when not at their defaults, so that a default block keeps its case ids.
  if (u.sampling != Sampling::monte_carlo) out += ";sampling=lhs";
  if (!u.sobol) out += ";sobol=false";
  return out;
}
}  // namespace

namespace {
// The files behind one problem or replay file: a replay reads all of them; a problem case reads the problem
// file and the files of its own substrates (a change to another substrate's file does not change its result).
struct FileInputs {
  std::vector<std::string> all;
  std::map<std::string, std::string> substrate_files;  ///< substrate name -> its file
};

FileInputs file_inputs(const CaseGroup& g, ParsedProblems& problems, std::map<std::string, std::string>& hashes) {
  FileInputs in;
  if (g.kind == StudyKind::replay) {
    in.all = load_replay(g.file).sources;
    return in;
  }
  auto it = problems.find(g.file);
  if (it == problems.end()) it = problems.emplace(g.file, std::make_shared<const Problem>(load_problem(g.file))).first;
  const Problem& p = *it->second;
  in.all = p.sources;
  for (std::size_t k = 0; k < p.substrates.size() && k + 1 < p.sources.size(); ++k) in.substrate_files[p.substrates[k].name] = p.sources[k + 1];
  // The hashes of the text this parse read: a run that takes the parse (the batch's problem cache) then
  // computes exactly the content its case ids name.
  if (p.source_fnv1a.size() == p.sources.size())
    for (std::size_t k = 0; k < p.sources.size(); ++k) hashes.try_emplace(p.sources[k], fmt::format("{:016x}", p.source_fnv1a[k]));
  return in;
}
}  // namespace

void address_cases(Manifest& m) {
  std::map<std::string, std::string> hashes;  // path -> fnv1a of its content
  std::map<std::string, FileInputs> inputs;   // case file -> the files behind it
  struct SharedInputs {
    std::shared_ptr<const std::vector<std::pair<std::string, std::string>>> list;
    std::string hashes;  // "|<hash>|<hash>", as the id hashes them
  };
  std::map<std::string, SharedInputs> lists;  // by file and substrates
  // Per group, the hash of the id's text up to the parameter set, and the text after it.
  struct Parts {
    std::uint64_t before = 0;
    std::string after;
  };
  std::map<const CaseGroup*, Parts> parts;
  const std::string prefix = fmt::format("screwprop {} {}|", kVersion, kGitRevision);
  for (const auto& gp : m.groups) {
    CaseGroup& g = *gp;
    auto it = inputs.find(g.file);
    if (it == inputs.end()) {
      try {
        it = inputs.emplace(g.file, file_inputs(g, m.problems, hashes)).first;
      } catch (const ConfigError& e) {
        throw ConfigError(m.path, "studies." + g.study, 0, e.what());
      }
    }
    // The files of a case and their hashes, once per (file, substrates): shared by its cases.
    std::string files_key = g.file;
    for (const auto& sub : g.substrates) (files_key += '\n') += sub;
    if (g.kind == StudyKind::replay) files_key += "\nreplay";
    auto shared = lists.find(files_key);
    if (shared == lists.end()) {
      std::vector<std::string> files = it->second.all;
      if (g.kind != StudyKind::replay) {
        files = {g.file};
        for (const auto& sub : g.substrates) {
          const auto f = it->second.substrate_files.find(sub);
          if (f == it->second.substrate_files.end()) throw ConfigError(m.path, "studies." + g.study + ".substrates", 0, fmt::format("{} lists no substrate '{}'", g.file, sub));
          files.push_back(f->second);
        }
      }
      std::vector<std::pair<std::string, std::string>> list;
      std::string hashes_text;
      for (const auto& f : files) {
        auto h = hashes.find(f);
        if (h == hashes.end()) h = hashes.emplace(f, file_hash(f, m.path)).first;
        list.emplace_back(f, h->second);
        hashes_text += "|" + h->second;
      }
      shared = lists.emplace(files_key, SharedInputs{std::make_shared<const std::vector<std::pair<std::string, std::string>>>(std::move(list)),
                                                     std::move(hashes_text)}).first;
    }
    g.input_files = shared->second.list;
    // "<prefix><kind>|<hash>...|substrates|solver|all_terrain|k=v;k=v|x|y[|uncertainty]"
    std::string text = prefix;
    text += study_kind_name(g.kind);
    text += shared->second.hashes;
    text += '|';
    for (std::size_t k = 0; k < g.substrates.size(); ++k) (text += k ? "+" : "") += g.substrates[k];
    (text += '|') += g.solver ? std::string(solver_info(*g.solver).name) : "";
    text += g.all_terrain ? "|true|" : "|false|";
    Parts p;
    p.before = fnv1a_extend(kFnv1aOffset, text);
    p.after = "|" + g.sweep_x + "|" + g.sweep_y;
    if (g.kind == StudyKind::uncertainty) p.after += "|" + uncertainty_text(g.uncertainty);
    if (g.kind == StudyKind::tradeoff) p.after += "|" + g.tradeoff.text();
    parts.emplace(&g, std::move(p));
  }
  const CaseGroup* last = nullptr;
  const Parts* part = nullptr;
  for (auto& c : m.cases) {
    if (c.group != last) part = &parts.at(last = c.group);
    std::uint64_t h = part->before;
    for (std::size_t k = 0; k < c.set_count(); ++k) {
      if (k) h = fnv1a_extend(h, ";");
      h = fnv1a_extend(fnv1a_extend(fnv1a_extend(h, c.key(k)), "="), c.value(k));
    }
    c.content_hash = fnv1a_extend(h, part->after);
  }
}

std::string manifest_digest(const Manifest& m) {
  std::uint64_t h = fnv1a_extend(kFnv1aOffset, m.name);
  std::string id;
  for (const auto& c : m.cases) {
    id.clear();
    c.append_id(id);
    h = fnv1a_extend(fnv1a_extend(h, "|"), id);
  }
  return fmt::format("{:016x}", h);
}

Manifest prepare_manifest(const std::string& path, const ManifestLimits& limits) {
  Manifest m = load_manifest(path, limits);
  validate_manifest(m, limits, &m.problems);
  address_cases(m);
  return m;
}

}  // namespace screwprop
