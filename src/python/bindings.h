// The parts of the extension module gausshand._gausshand (docs/python.md), one function per
// source file, called in this order by module.cc (a later part uses the types of an earlier
// one in its signatures).
#pragma once

#include <vector>

#include <pybind11/pybind11.h>

#include "gausshand/io/poses.h"

namespace gausshand::python {

// Camera, Frame, ColorView, Sequence (read_sequence), Hand, PoseRecord, read_poses,
// write_poses, Source (open_source) (py_types.cc).
void BindTypes(pybind11::module_& m);
// TrackerOptions and its bound nested options, Tracker, TrackResult (py_tracker.cc).
void BindTracker(pybind11::module_& m);
// eval, fit_quality, export_gltf (py_files.cc).
void BindFiles(pybind11::module_& m);

// Pose records given from Python: a poses.jsonl path (or the folder holding it) or a
// sequence of PoseRecord / TrackResult objects. `what` names the argument in errors.
std::vector<PoseRecord> RecordsFrom(const pybind11::handle& poses, const char* what,
                                    std::string* source_name = nullptr);

}  // namespace gausshand::python
