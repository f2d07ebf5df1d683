#include "gausshand/io/png.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "io_test_util.h"

namespace gausshand {
namespace {

DepthImage MakeDepth(int w, int h, double unit_m) {
  DepthImage depth(w, h, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      depth.at(x, y) = (x + y) % 7 == 0 ? 0.0f : static_cast<float>(((x * 37 + y * 101) % 60000) * unit_m);
  return depth;
}

TEST(DepthPng, RoundTripIsExactOnTheUnitGrid) {
  TempFolder tmp;
  for (double unit : {0.001, 0.000125}) {
    const DepthImage depth = MakeDepth(64, 48, unit);
    const std::string path = tmp / "d.png";
    ASSERT_TRUE(WriteDepthPng(path, depth, unit).ok());
    DepthImage back;
    const Status s = ReadDepthPng(path, unit, &back, 64, 48);
    ASSERT_TRUE(s.ok()) << s.message();
    ASSERT_EQ(back.width, 64);
    ASSERT_EQ(back.height, 48);
    for (size_t i = 0; i < depth.data.size(); ++i)
      ASSERT_EQ(back.data[i], static_cast<float>(std::lround(depth.data[i] / unit) * unit)) << i;
    for (size_t i = 0; i < depth.data.size(); ++i) ASSERT_NEAR(back.data[i], depth.data[i], 1e-6);
  }
}

TEST(DepthPng, RoundsClampsAndZeroesInvalid) {
  TempFolder tmp;
  DepthImage depth(4, 1, 0.0f);
  depth.data = {0.0012f, 100.0f, std::nanf(""), -0.5f};
  ASSERT_TRUE(WriteDepthPng(tmp / "d.png", depth, 0.001).ok());
  DepthImage back;
  ASSERT_TRUE(ReadDepthPng(tmp / "d.png", 0.001, &back).ok());
  EXPECT_FLOAT_EQ(back.data[0], 0.001f);
  EXPECT_FLOAT_EQ(back.data[1], 65.535f);
  EXPECT_EQ(back.data[2], 0.0f);
  EXPECT_EQ(back.data[3], 0.0f);
}

TEST(DepthPng, RejectsEightBitRgbWrongSizeTruncatedAndMissing) {
  TempFolder tmp;
  LabelImage labels(8, 6, 3);
  ASSERT_TRUE(WriteLabelPng(tmp / "l.png", labels).ok());
  DepthImage depth;
  Status s = ReadDepthPng(tmp / "l.png", 0.001, &depth);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(tmp / "l.png"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("8-bit"), std::string::npos) << s.message();

  ColorImage color(8, 6);
  ASSERT_TRUE(WriteColorPng(tmp / "c.png", color).ok());
  s = ReadDepthPng(tmp / "c.png", 0.001, &depth);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("channels"), std::string::npos) << s.message();

  ASSERT_TRUE(WriteDepthPng(tmp / "d.png", MakeDepth(8, 6, 0.001), 0.001).ok());
  s = ReadDepthPng(tmp / "d.png", 0.001, &depth, 320, 240);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("expected 320x240"), std::string::npos) << s.message();

  const std::string bytes = ReadText(tmp / "d.png");
  WriteText(tmp / "t.png", bytes.substr(0, bytes.size() / 2));
  s = ReadDepthPng(tmp / "t.png", 0.001, &depth);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(tmp / "t.png"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.message();

  WriteText(tmp / "x.png", "not a png at all");
  s = ReadDepthPng(tmp / "x.png", 0.001, &depth);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not a PNG"), std::string::npos) << s.message();

  s = ReadDepthPng(tmp / "none.png", 0.001, &depth);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(tmp / "none.png"), std::string::npos) << s.message();
}

TEST(DepthPng, HugeHeaderIsRejectedBeforeDecoding) {
  TempFolder tmp;
  ASSERT_TRUE(WriteDepthPng(tmp / "d.png", MakeDepth(8, 8, 0.001), 0.001).ok());
  std::string bytes = ReadText(tmp / "d.png");
  bytes[16] = 0x00;  // width = 0x00ffffff
  bytes[17] = static_cast<char>(0xff);
  bytes[18] = static_cast<char>(0xff);
  bytes[19] = static_cast<char>(0xff);
  WriteText(tmp / "huge.png", bytes);
  DepthImage depth;
  const Status s = ReadDepthPng(tmp / "huge.png", 0.001, &depth);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("too large"), std::string::npos) << s.message();
}

TEST(DepthPng, CorruptDataIsAnError) {
  TempFolder tmp;
  ASSERT_TRUE(WriteDepthPng(tmp / "d.png", MakeDepth(32, 32, 0.001), 0.001).ok());
  std::string bytes = ReadText(tmp / "d.png");
  for (size_t i = 60; i < bytes.size() - 20; i += 3) bytes[i] = static_cast<char>(bytes[i] ^ 0x5a);
  WriteText(tmp / "bad.png", bytes);
  DepthImage depth;
  const Status s = ReadDepthPng(tmp / "bad.png", 0.001, &depth);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(tmp / "bad.png"), std::string::npos) << s.message();
}

TEST(DepthPng, FailedWriteKeepsTheOldFile) {
  TempFolder tmp;
  ASSERT_TRUE(WriteDepthPng(tmp / "d.png", MakeDepth(8, 8, 0.001), 0.001).ok());
  const std::string before = ReadText(tmp / "d.png");
  EXPECT_FALSE(WriteDepthPng(tmp / "d.png", DepthImage(), 0.001).ok());
  EXPECT_EQ(ReadText(tmp / "d.png"), before);
  EXPECT_FALSE(WriteDepthPng(tmp / "no_such_folder/d.png", MakeDepth(8, 8, 0.001), 0.001).ok());
}

TEST(LabelPng, RoundTripAndRejectsSixteenBit) {
  TempFolder tmp;
  LabelImage labels(13, 7, 0);
  for (size_t i = 0; i < labels.data.size(); ++i) labels.data[i] = static_cast<uint8_t>(i % 14);
  ASSERT_TRUE(WriteLabelPng(tmp / "l.png", labels).ok());
  LabelImage back;
  ASSERT_TRUE(ReadLabelPng(tmp / "l.png", &back, 13, 7).ok());
  EXPECT_EQ(back.data, labels.data);
  ASSERT_TRUE(WriteDepthPng(tmp / "d.png", MakeDepth(13, 7, 0.001), 0.001).ok());
  const Status s = ReadLabelPng(tmp / "d.png", &back);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("16-bit"), std::string::npos) << s.message();
}

TEST(ColorPng, RoundTripKeepsRgbOrder) {
  TempFolder tmp;
  ColorImage image(5, 3);
  for (size_t i = 0; i < image.data.size(); ++i)
    image.data[i] = Rgb{static_cast<uint8_t>(10 * i), static_cast<uint8_t>(200 - i), static_cast<uint8_t>(i * i)};
  image.at(0, 0) = Rgb{255, 0, 0};
  ASSERT_TRUE(WriteColorPng(tmp / "c.png", image).ok());
  ColorImage back;
  ASSERT_TRUE(ReadColorPng(tmp / "c.png", &back, 5, 3).ok());
  ASSERT_EQ(back.data.size(), image.data.size());
  for (size_t i = 0; i < image.data.size(); ++i) {
    EXPECT_EQ(back.data[i].r, image.data[i].r);
    EXPECT_EQ(back.data[i].g, image.data[i].g);
    EXPECT_EQ(back.data[i].b, image.data[i].b);
  }
  // A grey 8-bit PNG reads as RGB with equal channels.
  LabelImage grey(2, 2, 77);
  ASSERT_TRUE(WriteLabelPng(tmp / "g.png", grey).ok());
  ASSERT_TRUE(ReadColorPng(tmp / "g.png", &back).ok());
  EXPECT_EQ(back.at(1, 1).r, 77);
  EXPECT_EQ(back.at(1, 1).b, 77);
}

}  // namespace
}  // namespace gausshand
