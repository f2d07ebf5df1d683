#include "gausshand/gestures/dollar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "gausshand/core/file_util.h"
#include "gausshand/gestures/dollar_eval.h"
#include "gestures/test_util.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kDollarDir = testing_support::SharedDataDir() + "/gestures/dollar1";

Stroke Transform(const Stroke& s, double angle, double scale, Eigen::Vector2d shift) {
  Stroke out;
  const Eigen::Rotation2Dd R(angle);
  for (const auto& p : s) out.push_back(scale * (R * p) + shift);
  return out;
}

TEST(DollarTest, ResampleGivesEquallySpacedPoints) {
  const Stroke s = {Eigen::Vector2d(0, 0), Eigen::Vector2d(10, 0), Eigen::Vector2d(10, 5)};
  const Stroke r = DollarResample(s, 64);
  ASSERT_EQ(r.size(), 64u);
  const double step = 15.0 / 63;
  for (size_t i = 1; i < r.size(); ++i) {
    // Along the path; straight-line spacing equals the arc spacing except at the corner.
    if (i != 42 && i != 43) {
      EXPECT_NEAR((r[i] - r[i - 1]).norm(), step, 1e-9) << i;
    }
  }
  EXPECT_NEAR((r.front() - s.front()).norm(), 0, 1e-12);
  EXPECT_NEAR((r.back() - s.back()).norm(), 0, 1e-9);
  EXPECT_TRUE(DollarResample({Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1)}, 64).empty());
}

TEST(DollarTest, NormalizeMeetsThePaperInvariants) {
  const DollarOptions o;
  const Stroke s = DollarNormalize(Transform(SyntheticStroke("triangle", 0), 0.7, 37, {5, -3}), o);
  ASSERT_EQ(s.size(), 64u);
  Eigen::Vector2d c = Eigen::Vector2d::Zero(), lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& p : s) {
    c += p / 64.0;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_NEAR(c.norm(), 0, 1e-9);
  EXPECT_NEAR(hi.x() - lo.x(), 250, 1e-9);
  EXPECT_NEAR(hi.y() - lo.y(), 250, 1e-9);
  // Indicative angle zero: the first point lies on the -x side of the centroid... at angle 0
  // the centroid is straight along +x from the first point before scaling; scaling keeps y.
  EXPECT_NEAR(s[0].y(), 0.0, 1e-9);
  EXPECT_LT(s[0].x(), 0.0);
}

TEST(DollarTest, GoldenSectionFindsTheRotation) {
  const DollarOptions o;
  const Stroke t = DollarNormalize(SyntheticStroke("check", 0), o);
  for (double deg : {-30.0, -10.0, 0.0, 15.0, 40.0}) {
    const Stroke c = DollarRotateBy(t, deg * kPi / 180);
    // The search stops within 2 degrees of the best angle: close to zero distance, and
    // never much worse than the unrotated distance.
    EXPECT_LT(DollarDistanceAtBestAngle(c, t, o), 0.01 * o.square_size) << deg;
    EXPECT_LE(DollarDistanceAtBestAngle(c, t, o), DollarPathDistance(c, t) + 0.01 * o.square_size)
        << deg;
  }
}

TEST(DollarTest, RecognizesTransformedNoisyStrokes) {
  DollarRecognizer recognizer;
  for (const auto& name : SyntheticStrokeNames())
    ASSERT_TRUE(recognizer.AddTemplate(name, SyntheticStroke(name, 0)).ok()) << name;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> angle(-0.3, 0.3), scale(0.5, 3.0);
  for (const auto& name : SyntheticStrokeNames()) {
    Stroke s = Transform(SyntheticStroke(name, 80), angle(rng), 1.0, {0, 0});
    for (auto& p : s) p += Eigen::Vector2d(noise(rng), noise(rng));
    s = Transform(s, 0.0, scale(rng), {3, 4});
    const DollarResult r = recognizer.Recognize(s);
    EXPECT_EQ(r.name, name);
    EXPECT_GT(r.score, 0.8) << name;
  }
  const DollarResult self = recognizer.Recognize(SyntheticStroke("circle", 0));
  EXPECT_EQ(self.name, "circle");
  EXPECT_NEAR(self.score, 1.0, 0.005);  // the search ends within 2 degrees of zero
  EXPECT_TRUE(DollarRecognizer().Recognize(SyntheticStroke("v", 0)).name.empty());
}

TEST(DollarTest, TemplateFileRoundTripAndMalformed) {
  std::vector<NamedStroke> t = {{"v", SyntheticStroke("v", 16)}, {"7", SyntheticStroke("7", 20)}};
  const std::string path = testing_util::TempPath("templates.json");
  ASSERT_TRUE(SaveDollarTemplates(path, t).ok());
  std::vector<NamedStroke> back;
  ASSERT_TRUE(LoadDollarTemplates(path, &back).ok());
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].name, t[i].name);
    ASSERT_EQ(back[i].points.size(), t[i].points.size());
    for (size_t k = 0; k < t[i].points.size(); ++k)
      EXPECT_EQ(back[i].points[k], t[i].points[k]);
  }
  const std::string head = R"({"format": "gausshand.dollar_templates", "version": 1, "templates": )";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[", "not valid JSON"},
      {R"({"format": "x", "version": 1, "templates": []})", "format"},
      {head + R"([{"points": [[0, 0], [1, 1]]}]})", "templates[0].name"},
      {head + R"([{"name": "a", "points": [[0, 0]]}]})", "templates[0].points"},
      {head + R"([{"name": "a", "points": [[0, 0], [1, "y"]]}]})", "templates[0].points[1]"},
      {head + R"([{"name": "a", "points": [[0, 0], [0, 0]]}]})", "zero length"},
  };
  for (const auto& [text, field] : cases) {
    std::vector<NamedStroke> out = t;
    const Status s = ParseDollarTemplates(text, "bad.json", &out);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_EQ(s.message().rfind("bad.json: ", 0), 0u) << s.message();
    EXPECT_NE(s.message().find(field), std::string::npos) << s.message();
    EXPECT_EQ(out.size(), 2u);
  }
}

TEST(DollarTest, ShippedTemplatesLoadAndSelfRecognize) {
  std::vector<NamedStroke> t;
  const Status s =
      LoadDollarTemplates(testing_support::ModelsDir() + "/gestures/dollar_templates.json", &t);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_GE(t.size(), 10u);
  DollarRecognizer recognizer;
  for (const auto& x : t) ASSERT_TRUE(recognizer.AddTemplate(x.name, x.points).ok());
  for (const auto& x : t) EXPECT_EQ(recognizer.Recognize(x.points).name, x.name);
}

TEST(DollarTest, MalformedLogFile) {
  const std::string path = testing_util::TempPath("bad_log.xml");
  ASSERT_TRUE(WriteFileAtomically(path, R"(<Gesture Name="v01" Subject="2" Speed="fast">
    <Point X="1" Y="2" T="0" /><Point X="oops" Y="3" T="1" /></Gesture>)").ok());
  DollarLogSample sample;
  const Status s = LoadDollarLogFile(path, &sample);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path), std::string::npos);
  EXPECT_NE(s.message().find("Point 1"), std::string::npos) << s.message();
  ASSERT_TRUE(WriteFileAtomically(path, "<Other/>").ok());
  EXPECT_FALSE(LoadDollarLogFile(path, &sample).ok());
}

TEST(DollarTest, RealLogsUserDependentAccuracy) {
  if (!std::filesystem::is_directory(kDollarDir))
    GTEST_SKIP() << "$1 logs not found at " << kDollarDir;
  std::vector<DollarLogSample> samples;
  const Status s = LoadDollarLogs(kDollarDir + "/s02", &samples);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(samples.size(), 480u);
  EXPECT_EQ(samples[0].gesture, "arrow");
  EXPECT_EQ(samples[0].subject, 2);
  DollarEvalOptions o;
  o.repetitions = 3;
  const DollarEvalReport report = EvaluateDollarUserDependent(samples, o);
  ASSERT_EQ(report.rows.size(), 2u);
  EXPECT_EQ(report.rows[0].tests, 3 * 3 * 16);
  // The paper: about 97 % with one template, 99 % with three.
  EXPECT_GT(report.rows[0].accuracy(), 0.93);
  EXPECT_GT(report.rows[1].accuracy(), 0.96);
}

}  // namespace
}  // namespace gausshand
