// Shared pieces of the Python bindings (docs/python.md): how a library Status becomes a
// Python exception, NumPy arrays in and out, paths, and the conversion of depth images and
// intrinsics given from Python into the library's Frame and Camera.
//
// Errors (docs/python.md, "Errors"): ValueError for bad arguments and malformed files,
// FileNotFoundError (an OSError) for a named path that does not exist, OSError for an output
// that could not be written, each with the library's one-line message. Nothing here aborts
// on bad input: every precondition of a library call is checked before the call.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/io/poses.h"
#include "gausshand/skeleton/joints.h"

namespace gausshand::python {

namespace py = pybind11;

enum class ErrorKind {
  kValue,  // ValueError: bad arguments, malformed input or files
  kWrite,  // OSError: an output could not be written
};

// Raises the Python exception of `kind` with status.message() when the status is an error.
// Call with the GIL held.
void ThrowIfError(const Status& status, ErrorKind kind = ErrorKind::kValue);
// Raises FileNotFoundError("<path>: no such <what>") when `path` does not exist.
void RequireExists(const std::string& path, const char* what);
// A path argument: str or os.PathLike, as a string.
std::string PathString(const py::handle& path);

// Arrays out (copies, float64): (N, 3) points, (N, 4) quaternions [x, y, z, w], (N,) values.
template <size_t N>
py::array_t<double> PointsArray(const std::array<Eigen::Vector3d, N>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(N), static_cast<py::ssize_t>(3)});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < N; ++i)
    for (int k = 0; k < 3; ++k) a(i, k) = points[i][k];
  return out;
}
template <size_t N>
py::array_t<double> QuaternionsArray(const std::array<Eigen::Quaterniond, N>& q) {
  py::array_t<double> out({static_cast<py::ssize_t>(N), static_cast<py::ssize_t>(4)});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < N; ++i) {
    a(i, 0) = q[i].x();
    a(i, 1) = q[i].y();
    a(i, 2) = q[i].z();
    a(i, 3) = q[i].w();
  }
  return out;
}
py::array_t<double> VectorArray(const double* values, size_t n);
// A 4x4 matrix of a rigid transform.
py::array_t<double> TransformArray(const Eigen::Isometry3d& transform);
// A 4x4 array-like as a rigid transform (rotation orthonormal within 1e-6, last row 0 0 0 1).
Eigen::Isometry3d TransformFromArray(const py::handle& array, const char* name);
// A 1-D array-like of kNumDofs finite numbers.
Dofs DofsFromArray(const py::handle& array, const char* name);

// The depth image of a NumPy array: (height, width) uint16 in units of `depth_unit_m`
// metres (0 = no data) or float32 / float64 in metres; any strides. ValueError for another
// dtype or shape, an empty image, or (float) a NaN, infinite or negative value, naming the
// first such pixel.
DepthImage DepthFromArray(const py::handle& array, double depth_unit_m);
// True when `array` is a uint16 array (depth units, not metres).
bool IsUint16Array(const py::handle& array);

// A camera from a Camera object, or a dict / object with fx, fy, cx, cy (and optionally
// width, height, depth_unit_m, name); width and height 0 (not given) are taken from the
// image (`width` x `height`), else they must match it. ValueError naming what is missing
// or invalid.
Camera CameraFromIntrinsics(const py::handle& intrinsics, int width, int height);

// A Frame from a depth array and intrinsics (the two above); `depth_unit_m` <= 0: the
// camera's own depth_unit_m (default 0.001, millimetres) for uint16 depth; a unit given for
// float depth is a ValueError.
Frame FrameFromArrays(const py::handle& depth, const py::handle& intrinsics, double depth_unit_m, int index,
                      double time_s);

// The record's events and a hand's gestures as plain Python values.
py::list EventsList(const PoseRecord& record);

}  // namespace gausshand::python
