// Soak benchmark: a long run of Tracker::Track (default 100,000 frames) on a loop of
// synthetic frames, checking that memory does not grow, that no result is ever NaN, and
// reporting frame-time percentiles. Not a Google benchmark and not a ctest test: run it by
// hand (docs/reliability.md):
//   build/tests/benchmarks/bench_soak [--frames N] [--unique M] [--model FILE]
//                                     [--empty-every K] [--json OUT]
// The frames are tests/benchmarks/bench_scene.h's scene (the shipped SoG model ray-cast
// with a forearm along a smooth motion, 320x240), rendered once (M frames) and played
// forwards and backwards so the motion stays continuous; every K frames three empty frames
// are inserted, so loss and re-start from the blob are exercised too. Memory: VmRSS and
// VmHWM from /proc/self/status after set-up, after a warm-up of 1,000 frames, every 10% and
// at the end.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench_scene.h"
#include "gausshand/core/file_util.h"
#include "gausshand/core/statistics.h"
#include "gausshand/tracker/tracker.h"

namespace {

// VmRSS and VmHWM (kB) of this process.
void ReadMemoryKb(long* rss_kb, long* hwm_kb) {
  *rss_kb = *hwm_kb = -1;
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmRSS:", 0) == 0) *rss_kb = std::atol(line.c_str() + 6);
    if (line.rfind("VmHWM:", 0) == 0) *hwm_kb = std::atol(line.c_str() + 6);
  }
}

bool AllFinite(const gausshand::TrackResult& r) {
  if (!r.dofs.allFinite() || !std::isfinite(r.confidence)) return false;
  for (int j = 0; j < gausshand::kNumJoints; ++j)
    if (!r.joints.positions[j].allFinite() || !r.joints.orientations[j].coeffs().allFinite())
      return false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace gausshand;
  long frames = 100000;
  int unique = 240;
  int empty_every = 5000;
  std::string model_file = "hand_sog.json";
  std::string json_out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_soak: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--frames") frames = std::atol(next().c_str());
    else if (a == "--unique") unique = std::atoi(next().c_str());
    else if (a == "--empty-every") empty_every = std::atoi(next().c_str());
    else if (a == "--model") model_file = next();
    else if (a == "--json") json_out = next();
    else {
      std::fprintf(stderr, "usage: bench_soak [--frames N] [--unique M] [--model FILE] "
                           "[--empty-every K] [--json OUT]\n");
      return 2;
    }
  }
  if (frames < 1 || unique < 2 || empty_every < 0) {
    std::fprintf(stderr, "bench_soak: bad arguments\n");
    return 2;
  }

  const auto setup_start = std::chrono::steady_clock::now();
  const bench::BenchSequence seq = bench::MakeBenchSequence(model_file, unique);
  const double setup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup_start).count();
  std::unique_ptr<Tracker> tracker;
  TrackerOptions options = testing::TrackingAlone();
  options.segmentation = testing::NearestBlobOptions();  // restarts on the rendered hand after empty frames
  const Status created = Tracker::Create(seq.model, options, &tracker);
  if (!created.ok()) {
    std::fprintf(stderr, "bench_soak: %s\n", created.message().c_str());
    return 1;
  }
  Frame empty;
  empty.depth = DepthImage(empty.depth_camera.width, empty.depth_camera.height, 0.0f);
  std::vector<float> frame_ms(static_cast<size_t>(frames));
  long rss0, hwm0, rss_warm = -1, hwm_warm = -1, rss, hwm;
  ReadMemoryKb(&rss0, &hwm0);
  std::printf("bench_soak: %ld frames, %d unique frames (rendered in %.1f s), model %s\n", frames,
              unique, setup_s, seq.model.name.c_str());
  std::printf("memory after set-up: VmRSS %ld kB, VmHWM %ld kB\n", rss0, hwm0);

  long tracked = 0, errors = 0, non_finite = 0, empties = 0;
  const long period = 2L * (unique - 1);
  const auto run_start = std::chrono::steady_clock::now();
  for (long i = 0; i < frames; ++i) {
    const bool is_empty = empty_every > 0 && i > 0 && i % empty_every < 3;
    const long p = i % period;
    const Frame& src = is_empty ? empty : seq.frames[p < unique ? p : period - p];
    Frame frame = src;  // a fresh frame each time, as from a camera
    frame.index = static_cast<int>(i);
    frame.time_s = i / 30.0;
    const auto t0 = std::chrono::steady_clock::now();
    const TrackResult r = tracker->Track(frame);
    frame_ms[i] = std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!r.status.ok()) ++errors;
    if (!AllFinite(r)) ++non_finite;
    if (r.tracked) ++tracked;
    if (is_empty) ++empties;
    if (i + 1 == 1000) ReadMemoryKb(&rss_warm, &hwm_warm);
    if ((i + 1) % (std::max(1L, frames / 10)) == 0) {
      ReadMemoryKb(&rss, &hwm);
      std::printf("  frame %7ld: VmRSS %ld kB, VmHWM %ld kB, tracked %.1f %%\n", i + 1, rss, hwm,
                  100.0 * tracked / (i + 1));
      std::fflush(stdout);
    }
  }
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
  ReadMemoryKb(&rss, &hwm);
  if (rss_warm < 0) {
    rss_warm = rss;
    hwm_warm = hwm;
  }
  double sum = 0;
  for (float t : frame_ms) sum += t;
  const std::vector<double> ms(frame_ms.begin(), frame_ms.end());
  const double p50 = gausshand::Median(ms), p90 = gausshand::Quantile(ms, 0.9),
               p99 = gausshand::Quantile(ms, 0.99), p999 = gausshand::Quantile(ms, 0.999);
  const double max_ms = *std::max_element(frame_ms.begin(), frame_ms.end());
  std::printf("memory: set-up %ld kB, after 1000 frames %ld kB, end %ld kB (growth after warm-up "
              "%+ld kB); VmHWM end %ld kB\n",
              rss0, rss_warm, rss, rss - rss_warm, hwm);
  std::printf("frames %ld in %.1f s: tracked %ld (%.2f %%), empty inserted %ld, errors %ld, "
              "non-finite results %ld\n",
              frames, run_s, tracked, 100.0 * tracked / frames, empties, errors, non_finite);
  std::printf("frame time ms: mean %.3f  p50 %.3f  p90 %.3f  p99 %.3f  p99.9 %.3f  max %.3f\n",
              sum / frames, p50, p90, p99, p999, max_ms);
  if (!json_out.empty()) {
    std::ostringstream j;
    j << "{\"frames\": " << frames << ", \"unique_frames\": " << unique
      << ", \"seconds\": " << run_s << ", \"tracked\": " << tracked << ", \"errors\": " << errors
      << ", \"non_finite\": " << non_finite << ", \"vm_rss_kb\": {\"setup\": " << rss0
      << ", \"warm\": " << rss_warm << ", \"end\": " << rss << "}, \"vm_hwm_kb_end\": " << hwm
      << ", \"frame_ms\": {\"mean\": " << sum / frames << ", \"p50\": " << p50 << ", \"p90\": " << p90
      << ", \"p99\": " << p99 << ", \"p99_9\": " << p999 << ", \"max\": " << max_ms << "}}\n";
    const Status s = WriteFileAtomically(json_out, j.str());
    if (!s.ok()) {
      std::fprintf(stderr, "bench_soak: %s\n", s.message().c_str());
      return 1;
    }
  }
  // Failing conditions of a soak: NaN in a result, or memory growing by more than 10 MB.
  if (non_finite > 0 || rss - rss_warm > 10240) {
    std::fprintf(stderr, "bench_soak: FAILED (%ld non-finite results, RSS growth %ld kB)\n",
                 non_finite, rss - rss_warm);
    return 1;
  }
  return 0;
}
