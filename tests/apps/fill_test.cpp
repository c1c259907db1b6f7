// figurine fill as a user runs it: the table, the JSON contract and every kind of bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "run_cli.hpp"

namespace figurine::test {
namespace {

using nlohmann::json;

json fillJson(std::vector<std::string> args) {
  args.insert(args.begin(), "fill");
  args.push_back("--json");
  CliResult r = runFigurine(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return json::parse(r.out, nullptr, false);
}

const json& byName(const json& doc, const std::string& name) {
  for (const json& m : doc["measurements"]) {
    if (m["name"] == name) return m;
  }
  static const json kNull;
  ADD_FAILURE() << "no measurement " << name;
  return kNull;
}

TEST(FillCli, DefaultPersonTable) {
  CliResult r = runFigurine({"fill"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("female"), std::string::npos);
  EXPECT_NE(r.out.find("size 38"), std::string::npos);
  EXPECT_NE(r.out.find("chest_girth               88.0  size"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sd cm"), std::string::npos);
  int rows = 0;
  for (const char* n : {"body_height", "ankle_height", "foot_length", "neck_girth", "hip_depth"}) {
    rows += r.out.find(std::string("\n") + n + " ") != std::string::npos;
  }
  EXPECT_EQ(rows, 5);
}

TEST(FillCli, JsonContract) {
  json doc = fillJson({"--sex", "male", "--age", "30", "--size", "L", "--set", "waist_girth=90.5"});
  ASSERT_TRUE(doc.is_object());
  std::set<std::string> keys;
  for (auto it = doc.begin(); it != doc.end(); ++it) keys.insert(it.key());
  EXPECT_EQ(keys, (std::set<std::string>{"sex", "age", "method", "measurements"}));
  EXPECT_EQ(doc["sex"], "male");
  EXPECT_EQ(doc["age"], 30);
  EXPECT_EQ(doc["method"], "stat");
  ASSERT_EQ(doc["measurements"].size(), 36u);
  std::set<std::string> names;
  for (const json& m : doc["measurements"]) {
    ASSERT_TRUE(m["name"].is_string());
    names.insert(m["name"]);
    EXPECT_TRUE(m["value_cm"].is_number());
    EXPECT_GT(m["value_cm"].get<double>(), 0.0);
    const std::string src = m["source"];
    EXPECT_TRUE(src == "entered" || src == "size" || src == "predicted" || src == "adapted") << src;
    if (src == "predicted") {
      EXPECT_TRUE(m["sd_cm"].is_number()) << m.dump();
    }
    if (src == "entered" || src == "size") {
      EXPECT_TRUE(m["sd_cm"].is_null());
    }
  }
  EXPECT_EQ(names.size(), 36u);
  EXPECT_EQ(doc["measurements"][0]["name"], "body_height");
  EXPECT_EQ(byName(doc, "waist_girth")["value_cm"], 90.5);
  EXPECT_EQ(byName(doc, "waist_girth")["source"], "entered");
  EXPECT_EQ(byName(doc, "chest_girth")["source"], "size");
}

TEST(FillCli, PaperMethodHasNoSd) {
  json doc = fillJson({"--method", "paper"});
  EXPECT_EQ(doc["method"], "paper");
  EXPECT_TRUE(doc["age"].is_null());
  for (const json& m : doc["measurements"]) EXPECT_TRUE(m["sd_cm"].is_null());
}

TEST(FillCli, EnteredOnlyConditionsWithoutASize) {
  json doc = fillJson({"--set", "body_height=185", "--sex", "male"});
  EXPECT_EQ(byName(doc, "body_height")["value_cm"], 185.0);
  EXPECT_EQ(byName(doc, "chest_girth")["source"], "predicted");
  EXPECT_GT(byName(doc, "crotch_height")["value_cm"].get<double>(), 80.0);
}

TEST(FillCli, ChartFromAFile) {
  const auto dir = scratchDir("fill_chart");
  {
    std::ofstream f(dir / "shop.json");
    f << R"({"sizes": [{"sex": "female", "label": "M", "chest_girth": [90, 98],
             "waist_girth": [74, 82.5], "hip_girth": [94.5, 100.5], "body_height": 170}]})";
  }
  json doc = fillJson({"--chart", (dir / "shop.json").string(), "--size", "m"});
  EXPECT_EQ(byName(doc, "chest_girth")["value_cm"], 94.0);
  EXPECT_EQ(byName(doc, "body_height")["value_cm"], 170.0);
}

TEST(FillCli, HelpListsTheMeasurements) {
  CliResult r = runFigurine({"fill", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("lower_thigh_girth"), std::string::npos);
}

struct BadCase {
  std::vector<std::string> args;
  std::string fragment;  // the one stderr line must contain this
};

TEST(FillCli, BadInputExitsTwoWithOneLineAndNoOutput) {
  const auto dir = scratchDir("fill_bad");
  {
    std::ofstream(dir / "broken.json") << "{\"sizes\": [{\"sex\": \"female\", \"label\": \"M\", \"bust\": 90}]}";
    std::ofstream(dir / "notjson.json") << "sizes: M";
  }
  const BadCase cases[] = {
      {{"--set", "wasit_girth=80"}, "unknown measurement 'wasit_girth' (did you mean waist_girth?)"},
      {{"--set", "waist_girth"}, "expected NAME=VALUE"},
      {{"--set", "waist_girth="}, "has no value"},
      {{"--set", "=80"}, "name is missing"},
      {{"--set", "waist_girth=abc"}, "'abc': not a finite number"},
      {{"--set", "waist_girth=nan"}, "not a finite number"},
      {{"--set", "waist_girth=-80"}, "must be positive"},
      {{"--set", "waist_girth=0"}, "must be positive"},
      {{"--set", "waist_girth=400"}, "waist_girth = 400 cm: outside the plausible range for women"},
      {{"--set", "waist_girth=80", "--set", "waist_girth=81"}, "given more than once"},
      {{"--set", "waist_height=120", "--set", "chest_height=118"},
       "waist_height = 120 cm must be below chest_height = 118 cm"},
      {{"--method", "paper", "--set", "waist_girth=80", "--set", "waist_width=28", "--set",
        "waist_depth=20"}, "waist_width and waist_depth"},
      {{"--size", "39"}, "size '39' is not in the default chart for women"},
      {{"--sex", "male", "--size", "32"}, "for men"},
      {{"--sex", "robot"}, "must be female or male"},
      {{"--method", "magic"}, "--method 'magic': must be paper or stat"},
      {{"--age", "old"}, "--age = 'old': not a finite number"},
      {{"--age", "12"}, "--age = 12"},
      {{"--age", "300"}, "--age = 300"},
      {{"--chart", (dir / "missing.json").string()}, "missing.json"},
      {{"--chart", (dir / "broken.json").string()}, "unknown measurement 'bust'"},
      {{"--chart", (dir / "notjson.json").string()}, "not valid JSON"},
      {{"--frobnicate"}, "unknown option --frobnicate"},
      {{"--size"}, "--size"},  // with --json after it, "--json" is taken as the label
      {{"--size", "38", "--size", "40"}, "given more than once"},
      {{"extra"}, "unexpected argument"},
  };
  for (const BadCase& c : cases) {
    std::vector<std::string> args = {"fill"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    for (bool as_json : {false, true}) {
      std::vector<std::string> a = args;
      if (as_json) a.push_back("--json");
      CliResult r = runFigurine(a);
      std::string shown;
      for (const auto& s : a) shown += s + " ";
      EXPECT_EQ(r.exit_code, 2) << shown;
      EXPECT_TRUE(r.out.empty()) << shown << "\n" << r.out;
      EXPECT_EQ(lineCount(r.err), 1) << shown << "\n" << r.err;
      EXPECT_NE(r.err.find(c.fragment), std::string::npos) << shown << "\n" << r.err;
      EXPECT_EQ(r.err.rfind("figurine fill: ", 0), 0u) << r.err;
    }
  }
}

}  // namespace
}  // namespace figurine::test
