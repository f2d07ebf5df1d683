#include "py_util.h"

#include <cmath>
#include <cstdint>
#include <sstream>

namespace gausshand::python {

void ThrowIfError(const Status& status, ErrorKind kind) {
  if (status.ok()) return;
  if (kind == ErrorKind::kWrite) {
    PyErr_SetString(PyExc_OSError, status.message().c_str());
    throw py::error_already_set();
  }
  throw py::value_error(status.message());
}

void RequireExists(const std::string& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return;
  const std::string message = path + ": no such " + what;
  PyErr_SetString(PyExc_FileNotFoundError, message.c_str());
  throw py::error_already_set();
}

std::string PathString(const py::handle& path) {
  const py::object fspath = py::module_::import("os").attr("fspath");
  const py::object s = fspath(path);
  if (!py::isinstance<py::str>(s)) throw py::type_error("a path must be str or os.PathLike of str");
  return s.cast<std::string>();
}

py::array_t<double> VectorArray(const double* values, size_t n) {
  py::array_t<double> out(static_cast<py::ssize_t>(n));
  auto a = out.mutable_unchecked<1>();
  for (size_t i = 0; i < n; ++i) a(i) = values[i];
  return out;
}

py::array_t<double> TransformArray(const Eigen::Isometry3d& transform) {
  py::array_t<double> out({4, 4});
  auto a = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a(r, c) = transform.matrix()(r, c);
  return out;
}

namespace {

// A float64 copy of an array-like with the given shape; ValueError naming `name` otherwise.
py::array_t<double> DoubleArray(const py::handle& value, const std::vector<py::ssize_t>& shape, const char* name) {
  py::array_t<double> a;
  try {
    a = py::array_t<double, py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
    a = py::array_t<double>();
  }
  if (!a) throw py::value_error(std::string(name) + ": must be an array of numbers");
  bool same = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t i = 0; same && i < shape.size(); ++i) same = a.shape(i) == shape[i];
  if (!same) {
    std::ostringstream s;
    s << name << ": must have shape (";
    for (size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
    s << (shape.size() == 1 ? ",)" : ")") << ", has (";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
    s << (a.ndim() == 1 ? ",)" : ")");
    throw py::value_error(s.str());
  }
  const double* begin = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(begin[i])) throw py::value_error(std::string(name) + ": must be finite");
  return a;
}

}  // namespace

Eigen::Isometry3d TransformFromArray(const py::handle& array, const char* name) {
  const py::array_t<double> a = DoubleArray(array, {4, 4}, name);
  auto v = a.unchecked<2>();
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v(r, c);
  const Eigen::Matrix3d rotation = m.topLeftCorner<3, 3>();
  if ((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      rotation.determinant() < 0 || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 0)
    throw py::value_error(std::string(name) + ": must be a rigid transform (rotation, translation; last row 0 0 0 1)");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = m;
  return t;
}

Dofs DofsFromArray(const py::handle& array, const char* name) {
  const py::array_t<double> a = DoubleArray(array, {kNumDofs}, name);
  Dofs d;
  for (int i = 0; i < kNumDofs; ++i) d[i] = a.data()[i];
  return d;
}

bool IsUint16Array(const py::handle& array) {
  return py::isinstance<py::array>(array) &&
         py::reinterpret_borrow<py::array>(array).dtype().is(py::dtype::of<uint16_t>());
}

namespace {

template <typename T>
DepthImage ConvertDepth(const py::array& array, double scale) {
  const auto typed = py::reinterpret_borrow<py::array_t<T>>(array);
  const auto v = typed.template unchecked<2>();
  DepthImage depth(static_cast<int>(v.shape(1)), static_cast<int>(v.shape(0)));
  for (py::ssize_t y = 0; y < v.shape(0); ++y)
    for (py::ssize_t x = 0; x < v.shape(1); ++x) {
      const T value = v(y, x);
      if constexpr (std::is_floating_point_v<T>) {
        if (!(std::isfinite(value) && value >= 0)) {
          std::ostringstream s;
          s << "depth: " << (std::isnan(value) ? "NaN" : std::isinf(value) ? "infinite" : "negative")
            << " value at pixel (x=" << x << ", y=" << y << "); depth must be finite metres >= 0, 0 for no data";
          throw py::value_error(s.str());
        }
        depth.at(static_cast<int>(x), static_cast<int>(y)) = static_cast<float>(value);
      } else {
        // As the PNG reader converts (io/png.cc): the unit in double, then float metres.
        depth.at(static_cast<int>(x), static_cast<int>(y)) = static_cast<float>(static_cast<double>(value) * scale);
      }
    }
  return depth;
}

}  // namespace

DepthImage DepthFromArray(const py::handle& handle, double depth_unit_m) {
  if (!py::isinstance<py::array>(handle))
    throw py::value_error("depth: must be a NumPy array (uint16 depth units or float32 metres), not " +
                          py::str(py::type::of(handle)).cast<std::string>());
  const auto array = py::reinterpret_borrow<py::array>(handle);
  if (array.ndim() != 2)
    throw py::value_error("depth: must be a 2-D array (height, width), has " + std::to_string(array.ndim()) +
                          " dimensions");
  if (array.shape(0) == 0 || array.shape(1) == 0) throw py::value_error("depth: the image is empty");
  if (array.shape(0) > 1 << 15 || array.shape(1) > 1 << 15) throw py::value_error("depth: the image is too large");
  const py::dtype dtype = array.dtype();
  if (dtype.is(py::dtype::of<uint16_t>())) return ConvertDepth<uint16_t>(array, depth_unit_m);
  if (dtype.is(py::dtype::of<float>())) return ConvertDepth<float>(array, 1.0);
  if (dtype.is(py::dtype::of<double>())) return ConvertDepth<double>(array, 1.0);
  throw py::value_error("depth: dtype must be uint16 (depth units) or float32 (metres), not " +
                        py::str(static_cast<py::handle>(dtype)).cast<std::string>());
}

namespace {

// intrinsics[key] or intrinsics.key; `required`: ValueError when missing.
py::object Field(const py::handle& intrinsics, const char* key, bool required) {
  if (py::isinstance<py::dict>(intrinsics)) {
    const auto d = py::reinterpret_borrow<py::dict>(intrinsics);
    if (d.contains(key)) return d[key];
  } else if (py::hasattr(intrinsics, key)) {
    return intrinsics.attr(key);
  }
  if (required)
    throw py::value_error(std::string("intrinsics: ") + key +
                          " missing (need fx, fy, cx, cy: a gausshand.Camera, a dict or an object)");
  return py::none();
}

double Number(const py::object& value, const char* key) {
  try {
    return value.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string("intrinsics: ") + key + " must be a number");
  }
}

}  // namespace

Camera CameraFromIntrinsics(const py::handle& intrinsics, int width, int height) {
  Camera camera;
  if (py::isinstance<Camera>(intrinsics)) {
    camera = intrinsics.cast<Camera>();
  } else {
    camera.fx = Number(Field(intrinsics, "fx", true), "fx");
    camera.fy = Number(Field(intrinsics, "fy", true), "fy");
    camera.cx = Number(Field(intrinsics, "cx", true), "cx");
    camera.cy = Number(Field(intrinsics, "cy", true), "cy");
    camera.width = camera.height = 0;
    const py::object w = Field(intrinsics, "width", false), h = Field(intrinsics, "height", false);
    if (!w.is_none()) camera.width = static_cast<int>(Number(w, "width"));
    if (!h.is_none()) camera.height = static_cast<int>(Number(h, "height"));
    const py::object unit = Field(intrinsics, "depth_unit_m", false);
    if (!unit.is_none()) camera.depth_unit_m = Number(unit, "depth_unit_m");
  }
  camera.kind = CameraKind::kDepth;
  if (camera.width == 0 && camera.height == 0) {
    camera.width = width;
    camera.height = height;
  } else if (camera.width != width || camera.height != height) {
    throw py::value_error("depth: the image is " + std::to_string(width) + "x" + std::to_string(height) +
                          " but the camera is " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height));
  }
  std::string error;
  if (!camera.IsValid(&error)) throw py::value_error("intrinsics: " + error);
  return camera;
}

Frame FrameFromArrays(const py::handle& depth, const py::handle& intrinsics, double depth_unit_m, int index,
                      double time_s) {
  if (!py::isinstance<py::array>(depth))
    throw py::value_error("depth: must be a NumPy array (uint16 depth units or float32 metres), not " +
                          py::str(py::type::of(depth)).cast<std::string>());
  const auto array = py::reinterpret_borrow<py::array>(depth);
  const int height = array.ndim() == 2 ? static_cast<int>(array.shape(0)) : 0;
  const int width = array.ndim() == 2 ? static_cast<int>(array.shape(1)) : 0;
  const bool units = IsUint16Array(depth);
  if (!units && depth_unit_m > 0)
    throw py::value_error("depth_unit: applies to uint16 depth only (float depth is in metres)");
  if (!std::isfinite(time_s)) throw py::value_error("time: must be finite");
  Frame frame;
  if (array.ndim() == 2 && width > 0 && height > 0) {
    frame.depth_camera = CameraFromIntrinsics(intrinsics, width, height);
    if (depth_unit_m > 0) frame.depth_camera.depth_unit_m = depth_unit_m;
    if (!(std::isfinite(frame.depth_camera.depth_unit_m) && frame.depth_camera.depth_unit_m > 0))
      throw py::value_error("depth_unit: must be a positive number of metres");
  }
  frame.depth = DepthFromArray(depth, frame.depth_camera.depth_unit_m);
  frame.index = index;
  frame.time_s = time_s;
  ThrowIfError(frame.Validate());
  return frame;
}

py::list EventsList(const PoseRecord& record) {
  py::list events;
  for (const GestureEvent& e : record.events) {
    py::dict d;
    d["type"] = e.type;
    d["name"] = e.name;
    d["hand"] = e.hand;
    d["score"] = e.score ? py::cast(*e.score) : py::none();
    d["frame"] = record.frame;
    d["time"] = record.time_s;
    events.append(d);
  }
  return events;
}

}  // namespace gausshand::python
