// Kinect v1 constants shared by the kinect1 backend and its test helper that writes
// fakenect recordings (tests/sources/fakenect_recording.h): the raw 11-bit depth and its
// conversion to metres, the device clock, and the default intrinsics.
#pragma once

#include <cmath>
#include <cstdint>

namespace gausshand {
namespace kinect {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
// The raw 11-bit value of "no data".
constexpr int kRawNoData = 2047;
// Frame timestamps count a 60 MHz clock (32 bits, wrapping); depth runs at 30 Hz.
constexpr double kTicksPerSecond = 60e6;
constexpr double kFramesPerSecond = 30.0;
// Depths beyond this are no data (the fit below diverges towards raw 1092).
constexpr double kMaxDepthM = 10.0;

// Raw 11-bit disparity to depth in metres, the fit libfreenect's examples use
// (S. Magnenat): z = 0.1236 tan(raw / 2842.5 + 1.1863). 0 for no data or out of range.
inline double RawToMetres(int raw) {
  if (raw < 0 || raw >= kRawNoData) return 0.0;
  const double angle = raw / 2842.5 + 1.1863;
  if (angle >= 1.5707963267948966) return 0.0;
  const double z = 0.1236 * std::tan(angle);
  return z > 0.0 && z <= kMaxDepthM ? z : 0.0;
}

// The inverse, rounded to the nearest raw value: raw = 2842.5 (atan(z / 0.1236) - 1.1863),
// clamped to 0..2046; kRawNoData for z <= 0 or beyond kMaxDepthM.
inline int MetresToRaw(double z_m) {
  if (!(z_m > 0.0) || z_m > kMaxDepthM) return kRawNoData;
  const long raw = std::lround(2842.5 * (std::atan(z_m / 0.1236) - 1.1863));
  return static_cast<int>(raw < 0 ? 0 : (raw > kRawNoData - 1 ? kRawNoData - 1 : raw));
}

// Intrinsics of the 640x480 depth image as libfreenect's freenect_camera_to_world computes
// them from the device's zero-plane data: f = reference_distance / (2 reference_pixel_size)
// (the pixel size is of the 1280x1024 sensor image, hence the 2), principal point at
// (320, 240). Defaults: the values a Kinect v1 reports (120 mm, 0.1042 mm), f = 575.8 px,
// used when the device gives none (libfreenect's playback library, fakenect).
constexpr double kDefaultReferenceDistanceMm = 120.0;
constexpr double kDefaultReferencePixelSizeMm = 0.1042;
inline double FocalLengthPx(double reference_distance_mm, double reference_pixel_size_mm) {
  return reference_distance_mm / (2.0 * reference_pixel_size_mm);
}
constexpr double kCx = 320.0;
constexpr double kCy = 240.0;

}  // namespace kinect
}  // namespace gausshand
