// Camera, Frame, ColorView, Sequence, Hand, PoseRecord and the poses.jsonl functions of the
// Python module (docs/python.md, "API").
#include <pybind11/stl.h>

#include "bindings.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/sources/frame_source.h"
#include "py_util.h"

namespace gausshand::python {
namespace {

static_assert(sizeof(Rgb) == 3, "ColorImage pixels are packed RGB bytes (viewed as (h, w, 3) uint8)");

// A read-only NumPy view of `data` kept alive by `owner` (the Python object holding it).
template <typename T>
py::array ReadOnlyView(const std::vector<py::ssize_t>& shape, const std::vector<py::ssize_t>& strides,
                       const T* data, const py::object& owner) {
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

std::string CameraRepr(const Camera& c) {
  char text[256];
  std::snprintf(text, sizeof(text), "Camera('%s', %dx%d, fx=%.6g, fy=%.6g, cx=%.6g, cy=%.6g", c.name.c_str(), c.width,
                c.height, c.fx, c.fy, c.cx, c.cy);
  std::string s = text;
  if (c.kind == CameraKind::kDepth) {
    std::snprintf(text, sizeof(text), ", depth_unit_m=%.6g", c.depth_unit_m);
    s += text;
  }
  return s + ")";
}

struct Sequence {
  SequenceReader reader;
};

int CheckedIndex(int i, int n) {
  const int j = i < 0 ? i + n : i;
  if (j < 0 || j >= n)
    throw py::index_error("frame " + std::to_string(i) + " out of range (the sequence has " + std::to_string(n) +
                          " frames)");
  return j;
}

py::list GroundTruthList(const std::vector<GroundTruthFrame>& frames) {
  py::list out;
  for (const GroundTruthFrame& f : frames) {
    py::dict d;
    d["frame"] = f.frame;
    d["gesture"] = f.gesture ? py::cast(*f.gesture) : py::none();
    py::list hands;
    for (const GroundTruthHand& h : f.hands) {
      py::dict hd;
      hd["handedness"] = h.handedness;
      hd["joints"] = PointsArray(h.joints);
      hd["dofs"] = h.has_dofs ? py::object(VectorArray(h.dofs.data(), kNumDofs)) : py::none();
      hands.append(hd);
    }
    d["hands"] = hands;
    out.append(d);
  }
  return out;
}

void BindCameraAndFrame(py::module_& m) {
  py::class_<Camera>(m, "Camera",
                     "A pinhole camera: intrinsics in pixels, size, depth unit (metres per depth-image unit) "
                     "and world_from_camera (4x4). OpenCV axes: +x right, +y down, +z forward.")
      .def(py::init([](double fx, double fy, double cx, double cy, int width, int height, double depth_unit_m,
                       const std::string& name, const py::object& world_from_camera) {
             Camera c{name, CameraKind::kDepth, width, height, fx, fy, cx, cy, depth_unit_m,
                      Eigen::Isometry3d::Identity()};
             if (!world_from_camera.is_none()) c.world_from_camera = TransformFromArray(world_from_camera, "world_from_camera");
             std::string error;
             // width = height = 0: the size of the image it is used with (Tracker.track, Frame).
             Camera sized = c;
             if (width == 0 && height == 0) sized.width = sized.height = 1;
             if (!sized.IsValid(&error)) throw py::value_error(error);
             return c;
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width") = 0, py::arg("height") = 0,
           py::arg("depth_unit_m") = 0.001, py::arg("name") = "depth", py::arg("world_from_camera") = py::none())
      .def_readwrite("name", &Camera::name)
      .def_property_readonly("kind", [](const Camera& c) { return c.kind == CameraKind::kDepth ? "depth" : "color"; })
      .def_readwrite("width", &Camera::width)
      .def_readwrite("height", &Camera::height)
      .def_readwrite("fx", &Camera::fx)
      .def_readwrite("fy", &Camera::fy)
      .def_readwrite("cx", &Camera::cx)
      .def_readwrite("cy", &Camera::cy)
      .def_readwrite("depth_unit_m", &Camera::depth_unit_m)
      .def_property(
          "world_from_camera", [](const Camera& c) { return TransformArray(c.world_from_camera); },
          [](Camera& c, const py::object& t) { c.world_from_camera = TransformFromArray(t, "world_from_camera"); })
      .def(
          "project",
          [](const Camera& c, const py::object& point) {
            const py::array_t<double> p = py::array_t<double, py::array::forcecast>::ensure(point);
            if (!p || p.size() != 3) throw py::value_error("point: must be 3 numbers (metres, camera frame)");
            const Eigen::Vector3d x(p.data()[0], p.data()[1], p.data()[2]);
            if (!(x.z() > 0)) throw py::value_error("point: z must be > 0");
            const Eigen::Vector2d uv = c.Project(x);
            return py::make_tuple(uv.x(), uv.y());
          },
          py::arg("point"), "Pixel (u, v) of a camera-frame point (metres, z > 0).")
      .def(
          "unproject",
          [](const Camera& c, double u, double v, double z) {
            const Eigen::Vector3d x = c.Unproject(u, v, z);
            return VectorArray(x.data(), 3);
          },
          py::arg("u"), py::arg("v"), py::arg("z"), "Camera-frame point (metres) at pixel (u, v) and depth z.")
      .def("__repr__", &CameraRepr);

  py::class_<ColorView>(m, "ColorView", "A colour camera's image of a frame: camera and image ((h, w, 3) uint8 RGB).")
      .def_readonly("camera", &ColorView::camera)
      .def_property_readonly("image", [](const py::object& self) {
        const ColorView& v = self.cast<const ColorView&>();
        return ReadOnlyView<uint8_t>({v.image.height, v.image.width, 3}, {3 * v.image.width, 3, 1},
                                     reinterpret_cast<const uint8_t*>(v.image.data.data()), self);
      });

  py::class_<Frame>(m, "Frame",
                    "One depth frame: depth ((h, w) float32 metres, 0 = no data, read-only), its camera, index, "
                    "time (seconds), colour views.")
      .def(py::init([](const py::object& depth, const py::object& intrinsics, const py::object& depth_unit, int index,
                       double time) {
             return FrameFromArrays(depth, intrinsics, depth_unit.is_none() ? 0.0 : depth_unit.cast<double>(), index,
                                    time);
           }),
           py::arg("depth"), py::arg("intrinsics"), py::arg("depth_unit") = py::none(), py::arg("index") = 0,
           py::arg("time") = 0.0,
           "A frame from a NumPy depth image: uint16 in depth units (depth_unit metres each, default the "
           "camera's depth_unit_m, 0.001 = mm) or float32 metres; intrinsics a Camera or a dict/object with "
           "fx, fy, cx, cy.")
      .def_readwrite("index", &Frame::index)
      .def_readwrite("time", &Frame::time_s)
      .def_readonly("camera", &Frame::depth_camera)
      .def_property_readonly("width", [](const Frame& f) { return f.depth.width; })
      .def_property_readonly("height", [](const Frame& f) { return f.depth.height; })
      .def_property_readonly("depth",
                             [](const py::object& self) {
                               const Frame& f = self.cast<const Frame&>();
                               return ReadOnlyView<float>({f.depth.height, f.depth.width},
                                                          {static_cast<py::ssize_t>(sizeof(float)) * f.depth.width,
                                                           static_cast<py::ssize_t>(sizeof(float))},
                                                          f.depth.data.data(), self);
                             })
      .def_readonly("color_views", &Frame::color_views)
      .def("__repr__", [](const Frame& f) {
        return "Frame(index=" + std::to_string(f.index) + ", time=" + std::to_string(f.time_s) + ", " +
               std::to_string(f.depth.width) + "x" + std::to_string(f.depth.height) + ", " +
               std::to_string(f.color_views.size()) + " colour views)";
      });
}

void BindSequence(py::module_& m) {
  py::class_<Sequence>(m, "Sequence",
                       "A sequence folder (docs/sequences.md), opened by read_sequence: len(seq), seq[i] -> Frame "
                       "(read from disk on each access), iteration.")
      .def("__len__", [](const Sequence& s) { return s.reader.frame_count(); })
      .def(
          "__getitem__",
          [](const Sequence& s, int i) {
            const int index = CheckedIndex(i, s.reader.frame_count());
            Frame frame;
            Status status;
            {
              py::gil_scoped_release release;
              status = s.reader.ReadFrame(index, &frame);
            }
            ThrowIfError(status);
            return frame;
          },
          py::arg("i"))
      .def_property_readonly("folder", [](const Sequence& s) { return s.reader.folder(); })
      .def_property_readonly("fps", [](const Sequence& s) { return s.reader.info().fps; })
      .def_property_readonly("handedness", [](const Sequence& s) { return s.reader.info().handedness; })
      .def_property_readonly("camera", [](const Sequence& s) { return s.reader.info().depth_camera(); })
      .def_property_readonly("cameras", [](const Sequence& s) { return s.reader.info().cameras; })
      .def_property_readonly("has_ground_truth", [](const Sequence& s) { return s.reader.HasGroundTruth(); })
      .def_property_readonly("has_labels", [](const Sequence& s) { return s.reader.HasLabels(); })
      .def(
          "ground_truth",
          [](const Sequence& s) {
            RequireExists(s.reader.folder() + "/groundtruth.jsonl", "file (the sequence has no ground truth)");
            std::vector<GroundTruthFrame> frames;
            ThrowIfError(s.reader.ReadGroundTruth(&frames));
            return GroundTruthList(frames);
          },
          "groundtruth.jsonl: per frame a dict {frame, gesture, hands: [{handedness, joints (26, 3) metres, "
          "dofs (26,) or None}]}, in the sequence's world frame.")
      .def(
          "labels",
          [](const Sequence& s, int i) {
            const int index = CheckedIndex(i, s.reader.frame_count());
            RequireExists(s.reader.LabelsPath(index), "file (the sequence has no labels)");
            LabelImage labels;
            ThrowIfError(s.reader.ReadLabels(index, &labels));
            py::array_t<uint8_t> out({labels.height, labels.width});
            std::copy(labels.data.begin(), labels.data.end(), out.mutable_data());
            return out;
          },
          py::arg("i"), "labels/NNNNNN.png of frame i: (h, w) uint8 hand-part ids (synthetic sequences).")
      .def("__repr__", [](const Sequence& s) {
        return "Sequence('" + s.reader.folder() + "', " + std::to_string(s.reader.frame_count()) + " frames)";
      });

  m.def(
      "read_sequence",
      [](const py::object& folder) {
        const std::string path = PathString(folder);
        RequireExists(path, "sequence folder");
        Sequence s;
        ThrowIfError(s.reader.Open(path));
        return s;
      },
      py::arg("folder"), "Opens a sequence folder (sequence.json, depth/...); frames are read on access.");
}

void BindRecords(py::module_& m) {
  py::class_<TrackedHand>(m, "Hand",
                          "A tracked hand as poses.jsonl has it (world frame of the frame's camera; the depth "
                          "camera's frame when its world_from_camera is the identity): joints (26, 3) metres, "
                          "rotations (26, 4) [x, y, z, w], radii (26,) metres, dofs (26,), OpenXR joint order.")
      .def_readonly("id", &TrackedHand::id)
      .def_readonly("handedness", &TrackedHand::handedness)
      .def_readonly("tracked", &TrackedHand::tracked)
      .def_readonly("confidence", &TrackedHand::confidence)
      .def_property_readonly("joints", [](const TrackedHand& h) { return PointsArray(h.joints); })
      .def_property_readonly("rotations", [](const TrackedHand& h) { return QuaternionsArray(h.joint_rotations); })
      .def_property_readonly("radii", [](const TrackedHand& h) { return VectorArray(h.joint_radii.data(), kNumJoints); })
      .def_property_readonly("dofs", [](const TrackedHand& h) { return VectorArray(h.dofs.data(), kNumDofs); })
      .def_property_readonly("fingertips",
                             [](const TrackedHand& h) {
                               std::array<Eigen::Vector3d, kNumFingers> tips;
                               for (int f = 0; f < kNumFingers; ++f) tips[f] = h.joints[FingertipJoints()[f]];
                               return PointsArray(tips);
                             })
      .def_property_readonly("gestures",
                             [](const TrackedHand& h) {
                               std::vector<std::string> active;
                               for (const GestureScore& g : h.gestures)
                                 if (g.active) active.push_back(g.name);
                               return active;
                             })
      .def_property_readonly("gesture_scores",
                             [](const TrackedHand& h) {
                               py::dict d;
                               for (const GestureScore& g : h.gestures) d[py::str(g.name)] = g.score;
                               return d;
                             })
      .def_readonly("confidence_cues", &TrackedHand::confidence_cues)
      .def("__repr__", [](const TrackedHand& h) {
        char text[160];
        std::snprintf(text, sizeof(text), "Hand(id=%d, %s, tracked=%s, confidence=%.3f)", h.id, h.handedness.c_str(),
                      h.tracked ? "True" : "False", h.confidence);
        return std::string(text);
      });

  py::class_<PoseRecord>(m, "PoseRecord", "One line of poses.jsonl: frame, time, hands, events, timing_ms.")
      .def_readonly("frame", &PoseRecord::frame)
      .def_readonly("time", &PoseRecord::time_s)
      .def_readonly("hands", &PoseRecord::hands)
      .def_property_readonly("events", [](const PoseRecord& r) { return EventsList(r); })
      .def_readonly("timing_ms", &PoseRecord::timing_ms)
      .def(
          "to_json",
          [](const PoseRecord& r) {
            std::string line;
            ThrowIfError(FormatPoseRecord(r, &line));
            return line;
          },
          "The record as its poses.jsonl line.")
      .def("__repr__", [](const PoseRecord& r) {
        return "PoseRecord(frame=" + std::to_string(r.frame) + ", " + std::to_string(r.hands.size()) + " hands, " +
               std::to_string(r.events.size()) + " events)";
      });

  m.def(
      "read_poses", [](const py::object& path) { return RecordsFrom(path, "path"); }, py::arg("path"),
      "Reads poses.jsonl (or the folder holding it): a list of PoseRecord.");
  m.def(
      "write_poses",
      [](const py::object& path, const py::object& records) {
        const std::vector<PoseRecord> list = RecordsFrom(records, "records");
        ThrowIfError(WritePosesJsonl(PathString(path), list), ErrorKind::kWrite);
      },
      py::arg("path"), py::arg("records"),
      "Writes PoseRecord / TrackResult objects as poses.jsonl (atomically).");
  m.attr("JOINT_NAMES") = py::cast(std::vector<std::string>(JointNames().begin(), JointNames().end()));
}

// A FrameSource (sources/frame_source.h) as a Python iterator of Frames.
struct Source {
  std::unique_ptr<FrameSource> source;
};

void BindSources(py::module_& m) {
  py::class_<Source>(m, "Source",
                     "A frame source opened by open_source: iterate it for Frames (next() waits for a live "
                     "frame with the GIL released); close() or a with-block stops it.")
      .def("__iter__", [](const py::object& self) { return self; })
      .def("__next__",
           [](Source& s) {
             if (!s.source || s.source->finished()) throw py::stop_iteration();
             // A source may deliver its last frame and be finished() at once (the sequence
             // source), or return Ok with finished() and no frame (a camera unplugged).
             Frame frame;
             frame.index = -1;
             Status status;
             {
               py::gil_scoped_release release;
               status = s.source->Next(&frame);
             }
             ThrowIfError(status);
             if (frame.index < 0) throw py::stop_iteration();
             return frame;
           })
      .def_property_readonly("description", [](const Source& s) { return s.source ? s.source->description() : "closed"; })
      .def_property_readonly("camera",
                             [](const Source& s) {
                               if (!s.source) throw py::value_error("source: closed");
                               return s.source->depth_camera();
                             })
      .def_property_readonly("dropped_frames", [](const Source& s) { return s.source ? s.source->dropped_frames() : 0; })
      .def("close", [](Source& s) { s.source.reset(); })
      .def("__enter__", [](const py::object& self) { return self; })
      .def("__exit__", [](Source& s, const py::args&) { s.source.reset(); });

  m.def(
      "open_source",
      [](const py::object& name, double timeout, bool real_time) {
        FrameSourceOptions options;
        options.timeout_s = timeout;
        options.real_time = real_time;
        std::string error;
        if (!options.IsValid(&error)) throw py::value_error("open_source: " + error);
        Source s;
        Status status;
        const std::string text = PathString(name);
        if (text.find(':') == std::string::npos && text != "kinect1" && text != "openni2")
          RequireExists(text, "sequence folder");
        {
          py::gil_scoped_release release;
          status = OpenFrameSource(text, options, &s.source);
        }
        ThrowIfError(status);
        return s;
      },
      py::arg("name"), py::kw_only(), py::arg("timeout") = FrameSourceOptions().timeout_s,
      py::arg("real_time") = FrameSourceOptions().real_time,
      "Opens a frame source as `gausshand live --source` names it: a sequence folder, \"kinect1[:N]\", "
      "\"openni2[:FILE.oni]\", \"pngdir:FOLDER\" (available_sources() lists this build's).");
  m.def("available_sources", &AvailableFrameSources, "The frame-source backends compiled into this build.");
}

}  // namespace

std::vector<PoseRecord> RecordsFrom(const py::handle& poses, const char* what, std::string* source_name) {
  if (py::isinstance<py::str>(poses) || py::hasattr(poses, "__fspath__")) {
    std::string path = PathString(poses);
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) path = (std::filesystem::path(path) / "poses.jsonl").string();
    RequireExists(path, "file");
    std::vector<PoseRecord> records;
    ThrowIfError(ReadPosesJsonl(path, &records));
    if (source_name) *source_name = path;
    return records;
  }
  if (!py::isinstance<py::sequence>(poses))
    throw py::type_error(std::string(what) + ": must be a poses.jsonl path or a list of PoseRecord / TrackResult");
  std::vector<PoseRecord> records;
  for (const py::handle item : py::reinterpret_borrow<py::sequence>(poses)) {
    if (!py::isinstance<PoseRecord>(item))
      throw py::type_error(std::string(what) + ": items must be PoseRecord or TrackResult, not " +
                           py::str(py::type::of(item)).cast<std::string>());
    records.push_back(item.cast<const PoseRecord&>());
  }
  if (source_name) *source_name = what;
  return records;
}

void BindTypes(py::module_& m) {
  BindCameraAndFrame(m);
  BindSequence(m);
  BindRecords(m);
  BindSources(m);
}

}  // namespace gausshand::python
