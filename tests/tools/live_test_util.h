// Helpers of the `gausshand live` tests: write a short synthetic sequence, run `live` on a
// source name, and check what it wrote (poses.jsonl, the recording). A test of another
// backend (e.g. a fakenect recording made from the same sequence) changes only the source
// name it passes to RunLive.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "gausshand/io/png.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "tools/cli_test_util.h"

namespace gausshand {

// `gausshand synth` of `frames` frames of the gestures motion (seed 3) into dir/seq; returns
// the folder, or "" after a test failure.
inline std::string WriteLiveSequence(const std::filesystem::path& dir, int frames) {
  const std::string seq = (dir / "seq").string();
  std::string out;
  const ::testing::AssertionResult made = CliSucceeds(
      "synth --out " + seq + " --motion gestures --frames " + std::to_string(frames) + " --seed 3 --quiet", &out);
  EXPECT_TRUE(made);
  return made ? seq : "";
}

// Runs `gausshand live --source SOURCE ARGS`; returns the exit code, *output what it printed.
inline int RunLive(const std::string& source, const std::string& args, std::string* output) {
  return RunCli("live --source " + source + " " + args, output);
}

// poses.jsonl of a lossless run: one record per frame of `seq`, frames 0..n-1.
inline void ExpectPosesForEveryFrame(const std::string& seq, const std::string& out_dir) {
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(seq).ok());
  std::vector<PoseRecord> records;
  const Status read = ReadPosesJsonl(out_dir + "/poses.jsonl", &records);
  ASSERT_TRUE(read.ok()) << read.message();
  ASSERT_EQ(static_cast<int>(records.size()), reader.frame_count());
  for (size_t i = 0; i < records.size(); ++i) EXPECT_EQ(records[i].frame, static_cast<int>(i));
}

// The recording holds the frames of `seq`: the same sequence.json (count, depth camera,
// fps, hand) and every depth frame equal pixel for pixel.
inline void ExpectRecordingEquals(const std::string& seq, const std::string& recording) {
  SequenceReader input, recorded;
  ASSERT_TRUE(input.Open(seq).ok());
  const Status opened = recorded.Open(recording);
  ASSERT_TRUE(opened.ok()) << opened.message();
  ASSERT_EQ(recorded.frame_count(), input.frame_count());
  // sequence.json: the same fps, depth camera and hand.
  std::string input_json, recorded_json;
  ASSERT_TRUE(FormatSequenceInfo(input.info(), &input_json).ok());
  ASSERT_TRUE(FormatSequenceInfo(recorded.info(), &recorded_json).ok());
  EXPECT_EQ(recorded_json, input_json);
  for (int i = 0; i < input.frame_count(); ++i) {
    DepthImage da, db;
    ASSERT_TRUE(input.ReadDepth(i, &da).ok());
    ASSERT_TRUE(recorded.ReadDepth(i, &db).ok());
    ASSERT_EQ(da.width, db.width);
    ASSERT_EQ(da.height, db.height);
    int different = 0;
    for (int y = 0; y < da.height; ++y)
      for (int x = 0; x < da.width; ++x) different += da.at(x, y) != db.at(x, y);
    EXPECT_EQ(different, 0) << "frame " << i;
  }
}

// Whether xvfb-run and Xvfb are installed (the window tests skip without them).
inline bool XvfbAvailable() {
  std::string printed;
  return testing_support::RunCommand("command -v xvfb-run && command -v Xvfb", &printed) == 0;
}

// The shell command that runs `live` with its window under a virtual X server on `source`
// and writes frame `frame`'s picture to `shot` (--screenshot). Under tools/test.sh
// --sanitize: libxkbcommon-x11 (Qt's keyboard setup) calls strndup on a buffer that is not
// NUL-terminated, which strndup allows but ASan's strict_string_checks reports; the check
// stays on for everything else.
inline std::string LiveWindowCommand(const std::string& source, const std::string& shot, int frame) {
  return "ASAN_OPTIONS=\"${ASAN_OPTIONS:-}:strict_string_checks=0\" "
         "xvfb-run -a -s '-screen 0 1280x1024x24' " + testing_support::CliPath() + " live --source " + source +
         " --screenshot " + shot + " --screenshot-frame " + std::to_string(frame);
}

// The window's picture (--screenshot) at --window-scale 2 of the 320x240 working frame:
// the depth (grey), the model Gaussians (red) and the skeleton (yellow) over it.
inline void ExpectModelOverDepth(const std::string& shot) {
  ColorImage image;
  const Status read = ReadColorPng(shot, &image);
  ASSERT_TRUE(read.ok()) << read.message();
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 480);
  int grey = 0, red = 0, yellow = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Rgb& p = image.at(x, y);
      const int r = p.r, g = p.g, b = p.b;
      grey += r > 60 && r == g && g == b;
      red += r > 180 && g < 90 && b < 90;
      yellow += r > 200 && g > 170 && b < 60;
    }
  EXPECT_GT(grey, 2000) << "no depth in the picture";
  EXPECT_GT(red, 200) << "no model Gaussians in the picture";
  EXPECT_GT(yellow, 50) << "no skeleton in the picture";
}

}  // namespace gausshand
