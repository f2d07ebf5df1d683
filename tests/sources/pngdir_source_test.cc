// The pngdir FrameSource: a folder another program writes 16-bit depth PNGs into. Frames
// come in the order of their numbers, each only once completely written (a half-written
// file is waited for), gaps count as dropped frames, a wrong format or a missing camera is
// a clear error, waiting too long is a timeout Status, and the END file finishes it.
// Also the errors of OpenFrameSource's names and the backends this build has.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "gausshand/core/file_util.h"
#include "gausshand/io/png.h"
#include "gausshand/io/sequence.h"
#include "gausshand/sources/frame_source.h"
#include "support/test_folder.h"

namespace gausshand {
namespace {

Camera SmallCamera() {
  Camera camera;
  camera.width = 16;
  camera.height = 12;
  camera.fx = camera.fy = 20.0;
  camera.cx = 8.0;
  camera.cy = 6.0;
  camera.depth_unit_m = 0.0005;
  return camera;
}

// A depth image whose every pixel says which frame it is: 0.5 m + 1 cm per number.
DepthImage NumberedDepth(const Camera& camera, int number) {
  DepthImage depth(camera.width, camera.height, 0.5f + 0.01f * number);
  depth.at(0, 0) = 0.0f;  // no data stays no data
  return depth;
}

std::string PngBytes(const Camera& camera, int number) {
  std::string bytes;
  EXPECT_TRUE(EncodeDepthPng(NumberedDepth(camera, number), camera.depth_unit_m, &bytes).ok());
  return bytes;
}

std::string FramePath(const std::string& folder, int number) {
  return folder + "/frame_" + std::to_string(number) + ".png";
}

void WriteRaw(const std::string& path, const std::string& bytes, std::ios::openmode mode) {
  std::ofstream out(path, std::ios::binary | mode);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

FrameSourceOptions WithCamera(double timeout_s) {
  FrameSourceOptions options;
  options.camera = SmallCamera();
  options.fps = 10.0;
  options.timeout_s = timeout_s;
  return options;
}

void ExpectFrame(const Frame& frame, int index, int number, int first_number) {
  EXPECT_EQ(frame.index, index);
  EXPECT_DOUBLE_EQ(frame.time_s, (number - first_number) / 10.0);
  EXPECT_EQ(frame.depth_camera.width, 16);
  EXPECT_DOUBLE_EQ(frame.depth_camera.depth_unit_m, 0.0005);
  EXPECT_FLOAT_EQ(frame.depth.at(0, 0), 0.0f);
  EXPECT_NEAR(frame.depth.at(5, 7), 0.5 + 0.01 * number, 0.00025 + 1e-6);
}

TEST(PngDirSource, TakesFilesInNumberOrderAsAWriterThreadWritesThem) {
  const std::string folder = testing_support::FreshTestFolder("sources") + "/live";
  ASSERT_TRUE(CreateDirectories(folder).ok());
  const Camera camera = SmallCamera();
  // Numbers 7, 8, 10, 11, 12: 9 never comes (a dropped frame). 8 is written in two halves
  // 50 ms apart under its final name; 11 the atomic way (temporary file, rename); the
  // others directly. Then END.
  std::thread writer([&] {
    const int numbers[] = {7, 8, 10, 11, 12};
    for (int number : numbers) {
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
      const std::string bytes = PngBytes(camera, number);
      if (number == 8) {
        WriteRaw(FramePath(folder, number), bytes.substr(0, bytes.size() / 2), std::ios::trunc);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        WriteRaw(FramePath(folder, number), bytes.substr(bytes.size() / 2), std::ios::app);
      } else if (number == 11) {
        EXPECT_TRUE(WriteFileAtomically(FramePath(folder, number), bytes).ok());
      } else {
        WriteRaw(FramePath(folder, number), bytes, std::ios::trunc);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    WriteRaw(folder + "/END", "", std::ios::trunc);
  });
  std::unique_ptr<FrameSource> source;
  // A generous timeout: the writer is never that slow, even under the sanitizers.
  const Status opened = OpenFrameSource("pngdir:" + folder, WithCamera(20.0), &source);
  ASSERT_TRUE(opened.ok()) << opened.message();
  EXPECT_EQ(source->description(), "pngdir " + folder);
  const int expected_numbers[] = {7, 8, 10, 11, 12};
  Frame frame;
  int delivered = 0;
  Status s;
  while ((s = source->Next(&frame)).ok() && !source->finished()) {
    ASSERT_LT(delivered, 5);
    ExpectFrame(frame, delivered, expected_numbers[delivered], 7);
    ++delivered;
  }
  writer.join();
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(delivered, 5);
  EXPECT_TRUE(source->finished());
  EXPECT_NE(source->end_reason().find("END"), std::string::npos) << source->end_reason();
  EXPECT_EQ(source->dropped_frames(), 1);
}

TEST(PngDirSource, WaitsForAHalfWrittenFileAndTimesOutWithAClearStatus) {
  const std::string folder = testing_support::FreshTestFolder("sources") + "/half";
  ASSERT_TRUE(CreateDirectories(folder).ok());
  const Camera camera = SmallCamera();
  std::unique_ptr<FrameSource> source;
  ASSERT_TRUE(OpenFrameSource("pngdir:" + folder, WithCamera(0.1), &source).ok());
  Frame frame;
  frame.index = 99;
  // Nothing there yet: a timeout naming the folder, and the frame untouched.
  Status s = source->Next(&frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no new frame within 0.1 s"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(folder), std::string::npos) << s.message();
  EXPECT_EQ(frame.index, 99);
  EXPECT_FALSE(source->finished());

  const std::string bytes = PngBytes(camera, 3);
  WriteRaw(FramePath(folder, 3), bytes.substr(0, bytes.size() - 5), std::ios::trunc);
  s = source->Next(&frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(FramePath(folder, 3) + ": still not completely written"),
            std::string::npos)
      << s.message();
  EXPECT_EQ(frame.index, 99);

  WriteRaw(FramePath(folder, 3), bytes.substr(bytes.size() - 5), std::ios::app);
  s = source->Next(&frame);
  ASSERT_TRUE(s.ok()) << s.message();
  ExpectFrame(frame, 0, 3, 3);
  s = source->Next(&frame);
  EXPECT_FALSE(s.ok());  // nothing newer
  EXPECT_NE(s.message().find("after frame number 3"), std::string::npos) << s.message();
}

TEST(PngDirSource, WrongFormatsAreClearErrors) {
  const std::string folder = testing_support::FreshTestFolder("sources") + "/wrong";
  ASSERT_TRUE(CreateDirectories(folder).ok());
  const Camera camera = SmallCamera();
  std::unique_ptr<FrameSource> source;
  ASSERT_TRUE(OpenFrameSource("pngdir:" + folder, WithCamera(1.0), &source).ok());
  Frame frame;

  LabelImage labels(camera.width, camera.height, 1);  // an 8-bit grey PNG
  ASSERT_TRUE(WriteLabelPng(FramePath(folder, 1), labels).ok());
  Status s = source->Next(&frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(FramePath(folder, 1)), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("8-bit"), std::string::npos) << s.message();

  std::filesystem::remove(FramePath(folder, 1));
  ColorImage rgb(camera.width, camera.height);  // an RGB frame
  ASSERT_TRUE(WriteColorPng(FramePath(folder, 2), rgb).ok());
  s = source->Next(&frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("3 channels"), std::string::npos) << s.message();

  std::filesystem::remove(FramePath(folder, 2));
  DepthImage big(camera.width * 2, camera.height, 1.0f);  // not the camera's size
  ASSERT_TRUE(WriteDepthPng(FramePath(folder, 3), big, camera.depth_unit_m).ok());
  s = source->Next(&frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("size is 32x12, expected 16x12"), std::string::npos) << s.message();

  // Not a PNG at all, but ending like one: a decoding error, not a wait.
  std::filesystem::remove(FramePath(folder, 3));
  const std::string png = PngBytes(camera, 4);
  std::string garbage(200, 'x');
  garbage += png.substr(png.size() - 12);
  WriteRaw(FramePath(folder, 4), garbage, std::ios::trunc);
  s = source->Next(&frame);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not a PNG"), std::string::npos) << s.message();
  EXPECT_FALSE(source->finished());
}

TEST(PngDirSource, CameraComesFromOptionsOrSequenceJson) {
  const std::string folder = testing_support::FreshTestFolder("sources") + "/camera";
  ASSERT_TRUE(CreateDirectories(folder).ok());
  std::unique_ptr<FrameSource> source;
  const Status none = OpenFrameSource("pngdir:" + folder, {}, &source);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no camera"), std::string::npos) << none.message();

  SequenceInfo info;
  info.fps = 15.0;
  info.cameras = {SmallCamera()};
  info.cameras[0].fx = 33.0;
  ASSERT_TRUE(WriteSequenceInfo(folder, info).ok());
  ASSERT_TRUE(OpenFrameSource("pngdir:" + folder, {}, &source).ok());
  EXPECT_DOUBLE_EQ(source->depth_camera().fx, 33.0);
  ASSERT_TRUE(WriteDepthPng(FramePath(folder, 0), NumberedDepth(info.cameras[0], 0), 0.0005).ok());
  ASSERT_TRUE(WriteDepthPng(FramePath(folder, 3), NumberedDepth(info.cameras[0], 3), 0.0005).ok());
  Frame frame;
  ASSERT_TRUE(source->Next(&frame).ok());
  ASSERT_TRUE(source->Next(&frame).ok());
  EXPECT_DOUBLE_EQ(frame.time_s, 3 / 15.0);  // sequence.json's fps
  EXPECT_EQ(source->dropped_frames(), 2);

  // Options win over sequence.json.
  ASSERT_TRUE(OpenFrameSource("pngdir:" + folder, WithCamera(1.0), &source).ok());
  EXPECT_DOUBLE_EQ(source->depth_camera().fx, 20.0);

  std::ofstream(folder + "/sequence.json") << "{\"fps\": ";
  const Status broken = OpenFrameSource("pngdir:" + folder, {}, &source);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.message().find("sequence.json"), std::string::npos) << broken.message();

  const Status missing = OpenFrameSource("pngdir:/nonexistent/gausshand-pngdir", {}, &source);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("folder not found"), std::string::npos) << missing.message();
  FrameSourceOptions bad = WithCamera(1.0);
  bad.camera->kind = CameraKind::kColor;
  EXPECT_FALSE(OpenFrameSource("pngdir:" + folder, bad, &source).ok());
  bad = WithCamera(1.0);
  bad.fps = 0.0;
  EXPECT_FALSE(OpenFrameSource("pngdir:" + folder, bad, &source).ok());
}

TEST(PngDirSource, CloseIsIdempotentAndFinishesTheSource) {
  const std::string folder = testing_support::FreshTestFolder("sources") + "/close";
  ASSERT_TRUE(CreateDirectories(folder).ok());
  std::unique_ptr<FrameSource> source;
  ASSERT_TRUE(OpenFrameSource("pngdir:" + folder, WithCamera(5.0), &source).ok());
  ASSERT_TRUE(WriteDepthPng(FramePath(folder, 1), NumberedDepth(SmallCamera(), 1), 0.0005).ok());
  source->Close();
  source->Close();
  Frame frame;
  frame.index = 42;
  ASSERT_TRUE(source->Next(&frame).ok());
  EXPECT_TRUE(source->finished());
  EXPECT_EQ(source->end_reason(), "closed");
  EXPECT_EQ(frame.index, 42);
}

TEST(OpenFrameSource, NamesThatAreNotASourceAreClearErrors) {
  std::unique_ptr<FrameSource> source;
  const Status no_folder = OpenFrameSource("pngdir:", {}, &source);
  ASSERT_FALSE(no_folder.ok());
  EXPECT_NE(no_folder.message().find("pngdir:FOLDER"), std::string::npos) << no_folder.message();
  const Status bad_index = OpenFrameSource("kinect1:first", {}, &source);
  ASSERT_FALSE(bad_index.ok());
  EXPECT_NE(bad_index.message().find("kinect1:N"), std::string::npos) << bad_index.message();
  const Status no_file = OpenFrameSource("openni2:", {}, &source);
  ASSERT_FALSE(no_file.ok());
  EXPECT_NE(no_file.message().find("openni2:FILE.oni"), std::string::npos) << no_file.message();
  FrameSourceOptions bad;
  bad.timeout_s = -1.0;
  EXPECT_FALSE(OpenFrameSource("pngdir:/tmp", bad, &source).ok());
  EXPECT_FALSE(OpenFrameSource("kinect1", bad, &source).ok());
}

TEST(OpenFrameSource, ListsTheBackendsOfThisBuild) {
  const std::vector<std::string> kinds = AvailableFrameSources();
  auto has = [&](const char* kind) { return std::count(kinds.begin(), kinds.end(), kind) == 1; };
  EXPECT_TRUE(has("sequence"));
  EXPECT_TRUE(has("pngdir"));
#ifdef GAUSSHAND_WITH_FREENECT
  EXPECT_TRUE(has("kinect1"));
  // The real libfreenect here (this test is not run on fakenect), and no Kinect plugged
  // in: a clear error at once, whether libusb works in this machine or not.
  std::unique_ptr<FrameSource> kinect;
  const Status none = OpenFrameSource("kinect1", {}, &kinect);
  ASSERT_FALSE(none.ok());
  EXPECT_TRUE(none.message() == "kinect1 #0: no such Kinect v1 (0 connected)" ||
              none.message() == "kinect1 #0: libfreenect cannot start (no USB access?)")
      << none.message();
  EXPECT_EQ(kinect, nullptr);
#else
  EXPECT_FALSE(has("kinect1"));
  std::unique_ptr<FrameSource> source;
  const Status s = OpenFrameSource("kinect1", {}, &source);
  EXPECT_NE(s.message().find("not available in this build"), std::string::npos) << s.message();
#endif
#ifdef GAUSSHAND_WITH_OPENNI2
  EXPECT_TRUE(has("openni2"));
#else
  EXPECT_FALSE(has("openni2"));
#endif
}

}  // namespace
}  // namespace gausshand
