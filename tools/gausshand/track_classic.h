// `gausshand track SEQ --out DIR --method classic`: the classical contour mode
// (classic/classic_tracker.h, docs/two_hands.md "Classical mode") over a sequence folder.
// Writes DIR/poses.jsonl with one hand per frame where one is found (with `hands` > 1 every
// established hand found, by ClassicHandsTracker, each with its id and label; "skeleton": false,
// "palm", "fingertips", the classical gestures and their events; ../shared/FORMATS.md
// "Tracker output") and DIR/summary.json; with `overlay`, DIR/overlay/NNNNNN.png pictures
// of the contour, the curvature candidates, the fingertips and the palm circle.
#pragma once

#include <string>

#include "gausshand/core/status.h"

namespace gausshand::cli {

struct ClassicTrackRun {
  std::string sequence;
  std::string out;
  bool overlay = false;
  bool independent = false;  // every frame a fresh start (the gesture filters reset)
  bool gestures = true;      // false: no gestures or events (--gestures off)
  int max_frames = -1;
  int hands = 1;  // > 1: ClassicHandsTracker (hand finding, identities, labels)
  bool quiet = false;
};

Status RunClassicTrack(const ClassicTrackRun& run);

}  // namespace gausshand::cli
