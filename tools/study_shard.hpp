// A study across machines: shards and their merge.
//
// `cefc study STUDY --shard K/N --out DIR` runs the K-th of N slices of the study's runs
// (1 <= K <= N): the run of index i (its place in expand()'s order, which depends on the
// study file only) is in shard i mod N + 1, so every run is in exactly one shard and
// the slices are balanced across cases and grid values. DIR/runs.csv holds the shard's
// rows only, and DIR/shard.json says which study and slice they are:
//   {"study": FINGERPRINT, "study_file": the study file's absolute path,
//    "shard": K, "shards": N, "runs_total": T,
//    "header": runs.csv's header line, "runs": [[index, key], ...]}   (the shard's runs)
// The fingerprint is io::hash_text (the first 8 bytes of SHA-256, as 16 hex digits) of
// runs.csv's header and, per run in order, its key, overrides and base file's text (each
// field ended by a 0 byte): the same study file and bases on another machine (in another
// folder) give the same fingerprint; another grid, case or base does not. Resume works per shard: DIR already holding the same study's shard K/N
// skips its finished runs; DIR holding another study's shard, another slice, or a
// whole study's runs.csv is refused.
//
// `cefc study merge --out OUT [--study STUDY] SHARD_DIR...` checks the shards (every one
// a shard of the same study, with the same N, each slice once, no run in two of them,
// all N present) and the study file (STUDY, by default the one shard.json names; its
// fingerprint must be the shards'), then writes OUT/runs.csv: the header and every
// shard's rows in the study's order (a run missing from its shard, one that failed or
// has not run, is reported, not invented), OUT/study.json, and the per-run directories
// of a distributed study (runs/<hash>/, hard links, else copies). The caller then makes
// the figures and report.md from OUT as after a study: the merge of a finished split is
// the whole study, row for row (but wall_ms, a run's own wall time).
// Errors: std::invalid_argument naming the directory, the shard.json field and what
// differs; nothing is written then.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/study.hpp"

namespace cefc::tools {

/// "K/N" with 1 <= K <= N (N <= kMaxStudyRuns). Throws std::invalid_argument.
StudyShard parse_shard(const std::string& text);

/// The study's fingerprint (file comment).
std::string study_fingerprint(const StudySpec& spec, const std::vector<StudyRun>& runs);

/// Before a shard runs in `dir`: refuses a directory that holds another study's shard,
/// another slice of this one, or a whole study's runs.csv; then writes dir/shard.json.
/// `runs` are the whole study's, in order; `study_file` is the study's file.
void prepare_shard_dir(const std::filesystem::path& dir, const StudyShard& shard,
                       const std::filesystem::path& study_file, const StudySpec& spec,
                       const std::vector<StudyRun>& runs);
/// Before a whole (unsharded) study runs in `dir`: refuses a shard's directory.
void refuse_shard_dir(const std::filesystem::path& dir);

struct MergeSummary {
  std::size_t shards = 0, total = 0, rows = 0;
  std::vector<std::string> missing;  ///< keys of runs no shard has a row for
  std::filesystem::path study_file;  ///< the study the shards are of
  StudySpec spec;                    ///< loaded from study_file (for the report)
};

/// The merge (file comment). `study_file`: empty for the one the shards' shard.json
/// names. Throws std::invalid_argument (bad shards or study, nothing written) or
/// std::runtime_error (cannot write).
MergeSummary merge_shards(const std::filesystem::path& out, const std::vector<std::filesystem::path>& dirs,
                          const std::filesystem::path& study_file = {});

}  // namespace cefc::tools
