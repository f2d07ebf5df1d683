#include "gausshand/image/hand_evidence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "gausshand/core/status.h"

namespace gausshand {

bool HandEvidenceOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    return Invalid(error, std::string("hand evidence options: ") + m);
  };
  if (!(min_area_m2 >= 0 && max_area_m2 > min_area_m2))
    return fail("need 0 <= min_area_m2 < max_area_m2");
  if (!(min_palm_radius_m >= 0 && max_palm_radius_m > min_palm_radius_m))
    return fail("need 0 <= min_palm_radius_m < max_palm_radius_m");
  if (!(palm_disc_factor >= 1 && palm_disc_factor < 5))
    return fail("palm_disc_factor must be in [1, 5)");
  if (!(min_finger_width_m >= 0 && max_finger_width_m > min_finger_width_m))
    return fail("need 0 <= min_finger_width_m < max_finger_width_m");
  if (finger_rings < 2 || finger_rings > 32 || !(finger_ring_step > 0))
    return fail("need 2..32 finger_rings, finger_ring_step > 0");
  if (finger_min_rings < 1 || finger_min_rings > finger_rings)
    return fail("need 1 <= finger_min_rings <= finger_rings");
  if (max_counted_fingers < 0) return fail("max_counted_fingers must be >= 0");
  if (!(min_forearm_fraction >= 0 && max_forearm_fraction > min_forearm_fraction &&
        max_forearm_fraction <= 1))
    return fail("need 0 <= min_forearm_fraction < max_forearm_fraction <= 1");
  if (!(continuity_sigma_m > 0)) return fail("continuity_sigma_m must be positive");
  if (!(max_plane_contact >= 0 && max_plane_contact <= 1)) return fail("max_plane_contact must be in [0, 1]");
  if (!(plane_contact_jump_m > 0)) return fail("plane_contact_jump_m must be positive");
  if (!(border_contact_free >= 0 && border_contact_span > 0))
    return fail("need border_contact_free >= 0 < border_contact_span");
  for (double w : {finger_weight, forearm_weight, continuity_weight, border_weight})
    if (!(w >= 0 && std::isfinite(w))) return fail("weights must be finite and >= 0");
  return true;
}

std::string HandEvidence::Describe() const {
  char line[256];
  std::snprintf(line, sizeof(line),
                "score %.2f: %d px, area %.4f m^2, palm radius %.1f cm, %d fingers, forearm %.2f, "
                "border %.2f, plane contact %.2f, "
                "continuity %.2f%s",
                score, pixel_count, area_m2, 100 * palm_radius_m, fingers, forearm_fraction,
                border_contact, plane_contact, continuity, within_limits ? "" : " (outside the size limits)");
  return line;
}

namespace {

constexpr int kInside = std::numeric_limits<int>::max() / 2;  // a grid cell inside the region

// The size measurements of the region (pixel count, area, centroid, border contact,
// forearm fraction) into *s; its pixel box and mean depth.
void MeasureRegion(const DepthImage& depth, const Camera& camera, const std::vector<int>& pixels, int step,
                   int removed_pixels, HandEvidence* s, int box[4], double* z_mean) {
  const int w = depth.width, h = depth.height;
  s->pixel_count = static_cast<int>(pixels.size()) * step * step;
  int x0 = w, y0 = h, x1 = -1, y1 = -1, border = 0;
  double area = 0, z_sum = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const double inv_fxfy = 1.0 / (camera.fx * camera.fy);
  const double inv_fx = 1.0 / camera.fx, inv_fy = 1.0 / camera.fy;
  for (int p : pixels) {
    const int y = p / w, x = p - y * w;
    const double z = depth.data[p];
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
    border += x < step || y < step || x >= w - step || y >= h - step;
    area += z * z * inv_fxfy;
    z_sum += z;
    sum += Eigen::Vector3d((x - camera.cx) * z * inv_fx, (y - camera.cy) * z * inv_fy, z);
  }
  const double n = static_cast<double>(pixels.size());
  *z_mean = z_sum / n;
  s->area_m2 = area * step * step;
  s->centroid_m = sum / n;
  // Border pixels per pixel of half perimeter (with step 2 each sample stands for two).
  s->border_contact = border * step / static_cast<double>((x1 - x0 + step) + (y1 - y0 + step));
  s->forearm_fraction = removed_pixels / (n + removed_pixels);
  box[0] = x0;
  box[1] = y0;
  box[2] = x1;
  box[3] = y1;
}

// The score of measured evidence within the limits.
double Score(const HandEvidence& s, const HandEvidenceOptions& options) {
  const double b =
      std::clamp((s.border_contact - options.border_contact_free) / options.border_contact_span, 0.0, 1.0);
  return options.finger_weight * std::min(s.fingers, options.max_counted_fingers) +
         (s.forearm_fraction >= options.min_forearm_fraction && s.forearm_fraction <= options.max_forearm_fraction &&
                  s.plane_contact <= options.max_plane_contact
              ? options.forearm_weight
              : 0.0) +
         options.continuity_weight * s.continuity - options.border_weight * b;
}

}  // namespace

void HandEvidenceMeter::Measure(const DepthImage& depth, const Camera& camera,
                                const std::vector<int>& pixels, int step, int removed_pixels,
                                const Eigen::Vector3d* expected_centre_m,
                                const HandEvidenceOptions& options, HandEvidence* evidence,
                                const DepthImage* removed_by_planes) {
  GH_CHECK(evidence != nullptr && !pixels.empty(), "hand evidence: no pixels or no output");
  GH_CHECK(step == 1 || step == 2, "hand evidence: step must be 1 or 2");
  const int w = depth.width;
  HandEvidence s;
  int box[4];
  double z_mean = 0.0;
  MeasureRegion(depth, camera, pixels, step, removed_pixels, &s, box, &z_mean);
  const int x0 = box[0], y0 = box[1], x1 = box[2], y1 = box[3];

  // 2x2 grid over the bounding box with a one-cell empty margin; chamfer 3-4 distances.
  const int gw = (x1 - x0) / 2 + 3, gh = (y1 - y0) / 2 + 3;
  grid_.assign(static_cast<size_t>(gw) * gh, 0);
  for (int p : pixels) {
    const int y = p / w, x = p - y * w;
    grid_[static_cast<size_t>((y - y0) / 2 + 1) * gw + (x - x0) / 2 + 1] = kInside;
  }
  if (removed_by_planes != nullptr)
    s.plane_contact = PlaneContact(depth, *removed_by_planes, x0, y0, gw, gh, options.plane_contact_jump_m);
  int best = 0;
  const int best_cell = CloseAndChamfer(gw, gh, &best);
  const double focal = 0.5 * (camera.fx + camera.fy);
  const double cell_m = 2.0 * z_mean / focal;
  s.palm_radius_m = best / 3.0 * cell_m;
  const int pcx = best_cell % gw, pcy = best_cell / gw;
  s.palm_centre_m =
      camera.Unproject(x0 + 2.0 * (pcx - 1) + 0.5, y0 + 2.0 * (pcy - 1) + 0.5, z_mean);

  s.within_limits = s.area_m2 >= options.min_area_m2 && s.area_m2 <= options.max_area_m2 &&
                    s.palm_radius_m >= options.min_palm_radius_m &&
                    s.palm_radius_m <= options.max_palm_radius_m;
  if (!s.within_limits) {
    s.score = -std::numeric_limits<double>::infinity();
    *evidence = s;
    return;
  }
  s.fingers = CountFingers(s.palm_radius_m, pcx, pcy, gw, gh, cell_m, options);
  if (expected_centre_m != nullptr) {
    const double d2 = (s.centroid_m - *expected_centre_m).squaredNorm();
    s.continuity = std::exp(-0.5 * d2 / (options.continuity_sigma_m * options.continuity_sigma_m));
  }
  s.score = Score(s, options);
  *evidence = s;
}

double HandEvidenceMeter::PlaneContact(const DepthImage& depth, const DepthImage& removed_by_planes, int x0, int y0,
                                       int gw, int gh, double plane_contact_jump_m) const {
  const int w = depth.width, h = depth.height;
  int outline = 0, contact = 0;
  for (int gy = 1; gy < gh - 1; ++gy)
    for (int gx = 1; gx < gw - 1; ++gx) {
      const size_t i = static_cast<size_t>(gy) * gw + gx;
      if (!grid_[i] || (grid_[i - 1] && grid_[i + 1] && grid_[i - gw] && grid_[i + gw])) continue;
      ++outline;
      const int px = x0 + 2 * (gx - 1), py = y0 + 2 * (gy - 1);
      // The cell's depth: one of its region pixels (a cell holds up to 2x2).
      float zc = 0.0f;
      for (int k = 0; k < 4 && zc <= 0.0f; ++k) {
        const int x = px + (k & 1), y = py + (k >> 1);
        if (x < w && y < h) zc = depth.data[static_cast<size_t>(y) * w + x];
      }
      const float jump = static_cast<float>(plane_contact_jump_m);
      bool touches = false;
      for (int y = std::max(0, py - 2); y <= std::min(h - 1, py + 3) && !touches; ++y)
        for (int x = std::max(0, px - 2); x <= std::min(w - 1, px + 3); ++x) {
          const float zr = removed_by_planes.data[static_cast<size_t>(y) * w + x];
          if (zr > 0.0f && std::abs(zr - zc) <= jump) {
            touches = true;
            break;
          }
        }
      contact += touches;
    }
  return outline > 0 ? static_cast<double>(contact) / outline : 0.0;
}

int HandEvidenceMeter::CloseAndChamfer(int gw, int gh, int* best_distance) {
  // Closing (3x3 dilation, then erosion) fills one-cell holes and cracks: missing depth
  // inside the hand (sensor dropouts, gaps between rendered blobs) is not an edge.
  closed_.assign(grid_.size(), 0);
  for (int y = 1; y < gh - 1; ++y)
    for (int x = 1; x < gw - 1; ++x) {
      const size_t i = static_cast<size_t>(y) * gw + x;
      closed_[i] = grid_[i] | grid_[i - 1] | grid_[i + 1] | grid_[i - gw] | grid_[i + gw] |
                   grid_[i - gw - 1] | grid_[i - gw + 1] | grid_[i + gw - 1] | grid_[i + gw + 1];
    }
  for (int y = 1; y < gh - 1; ++y)
    for (int x = 1; x < gw - 1; ++x) {
      const size_t i = static_cast<size_t>(y) * gw + x;
      if (grid_[i] || !closed_[i]) continue;
      if (closed_[i - 1] && closed_[i + 1] && closed_[i - gw] && closed_[i + gw] &&
          closed_[i - gw - 1] && closed_[i - gw + 1] && closed_[i + gw - 1] && closed_[i + gw + 1])
        grid_[i] = kInside;
    }
  for (int y = 1; y < gh - 1; ++y)
    for (int x = 1; x < gw - 1; ++x) {
      int& d = grid_[static_cast<size_t>(y) * gw + x];
      if (d == 0) continue;
      const int* up = &grid_[static_cast<size_t>(y - 1) * gw + x];
      d = std::min(
          {d, grid_[static_cast<size_t>(y) * gw + x - 1] + 3, up[-1] + 4, up[0] + 3, up[1] + 4});
    }
  int best = 0, best_cell = 0;
  for (int y = gh - 2; y >= 1; --y)
    for (int x = gw - 2; x >= 1; --x) {
      const size_t i = static_cast<size_t>(y) * gw + x;
      int& d = grid_[i];
      if (d == 0) continue;
      const int* down = &grid_[i + gw];
      d = std::min({d, grid_[i + 1] + 3, down[-1] + 4, down[0] + 3, down[1] + 4});
      if (d > best) {
        best = d;
        best_cell = static_cast<int>(i);
      }
    }
  *best_distance = best;
  return best_cell;
}

int HandEvidenceMeter::CountFingers(double palm_radius_m, int pcx, int pcy, int gw, int gh, double cell_m,
                                    const HandEvidenceOptions& options) {
  // Fingers: narrow arcs of the region on circles about the palm centre, at radii from
  // palm_disc_factor palm radii outwards in steps of finger_ring_step palm radii; a finger
  // crosses several circles, a corner of a box or a cup one at most.
  const int num_rings = options.finger_rings;
  ring_counts_.assign(num_rings, 0);
  for (int k = 0; k < num_rings; ++k) {
    const double radius_m = palm_radius_m * (options.palm_disc_factor + options.finger_ring_step * k);
    const double radius_cells = radius_m / cell_m;
    const int samples = std::max(16, static_cast<int>(std::ceil(2.0 * M_PI * radius_cells * 2.0)));
    const double step_m = 2.0 * M_PI * radius_m / samples;
    // The circle's samples (inside the region or not), by an incremental rotation.
    ring_inside_.resize(samples);
    const double c1 = std::cos(2.0 * M_PI / samples), s1 = std::sin(2.0 * M_PI / samples);
    double cx = radius_cells, cy = 0.0;
    int first_out = -1;
    for (int j = 0; j < samples; ++j) {
      const int gx = static_cast<int>(std::floor(pcx + cx + 0.5)),
                gy = static_cast<int>(std::floor(pcy + cy + 0.5));
      const bool in =
          gx >= 0 && gy >= 0 && gx < gw && gy < gh && grid_[static_cast<size_t>(gy) * gw + gx] != 0;
      ring_inside_[j] = in;
      if (!in && first_out < 0) first_out = j;
      const double nx = c1 * cx - s1 * cy;
      cy = s1 * cx + c1 * cy;
      cx = nx;
    }
    if (first_out < 0) continue;  // the circle lies inside the region: no fingers there
    // From an outside sample on, so that every arc is seen whole.
    int run = 0;
    for (int j = 1; j <= samples; ++j) {
      if (ring_inside_[(first_out + j) % samples]) {
        ++run;
        continue;
      }
      const double width_m = run * step_m;
      if (run > 0 && width_m >= options.min_finger_width_m && width_m <= options.max_finger_width_m)
        ++ring_counts_[k];
      run = 0;
    }
  }
  // A finger crosses finger_min_rings neighbouring circles.
  const int span = options.finger_min_rings;
  int fingers = 0;
  for (int k = 0; k + span <= num_rings; ++k)
    fingers = std::max(fingers, *std::min_element(ring_counts_.begin() + k, ring_counts_.begin() + k + span));
  return fingers;
}

}  // namespace gausshand
