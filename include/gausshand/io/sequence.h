// Sequence folders (docs/sequences.md "Layout"): the input of tracking, the output of
// `gausshand synth`, and the format of recordings.
//
//   SEQ/sequence.json        required: fps, frame_count, cameras (depth first), handedness
//   SEQ/depth/000000.png     16-bit depth, value * depth_unit_m = metres, 0 = no data
//   SEQ/color/CAM/000000.png optional 8-bit RGB per colour camera
//   SEQ/labels/000000.png    optional 8-bit hand-part ids per depth pixel
//   SEQ/groundtruth.jsonl    optional, one JSON object per frame (io/groundtruth.h)
//
// SequenceReader opens and validates a folder and reads frames on demand; SequenceWriter
// creates one frame by frame and writes groundtruth.jsonl and sequence.json last (each
// atomically), so a folder without sequence.json is an unfinished one. Every error names
// the file and the field. Real recordings in other depth units (e.g. the Intel SR305's
// 0.125 mm) are described by depth_unit_m; docs/sequences.md shows how to wrap them.
#pragma once

#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"
#include "gausshand/io/groundtruth.h"

namespace gausshand {

struct SequenceInfo {
  int version = 1;
  double fps = 30.0;    // frames per second, > 0
  int frame_count = 0;  // number of frames, >= 0
  // One depth camera first, then any colour cameras. world_from_camera is relative to the
  // first camera (whose own is normally identity).
  std::vector<Camera> cameras = {Camera()};
  // Per camera, the file pattern of its frames relative to the folder, e.g.
  // "depth/{:06d}.png" or "color/cam1/{:06d}.png" (see FormatFramePattern).
  std::vector<std::string> frame_patterns = {"depth/{:06d}.png"};
  std::string handedness = "right";  // "right" | "left" | "unknown"

  const Camera& depth_camera() const { return cameras.front(); }
  // Checks the fields listed above, the cameras (Camera::IsValid, unique names, exactly one
  // depth camera and it first) and the patterns.
  bool IsValid(std::string* error) const;
};

// Default pattern of a camera's frames: "depth/{:06d}.png" for the depth camera,
// "color/<name>/{:06d}.png" for a colour camera.
std::string DefaultFramePattern(const Camera& camera);

// Formats `pattern` with `index`: one placeholder "{}" (plain decimal), "{:d}", "{:Nd}"
// (space padded to width N) or "{:0Nd}" (zero padded); "{{" and "}}" are literal braces.
// Error when the pattern has no placeholder, more than one, or an unsupported one.
Status FormatFramePattern(const std::string& pattern, int index, std::string* out);

// Reads and validates `folder`/sequence.json. Errors name the file and the field, e.g.
// "SEQ/sequence.json: cameras[0].fx: missing".
Status ReadSequenceInfo(const std::string& folder, SequenceInfo* info);
// sequence.json text for `info` (validated first).
Status FormatSequenceInfo(const SequenceInfo& info, std::string* json_text);
// Writes `folder`/sequence.json atomically.
Status WriteSequenceInfo(const std::string& folder, const SequenceInfo& info);

class SequenceReader {
 public:
  // Reads sequence.json and checks that the frame files of frame 0 and frame
  // frame_count - 1 exist for every camera, and that no depth frame beyond frame_count-1
  // exists under the same pattern (frame_count mismatch). Cheap: does not decode images.
  Status Open(const std::string& folder);
  const SequenceInfo& info() const { return info_; }
  const std::string& folder() const { return folder_; }
  int frame_count() const { return info_.frame_count; }

  // Frame i (0 <= i < frame_count): depth in metres, colour views, cameras filled,
  // index = i, time_s = i / fps. Sizes are checked against the cameras.
  Status ReadFrame(int i, Frame* frame) const;
  // Only the depth image of frame i, in metres.
  Status ReadDepth(int i, DepthImage* depth) const;

  // Whether labels/000000.png exists.
  bool HasLabels() const;
  Status ReadLabels(int i, LabelImage* labels) const;

  // Whether groundtruth.jsonl exists.
  bool HasGroundTruth() const;
  // Reads groundtruth.jsonl; error when its line count differs from frame_count.
  Status ReadGroundTruth(std::vector<GroundTruthFrame>* frames) const;

  // Path of camera `camera`'s file of frame i.
  std::string FramePath(int camera, int i) const;
  std::string LabelsPath(int i) const;

 private:
  std::string folder_;
  SequenceInfo info_;
};

class SequenceWriter {
 public:
  // Validates `info`, creates `folder` and the frame sub-folders. info.frame_count is
  // ignored: Finish() sets it to the number of frames written. If `folder` already holds a
  // sequence.json it is removed first (the folder is then unfinished until Finish()).
  Status Create(const std::string& folder, const SequenceInfo& info);
  // Writes frame i: depth (metres, the depth camera's size) in its depth_unit_m, optional
  // labels (same size), and one colour image per colour camera (in camera order; empty
  // vector when there are none). Each file is written atomically.
  Status WriteFrame(int i, const DepthImage& depth, const LabelImage* labels,
                    const std::vector<ColorImage>& colors);
  // Checks that frames 0..n-1 were all written, writes groundtruth.jsonl (when `gt` is not
  // empty; it must then have n entries) and finally sequence.json with frame_count = n.
  Status Finish(const std::vector<GroundTruthFrame>& gt);

  const SequenceInfo& info() const { return info_; }

 private:
  std::string folder_;
  SequenceInfo info_;
  std::vector<bool> written_;
  bool created_ = false;
};

// A file of a folder, with the number its name carries.
struct NumberedFile {
  long long number = -1;  // the digits of the file name's stem read as one number; -1: none
  std::string path;       // absolute path
};

// The regular files in `folder` whose names end in `extension` (e.g. ".png"), in natural
// order: by the number in the name (30.png before 110.png), then by name. Temporary files
// of atomic writes (`NAME.png.tmp.<pid>`, core/file_util.h) do not end in the extension and
// are never listed. Error when the folder cannot be listed.
Status ListFilesByNumber(const std::string& folder, const std::string& extension,
                         std::vector<NumberedFile>* files);

// Wrapping a recording: a folder of 16-bit depth PNGs in some depth unit (e.g. the Intel
// RealSense SR305's 0.125 mm) becomes a sequence folder without re-encoding.
struct WrapDepthOptions {
  // Intrinsics, size and depth_unit_m of the recording (kind must be depth).
  Camera camera;
  double fps = 30.0;
  std::string handedness = "unknown";  // "right" | "left" | "unknown"
  bool symlink = false;  // link the frames (absolute paths) instead of copying them
  bool IsValid(std::string* error) const;
};

// Takes every *.png in `input_folder`, orders them by the number in their file names
// (natural order: 30.png before 110.png), checks that each is a 16-bit grey PNG of the
// camera's size, and writes `out_folder` as a sequence: depth/000000.png ... (copies or
// links of the original bytes, so values keep their unit) and sequence.json with
// depth_unit_m = options.camera.depth_unit_m. `*frame_count` (optional) receives the
// number of frames. Errors name the offending file.
Status WrapDepthFolder(const std::string& input_folder, const WrapDepthOptions& options,
                       const std::string& out_folder, int* frame_count = nullptr);

}  // namespace gausshand
