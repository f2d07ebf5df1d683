// Uses the installed library as the README's example does: loads the shipped model, creates
// a tracker (its detection guidance loads the shipped forest) and tracks a recorded
// sequence frame by frame, started by itself. argv[1]: a sequence folder with ground truth
// (run.sh writes one with the installed `gausshand synth`). Exit 0 when the hand is tracked
// on at least 80 % of the frames within 20 mm mean fingertip error.
#include <cstdio>
#include <memory>
#include <vector>

#include <gausshand/core/shipped_models.h>
#include <gausshand/io/sequence.h>
#include <gausshand/model/hand_model.h>
#include <gausshand/tracker/tracker.h>

using namespace gausshand;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer SEQUENCE_FOLDER\n");
    return 2;
  }
  std::vector<GroundTruthFrame> truth;
  int tracked = 0;
  double sum_mm = 0.0;

  // The README's example.
  HandModel model;
  Status st = LoadHandModel(ShippedModelPath("hand_sog.json"), &model);
  std::unique_ptr<Tracker> tracker;
  if (st.ok()) st = Tracker::Create(model, TrackerOptions(), &tracker);  // loads the shipped forest
  SequenceReader reader;  // or fill a Frame from your camera: depth in metres + intrinsics
  if (st.ok()) st = reader.Open(argv[1]);
  if (st.ok()) st = reader.ReadGroundTruth(&truth);  // (the test's check, below)
  Frame frame;
  for (int i = 0; st.ok() && i < reader.frame_count(); ++i) {
    st = reader.ReadFrame(i, &frame);
    if (!st.ok()) break;
    const TrackResult r = tracker->track(frame);
    if (!r.tracked) continue;
    const Eigen::Vector3d& tip = r.joints.positions[kIndexTip];  // metres, camera frame
    std::printf("frame %d: index tip at %.3f %.3f %.3f m, confidence %.2f\n", i, tip.x(), tip.y(), tip.z(),
                r.confidence);

    // The check: mean fingertip error against the ground truth.
    if (i >= static_cast<int>(truth.size()) || truth[i].hands.empty()) continue;
    double e = 0.0;
    for (int f = 0; f < kNumFingers; ++f) e += (r.fingertips[f] - truth[i].hands[0].joints[FingertipJoints()[f]]).norm();
    sum_mm += 1e3 * e / kNumFingers;
    ++tracked;
  }
  if (!st.ok()) {
    std::fprintf(stderr, "%s\n", st.message().c_str());
    return 1;
  }
  const double mean_mm = tracked ? sum_mm / tracked : 0.0;
  std::printf("tracked %d of %d frames, mean fingertip error %.1f mm\n", tracked, reader.frame_count(), mean_mm);
  return tracked * 10 >= reader.frame_count() * 8 && mean_mm < 20.0 ? 0 : 1;
}
