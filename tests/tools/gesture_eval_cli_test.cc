// `gausshand gesture-eval` with several sequences: the table sums their counts (frames held
// and positive detections per gesture) exactly, and a --pred count that does not match the
// --gt count is an error naming the option.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "support/run_command.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;

using testing_support::RunCommand;

// gesture -> (frames held, N=24 positive) from the first table of gesture-eval's output.
std::map<std::string, std::pair<int, int>> ParseTable(const std::string& text) {
  std::map<std::string, std::pair<int, int>> rows;
  std::istringstream in(text);
  std::string line;
  bool in_table = false;
  while (std::getline(in, line)) {
    if (line.rfind("| gesture | frames held", 0) == 0) {
      in_table = true;
      continue;
    }
    if (!in_table) continue;
    if (line.empty() || line.rfind("| **average**", 0) == 0) break;
    if (line.rfind("|---", 0) == 0) continue;
    std::istringstream cells(line);
    std::string cell, name;
    std::getline(cells, cell, '|');  // before the first bar
    std::getline(cells, name, '|');
    std::string held, raw, positive;
    std::getline(cells, held, '|');
    std::getline(cells, raw, '|');
    std::getline(cells, positive, '|');
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(' ') + 1);
    rows[name] = {std::stoi(held), std::stoi(positive)};
  }
  return rows;
}

TEST(GestureEvalCli, SeveralSequencesSumTheirCounts) {
  const fs::path dir = fs::path(::testing::TempDir()) / "gausshand_gesture_eval_cli";
  fs::remove_all(dir);
  const std::string cli = testing_support::CliPath();
  const std::string a = (dir / "a").string(), b = (dir / "b").string();
  std::string out_a, out_b, out_ab, out;
  ASSERT_EQ(RunCommand(cli + " synth --out " + a + " --motion gestures --frames 160 --seed 3 --quiet", &out), 0) << out;
  ASSERT_EQ(RunCommand(cli + " synth --out " + b + " --motion gestures --frames 160 --seed 4 --quiet", &out), 0) << out;
  // Ground-truth joints: no tracking needed for the bookkeeping.
  ASSERT_EQ(RunCommand(cli + " gesture-eval --gt " + a, &out_a), 0) << out_a;
  ASSERT_EQ(RunCommand(cli + " gesture-eval --gt " + b, &out_b), 0) << out_b;
  ASSERT_EQ(RunCommand(cli + " gesture-eval --gt " + a + " --gt " + b, &out_ab), 0) << out_ab;
  const auto ta = ParseTable(out_a), tb = ParseTable(out_b), tab = ParseTable(out_ab);
  ASSERT_FALSE(tab.empty()) << out_ab;
  int held = 0;
  for (const auto& [name, counts] : tab) {
    const auto ia = ta.find(name), ib = tb.find(name);
    const int expect_held = (ia != ta.end() ? ia->second.first : 0) + (ib != tb.end() ? ib->second.first : 0);
    const int expect_pos = (ia != ta.end() ? ia->second.second : 0) + (ib != tb.end() ? ib->second.second : 0);
    EXPECT_EQ(counts.first, expect_held) << name;
    EXPECT_EQ(counts.second, expect_pos) << name;
    held += counts.first;
  }
  EXPECT_GT(held, 0);
  EXPECT_NE(out_ab.find("1 more sequences"), std::string::npos) << out_ab;

  // One --pred for two --gt is an error naming the option.
  EXPECT_NE(RunCommand(cli + " gesture-eval --gt " + a + " --gt " + b + " --pred " + a + "/groundtruth.jsonl", &out), 0);
  EXPECT_NE(out.find("--pred"), std::string::npos) << out;
  // So is an order that is not a positive integer.
  EXPECT_NE(RunCommand(cli + " gesture-eval --gt " + a + " --orders 24,0", &out), 0);
  EXPECT_NE(out.find("--orders: '0'"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gausshand
