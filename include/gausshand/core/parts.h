// Hand-part ids used by per-pixel labels, the random forest and model Gaussians
// (docs/design.md): 0 not hand, 1 forearm, 2 palm, then two per finger, base and tip, thumb to
// little: 3 thumb base, 4 thumb tip, 5 index base, 6 index tip, 7/8 middle, 9/10 ring,
// 11/12 little. "Base" is the proximal phalanx (for the thumb also its metacarpal), "tip"
// the intermediate and distal phalanges (thumb: distal).
#pragma once

#include <array>
#include <string>

namespace gausshand {

constexpr int kNumParts = 13;
enum PartId : int {
  kPartBackground = 0, kPartForearm = 1, kPartPalm = 2,
  kPartThumbBase = 3, kPartThumbTip = 4, kPartIndexBase = 5, kPartIndexTip = 6,
  kPartMiddleBase = 7, kPartMiddleTip = 8, kPartRingBase = 9, kPartRingTip = 10,
  kPartLittleBase = 11, kPartLittleTip = 12,
};

inline const std::array<std::string, kNumParts>& PartNames() {
  static const std::array<std::string, kNumParts> names = {
      "background", "forearm", "palm", "thumb_base", "thumb_tip", "index_base", "index_tip",
      "middle_base", "middle_tip", "ring_base", "ring_tip", "little_base", "little_tip"};
  return names;
}

// Tip part of finger f (0 thumb .. 4 little) and its base part.
inline int TipPart(int finger) { return 4 + 2 * finger; }
inline int BasePart(int finger) { return 3 + 2 * finger; }
// Finger of a part id, or -1 for background, forearm and palm.
inline int FingerOfPart(int part) { return part >= 3 && part < kNumParts ? (part - 3) / 2 : -1; }

}  // namespace gausshand
