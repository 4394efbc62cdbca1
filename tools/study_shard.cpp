// Shards of a study and their merge. Contract in tools/study_shard.hpp.
#include "tools/study_shard.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <nlohmann/json.hpp>

#include "io/method_hash.hpp"
#include "runtime/files.hpp"

namespace cefc::tools {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string slice(const json& meta) {
  return std::to_string(meta.value("shard", 0)) + "/" + std::to_string(meta.value("shards", 0));
}

json read_shard_json(const fs::path& dir) {
  const fs::path f = dir / "shard.json";
  std::ifstream in(f);
  if (!in) {
    throw std::invalid_argument(dir.string() + ": no shard.json (not the --out of a `cefc study --shard K/N`)");
  }
  try {
    json j = json::parse(in);
    for (const char* k : {"study", "shard", "shards", "runs_total", "header", "runs"}) {
      if (!j.contains(k)) throw std::invalid_argument(std::string("no \"") + k + "\"");
    }
    return j;
  } catch (const std::exception& e) {
    throw std::invalid_argument(f.string() + ": not a shard description (" + e.what() + ")");
  }
}

// One shard directory as the merge sees it.
struct Shard {
  fs::path dir;
  json meta;
  std::map<std::string, std::string> rows;  // run key -> its runs.csv line
};

// The shard's finished rows (a torn last line is not a run); each must be of the shard.
void read_rows(Shard& s) {
  const fs::path csv = s.dir / "runs.csv";
  std::set<std::string> mine;
  for (const auto& r : s.meta["runs"]) mine.insert(r.at(1).get<std::string>());
  s.rows = read_runs_csv(csv, s.meta["header"].get<std::string>(),
                         "its header is not the one shard.json's \"header\" names")
               .rows;
  for (const auto& row : s.rows) {
    if (!mine.count(row.first)) {
      throw std::invalid_argument(csv.string() + ": run \"" + row.first + "\" is not in its shard " + slice(s.meta) +
                                  " (shard.json \"runs\")");
    }
  }
}

// Every shard of one study and one split (the same "study" and "shards" as the first).
void check_same_split(const Shard& s, const Shard& first) {
  if (s.meta["study"] != first.meta["study"]) {
    throw std::invalid_argument(s.dir.string() + " is a shard of another study than " + first.dir.string() +
                                " (shard.json \"study\": " + s.meta["study"].get<std::string>() + " and " +
                                first.meta["study"].get<std::string>() + ")");
  }
  if (s.meta["shards"] != first.meta["shards"]) {
    throw std::invalid_argument(s.dir.string() + " is shard " + slice(s.meta) + " but " + first.dir.string() +
                                " is " + slice(first.meta) + " (shard.json \"shards\": " + s.meta["shards"].dump() +
                                " and " + first.meta["shards"].dump() + "): the shards of one split have one N");
  }
}

// One study, one split, each slice once, no run twice, all N present.
void check_shards(const std::vector<Shard>& shards) {
  const Shard& first = shards.front();
  std::map<std::size_t, const Shard*> by_slice;
  std::map<std::string, const Shard*> by_key;
  for (const Shard& s : shards) {
    check_same_split(s, first);
    const auto k = s.meta["shard"].get<std::size_t>();
    if (const auto it = by_slice.find(k); it != by_slice.end()) {
      throw std::invalid_argument("overlapping shards: " + it->second->dir.string() + " and " + s.dir.string() +
                                  " are both shard " + slice(s.meta) + " (shard.json \"shard\")");
    }
    by_slice[k] = &s;
    for (const auto& r : s.meta["runs"]) {
      const std::string key = r.at(1).get<std::string>();
      if (const auto it = by_key.find(key); it != by_key.end()) {
        throw std::invalid_argument("overlapping shards: run \"" + key + "\" is in " + it->second->dir.string() +
                                    " and " + s.dir.string() + " (shard.json \"runs\")");
      }
      by_key[key] = &s;
    }
  }
  const auto n = first.meta["shards"].get<std::size_t>();
  for (std::size_t k = 1; k <= n; ++k) {
    if (!by_slice.count(k)) {
      throw std::invalid_argument("shard " + std::to_string(k) + "/" + std::to_string(n) +
                                  " is missing (no directory's shard.json has \"shard\": " + std::to_string(k) +
                                  "; give all " + std::to_string(n) + " shard directories)");
    }
  }
  if (by_key.size() != first.meta["runs_total"].get<std::size_t>()) {
    throw std::invalid_argument("the shards hold " + std::to_string(by_key.size()) + " runs, their study " +
                                first.meta["runs_total"].dump() + " (shard.json \"runs_total\")");
  }
}

// The study the shards are of: `file`, else the one the first shard.json names; its
// fingerprint must be theirs.
StudySpec shards_study(const Shard& first, fs::path& file) {
  if (file.empty()) {
    if (!first.meta.contains("study_file")) {
      throw std::invalid_argument((first.dir / "shard.json").string() +
                                  ": no \"study_file\": give the study with --study STUDY.yaml");
    }
    file = first.meta["study_file"].get<std::string>();
  }
  StudySpec spec;
  try {
    spec = load_study(file);
  } catch (const std::exception& e) {
    throw std::invalid_argument("the study of the shards, " + file.string() + " (shard.json \"study_file\" of " +
                                first.dir.string() + ", or --study): " + e.what());
  }
  const std::string fp = study_fingerprint(spec, expand(spec));
  if (fp != first.meta["study"].get<std::string>()) {
    throw std::invalid_argument(file.string() + " is not the study of the shards (its fingerprint " + fp +
                                ", shard.json \"study\" of " + first.dir.string() + ": " +
                                first.meta["study"].get<std::string>() +
                                "): the study file or a base file changed since the shards ran");
  }
  return spec;
}

// A distributed study's per-run directories: hard links where the file system allows.
void bring_runs(const std::vector<Shard>& shards, const fs::path& out) {
  for (const Shard& s : shards) {
    if (!fs::is_directory(s.dir / "runs")) continue;
    fs::create_directories(out / "runs");
    for (const auto& e : fs::directory_iterator(s.dir / "runs")) {
      const fs::path to = out / "runs" / e.path().filename();
      std::error_code ec;
      fs::remove_all(to, ec);
      const auto rec = fs::copy_options::recursive;
      fs::copy(e.path(), to, rec | fs::copy_options::create_hard_links, ec);
      if (ec) {
        fs::remove_all(to, ec);
        fs::copy(e.path(), to, rec);
      }
    }
  }
}

// The shards' rows in the study's order (their "runs" indices); the runs no row has.
std::string merged_rows(const std::vector<Shard>& shards, MergeSummary& sum) {
  std::map<std::size_t, std::pair<std::string, const Shard*>> order;  // index -> key, shard
  for (const Shard& s : shards) {
    for (const auto& r : s.meta["runs"]) order[r.at(0).get<std::size_t>()] = {r.at(1).get<std::string>(), &s};
  }
  sum.total = order.size();
  std::string text = shards.front().meta["header"].get<std::string>() + "\n";
  for (const auto& [index, at] : order) {
    const auto it = at.second->rows.find(at.first);
    if (it == at.second->rows.end()) {
      sum.missing.push_back(at.first);
      continue;
    }
    text += it->second + "\n";
    ++sum.rows;
  }
  return text;
}

}  // namespace

StudyShard parse_shard(const std::string& text) {
  const auto bad = [&text] {
    return std::invalid_argument("--shard " + text + " (expected K/N, integers with 1 <= K <= N, e.g. 2/4)");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw bad();
  StudyShard s;
  const char* b = text.data();
  const char* e = b + text.size();
  const auto k = std::from_chars(b, b + slash, s.k);
  const auto n = std::from_chars(b + slash + 1, e, s.n);
  if (k.ec != std::errc() || k.ptr != b + slash || n.ec != std::errc() || n.ptr != e) throw bad();
  if (s.k < 1 || s.n < 1 || s.k > s.n || s.n > kMaxStudyRuns) throw bad();
  s.given = true;
  return s;
}

std::string study_fingerprint(const StudySpec& spec, const std::vector<StudyRun>& runs) {
  std::map<fs::path, std::string> base_hash;
  for (const auto& [path, text] : spec.texts) base_hash[path] = io::hash_hex(io::hash_text(text));
  std::string fields;  // each field followed by a 0 byte
  const auto add = [&fields](const std::string& f) {
    fields += f;
    fields.push_back('\0');
  };
  add(csv_header_line(spec));
  for (const StudyRun& r : runs) {
    add(r.key);
    for (const std::string& s : r.sets) add(s);
    const auto it = base_hash.find(r.base);
    add(it == base_hash.end() ? r.base.string() : it->second);
    add(r.chain ? "chain" : "");
  }
  return io::hash_hex(io::hash_text(fields));
}

void prepare_shard_dir(const fs::path& dir, const StudyShard& shard, const fs::path& study_file,
                       const StudySpec& spec, const std::vector<StudyRun>& runs) {
  const std::string fingerprint = study_fingerprint(spec, runs);
  const std::string want = std::to_string(shard.k) + "/" + std::to_string(shard.n);
  if (fs::exists(dir / "shard.json")) {
    const json j = read_shard_json(dir);
    if (j["study"] != fingerprint) {
      throw std::invalid_argument(dir.string() + " holds a shard of another study (shard.json \"study\": " +
                                  j["study"].get<std::string>() + ", this one " + fingerprint +
                                  "): use another --out");
    }
    if (slice(j) != want) {
      throw std::invalid_argument(dir.string() + " holds shard " + slice(j) + " of this study, not " + want +
                                  " (shard.json \"shard\", \"shards\"): use another --out");
    }
  } else if (fs::exists(dir / "runs.csv")) {
    throw std::invalid_argument(dir.string() + "/runs.csv holds a whole study's runs (no shard.json): a shard " +
                                "needs a directory of its own");
  }
  json list = json::array();
  for (const StudyRun& r : runs) {
    if (shard.holds(r.index)) list.push_back(json::array({r.index, r.key}));
  }
  const json j = {{"study", fingerprint},       {"study_file", fs::absolute(study_file).lexically_normal().string()},
                  {"shard", shard.k},           {"shards", shard.n},
                  {"runs_total", runs.size()}, {"header", csv_header_line(spec)},
                  {"runs", std::move(list)}};
  runtime::write_file_atomic(dir / "shard.json", j.dump(1) + "\n");
}

void refuse_shard_dir(const fs::path& dir) {
  if (!fs::exists(dir / "shard.json")) return;
  const json j = read_shard_json(dir);
  throw std::invalid_argument(dir.string() + " holds shard " + slice(j) + " of a study (shard.json): run it with " +
                              "--shard " + slice(j) + ", or merge the shards with `cefc study merge`");
}

MergeSummary merge_shards(const fs::path& out, const std::vector<fs::path>& dirs, const fs::path& study_file) {
  if (dirs.empty()) throw std::invalid_argument("study merge: no shard directories");
  if (fs::exists(out / "shard.json")) {
    throw std::invalid_argument("study merge: --out " + out.string() + " holds a shard (shard.json): " +
                                "the whole study needs a directory of its own");
  }
  std::vector<Shard> shards;
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::exists(out) && fs::equivalent(out, d, ec)) {
      throw std::invalid_argument("study merge: --out " + out.string() + " is one of the shards");
    }
    Shard s{d, read_shard_json(d), {}};
    read_rows(s);
    shards.push_back(std::move(s));
  }
  check_shards(shards);
  MergeSummary sum;
  sum.shards = shards.size();
  sum.study_file = study_file;
  sum.spec = shards_study(shards.front(), sum.study_file);
  const std::string text = merged_rows(shards, sum);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error("cannot create " + out.string() + ": " + ec.message());
  runtime::write_file_atomic(out / "runs.csv", text);
  write_study_json(out, sum.spec);
  bring_runs(shards, out);
  return sum;
}

}  // namespace cefc::tools
