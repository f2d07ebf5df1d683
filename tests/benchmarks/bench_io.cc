// Cost of the sequence and tracker-output formats per frame: depth PNG decode/encode
// (320x240 synthetic, 640x480 SR305 recording) and one poses.jsonl line.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "gausshand/core/file_util.h"
#include "gausshand/io/png.h"
#include "gausshand/io/poses.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

// A 320x240 depth frame like a synthetic one: background at 1.2 m, a blob at 0.45 m.
DepthImage SyntheticDepth() {
  DepthImage depth(320, 240, 1.2f);
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      const double r2 = (x - 160.0) * (x - 160.0) + (y - 120.0) * (y - 120.0);
      if (r2 < 3600) depth.at(x, y) = static_cast<float>(0.45 + 1e-6 * r2);
      if ((x * 7 + y * 13) % 97 == 0) depth.at(x, y) = 0.0f;
    }
  return depth;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gausshand_bench_io_" + std::to_string(::getpid()) + "_" + name)).string();
}

void BM_EncodeDepthPng320x240(benchmark::State& state) {
  const DepthImage depth = SyntheticDepth();
  std::string bytes;
  for (auto _ : state) {
    if (!EncodeDepthPng(depth, 0.001, &bytes).ok()) state.SkipWithError("encode failed");
    benchmark::DoNotOptimize(bytes.data());
  }
  state.counters["png_bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_EncodeDepthPng320x240)->Unit(benchmark::kMillisecond);

// The timed loop of the PNG read benchmarks: `path` read as a width x height depth image.
void TimeReadDepthPng(benchmark::State& state, const std::string& path, double depth_unit_m,
                      int width, int height) {
  DepthImage depth;
  for (auto _ : state) {
    if (!ReadDepthPng(path, depth_unit_m, &depth, width, height).ok())
      state.SkipWithError("read failed");
    benchmark::DoNotOptimize(depth.data.data());
  }
}

void BM_ReadDepthPng320x240(benchmark::State& state) {
  const std::string path = TempPath("d.png");
  if (!WriteDepthPng(path, SyntheticDepth(), 0.001).ok()) {
    state.SkipWithError("write failed");
    return;
  }
  TimeReadDepthPng(state, path, 0.001, 320, 240);
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadDepthPng320x240)->Unit(benchmark::kMillisecond);

void BM_ReadSr305Png640x480(benchmark::State& state) {
  const std::string path = testing_support::SharedDataDir() + "/depth/sr305-open-palm/30.png";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared data absent");
    return;
  }
  TimeReadDepthPng(state, path, 0.000125, 640, 480);
}
BENCHMARK(BM_ReadSr305Png640x480)->Unit(benchmark::kMillisecond);

PoseRecord OneHandRecord() {
  PoseRecord r;
  r.frame = 123;
  r.time_s = 4.1;
  TrackedHand hand;
  hand.confidence = 0.9;
  for (int k = 0; k < kNumJoints; ++k) {
    hand.joints[k] = Eigen::Vector3d(0.0123 * k, -0.0456 * k, 0.45 + 0.001 * k);
    hand.joint_rotations[k] = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitY()));
    hand.joint_radii[k] = 0.005;
  }
  hand.gestures = {{"open", 0.9, true}, {"fist", 0.05, false}};
  r.hands.push_back(hand);
  r.timing_ms["total"] = 12.5;
  return r;
}

void BM_FormatPoseRecord(benchmark::State& state) {
  const PoseRecord r = OneHandRecord();
  std::string line;
  for (auto _ : state) {
    if (!FormatPoseRecord(r, &line).ok()) state.SkipWithError("format failed");
    benchmark::DoNotOptimize(line.data());
  }
  state.counters["line_bytes"] = static_cast<double>(line.size());
}
BENCHMARK(BM_FormatPoseRecord)->Unit(benchmark::kMicrosecond);

void BM_ParsePoseRecord(benchmark::State& state) {
  std::string line;
  if (!FormatPoseRecord(OneHandRecord(), &line).ok()) return;
  PoseRecord r;
  for (auto _ : state) {
    if (!ParsePoseRecord(line, "bench", &r).ok()) state.SkipWithError("parse failed");
    benchmark::DoNotOptimize(r.hands.data());
  }
}
BENCHMARK(BM_ParsePoseRecord)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gausshand

BENCHMARK_MAIN();
