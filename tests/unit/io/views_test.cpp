// The run's views alone: the MCAP writer's records where the specification puts them
// (offsets, lengths, CRCs recomputed here), log times that go back refused, the
// Foxglove schemas' shape, run.mcap's message counts, report.html's frames (the stride,
// the last step always) and its converged/why sentence.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "io/foxglove_schemas.hpp"
#include "io/mcap_writer.hpp"
#include "io/report_html.hpp"
#include "io/run_mcap.hpp"

namespace cefc::io {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}
std::uint64_t le(const std::string& b, size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<size_t>(i)]);
  return v;
}
std::uint32_t crc(const std::string& b, size_t from, size_t to) {
  return static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(b.data() + from), static_cast<uInt>(to - from)));
}

TEST(Mcap, RecordsAreWhereTheSummarySaysWithTheirCrcs) {
  const fs::path file = fs::temp_directory_path() / "cefc_views_test.mcap";
  {
    McapWriter::Options o;
    o.compression = McapWriter::Compression::kNone;
    o.chunk_bytes = 200;  // several chunks
    McapWriter w(file, o);
    const auto s = w.add_schema("s", "jsonschema", "{}");
    const auto a = w.add_channel(s, "/a", "json");
    const auto b = w.add_channel(s, "/b", "json");
    for (int k = 0; k < 20; ++k) w.write(k % 3 ? a : b, 1000u * static_cast<unsigned>(k), "{\"k\":" + std::to_string(k) + "}");
    EXPECT_THROW(w.write(a, 0, "{}"), std::invalid_argument);  // log time going back
    w.add_metadata("m", {{"key", "value"}});
    w.close();
  }
  const std::string f = slurp(file);
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_GT(f.size(), 100u);
  EXPECT_EQ(f.substr(0, 8), magic);
  EXPECT_EQ(f.substr(f.size() - 8), magic);
  // Footer: opcode 2, length 20, summary_start, summary_offset_start, summary_crc.
  const size_t footer = f.size() - 8 - 29;
  ASSERT_EQ(f[footer], 0x02);
  EXPECT_EQ(le(f, footer + 1, 8), 20u);
  const size_t summary = le(f, footer + 9, 8), offsets = le(f, footer + 17, 8);
  EXPECT_EQ(le(f, footer + 25, 4), crc(f, summary, footer + 25));
  EXPECT_EQ(f[summary], 0x03);  // the schemas come first
  // The Data End record just before the summary: CRC of every byte before it.
  ASSERT_EQ(f[summary - 13], 0x0F);
  EXPECT_EQ(le(f, summary - 12, 8), 4u);
  EXPECT_EQ(le(f, summary - 4, 4), crc(f, 0, summary - 13));
  // Summary offsets: each group starts with its opcode; chunk indexes point at chunks.
  size_t chunks = 0, messages = 0;
  for (size_t at = offsets; at < footer; at += 9 + le(f, at + 1, 8)) {
    ASSERT_EQ(f[at], 0x0E);
    const auto op = static_cast<unsigned char>(f[at + 9]);
    const size_t start = le(f, at + 10, 8), length = le(f, at + 18, 8);
    EXPECT_EQ(static_cast<unsigned char>(f[start]), op);
    if (op != 0x08) continue;
    for (size_t ci = start; ci < start + length; ci += 9 + le(f, ci + 1, 8)) {
      const size_t chunk = le(f, ci + 9 + 16, 8), chunk_len = le(f, ci + 9 + 24, 8);
      ASSERT_EQ(f[chunk], 0x06);
      EXPECT_EQ(9 + le(f, chunk + 1, 8), chunk_len);
      // Chunk: start, end, uncompressed size, crc, compression "", records (u64 length).
      const size_t size = le(f, chunk + 9 + 16, 8);
      EXPECT_EQ(le(f, chunk + 9 + 28, 4), 0u);  // compression "" (its length)
      const size_t records = chunk + 9 + 40;
      EXPECT_EQ(le(f, chunk + 9 + 32, 8), size);
      EXPECT_EQ(le(f, chunk + 9 + 24, 4), crc(f, records, records + size));
      // The message index after it: each entry's offset holds a Message record.
      const size_t map_len = le(f, ci + 9 + 32, 4);
      for (size_t e = ci + 9 + 36; e < ci + 9 + 36 + map_len; e += 10) {
        const size_t mi = le(f, e + 2, 8);
        ASSERT_EQ(f[mi], 0x07);
        const size_t n = le(f, mi + 9 + 2, 4);
        for (size_t j = 0; j < n; j += 16) {
          EXPECT_EQ(f[records + le(f, mi + 9 + 6 + j + 8, 8)], 0x05);
          ++messages;
        }
      }
      ++chunks;
    }
  }
  EXPECT_GE(chunks, 3u);
  EXPECT_EQ(messages, 20u);
  fs::remove(file);
}

TEST(Mcap, FoxgloveSchemasHaveEveryFieldRequired) {
  const auto s = nlohmann::json::parse(foxglove::json_schema("foxglove.SceneUpdate"));
  EXPECT_EQ(s["title"], "foxglove.SceneUpdate");
  const auto& entity = s["properties"]["entities"]["items"];
  EXPECT_EQ(entity["title"], "foxglove.SceneEntity");
  EXPECT_EQ(entity["required"].size(), 14u);  // timestamp .. models
  EXPECT_EQ(entity["properties"]["lines"]["items"]["properties"]["type"]["oneOf"][2]["title"], "LINE_LIST");
  const auto tf = nlohmann::json::parse(foxglove::json_schema("foxglove.FrameTransform"));
  EXPECT_EQ(tf["required"], (nlohmann::json{"timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"}));
  EXPECT_THROW((void)foxglove::json_schema("foxglove.Nothing"), std::invalid_argument);
}

std::vector<TrajectoryRow> step_rows(int n, double t, double x0) {
  std::vector<TrajectoryRow> rows(static_cast<size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) {
    rows[i].t = t;
    rows[i].robot = i;
    rows[i].pose = {x0 - 2.0 * i, 1.0, 0.0};
  }
  return rows;
}

TEST(Mcap, RunFileHasAMessagePerRobotPerStep) {
  const fs::path file = fs::temp_directory_path() / "cefc_views_run.mcap";
  core::Scenario sc;  // the paper's: n = 2
  {
    RunMcapWriter w(file, sc, {{0, 0}, {1, 0}}, nullptr);
    for (int k = 0; k < 5; ++k) w.step(step_rows(2, 0.01 * k, 0.1 * k));
    EXPECT_THROW(w.step(step_rows(1, 1.0, 0)), std::invalid_argument);  // not n + 1 rows
    w.close();
    // per step: a scene, 3 transforms, 2 control messages; one reference
    EXPECT_EQ(w.messages(), 5u * (1 + 3 + 2) + 1);
  }
  EXPECT_EQ(log_time_ns(0.03), 30000000u);
  fs::remove(file);
}

TEST(ReportHtml, FramesKeepEveryKthStepAndTheLast) {
  ReplayFrames f(2, 3001);  // stride ceil(3000 / 1499) = 3
  for (int k = 0; k < 3001; ++k) {
    for (const auto& r : step_rows(2, 0.01 * k, 0.001 * k)) f.add(r);
  }
  const auto frames = f.frames();
  EXPECT_EQ(f.steps, 3001);
  EXPECT_LE(frames.size(), kMaxFrames + 1);
  EXPECT_EQ(frames.front().front().t, 0.0);
  EXPECT_EQ(frames[1].front().t, 0.03);
  EXPECT_EQ(frames.back().front().t, 0.01 * 3000);  // the last step
  EXPECT_DOUBLE_EQ(f.xmin, -4.0);                  // robot 2 at the start
  EXPECT_DOUBLE_EQ(f.xmax, 3.0);                   // robot 0 at the end
}

TEST(ReportHtml, SaysWhyARunDidNotConverge) {
  const nlohmann::json never = {{"converged", false}, {"finite", true}, {"formation_time_s", nullptr},
                                {"final_error", {0.2, 0.01}}};
  const std::string why = converged_why(never, 0.05);
  EXPECT_NE(why.find("the formation never completed"), std::string::npos) << why;
  EXPECT_NE(why.find("the leader ended 0.2 m from robot 0"), std::string::npos) << why;
  nlohmann::json told = never;  // the summary's own reasons (why_not_converged) come first
  told["why_not_converged"] = {{{"criterion", "leader"}, {"text", "leader final |e_1| 0.2 m > threshold 0.05 m"}}};
  EXPECT_EQ(converged_why(told, 0.05), "leader final |e_1| 0.2 m > threshold 0.05 m");
  const nlohmann::json ok = {{"converged", true}, {"finite", true}, {"formation_time_s", 11.41}};
  EXPECT_NE(converged_why(ok, 0.05).find("completed at 11.41 s"), std::string::npos);
  EXPECT_NE(converged_why({{"converged", false}, {"finite", false}, {"nonfinite_steps", 3}}, 0.05).find("non-finite"),
            std::string::npos);
  const ReplayFrames empty(2, 10);
  const std::string page = report_html(empty, core::Scenario{}, ok);
  EXPECT_NE(page.find("<b id=\"formation-time\">11.41 s</b>"), std::string::npos);
  EXPECT_EQ(page.find("@DATA@"), std::string::npos);
}

}  // namespace
}  // namespace cefc::io
