// "pngdir:FOLDER": 16-bit depth PNGs that another program writes into FOLDER, taken in the
// order of the numbers in their names, each once it is completely written.
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>
#include <utility>
#include <vector>

#include "gausshand/io/png.h"
#include "gausshand/io/sequence.h"
#include "sources/backends.h"

namespace gausshand {
namespace sources_internal {
namespace {

// The writer signals the end of its frames by creating this file in the folder.
constexpr char kEndMarker[] = "END";
// How often a waiting Next() looks at the folder again.
constexpr std::chrono::milliseconds kPollInterval(5);

// Whether `path` ends with the IEND chunk every PNG ends with (length 0, "IEND", its CRC).
// A writer that is still writing the file has not written it yet: this is how a
// half-written file is told from a finished one, whether or not the writer renames it in.
bool EndsWithPngEnd(const std::string& path) {
  static const unsigned char kIendChunk[12] = {0,   0,   0,    0,    'I',  'E',
                                               'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  in.seekg(0, std::ios::end);
  if (!in || in.tellg() < static_cast<std::streamoff>(sizeof(kIendChunk))) return false;
  in.seekg(-static_cast<std::streamoff>(sizeof(kIendChunk)), std::ios::end);
  unsigned char tail[sizeof(kIendChunk)];
  in.read(reinterpret_cast<char*>(tail), sizeof(tail));
  return in && std::memcmp(tail, kIendChunk, sizeof(tail)) == 0;
}

class PngDirSource final : public SourceBase {
 public:
  Status Open(const std::string& folder, const FrameSourceOptions& options) {
    folder_ = folder;
    options_ = options;
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec))
      return Status::Error("pngdir " + folder + ": folder not found");
    fps_ = options.fps;
    if (options.camera.has_value()) {
      camera_ = *options.camera;
    } else {
      if (!std::filesystem::is_regular_file((std::filesystem::path(folder) / "sequence.json"), ec))
        return Status::Error("pngdir " + folder +
                             ": no camera: put a sequence.json (docs/sequences.md) in the folder "
                             "or set FrameSourceOptions::camera");
      SequenceInfo info;
      GH_RETURN_IF_ERROR(ReadSequenceInfo(folder, &info).WithContext("pngdir"));
      camera_ = info.depth_camera();
      fps_ = info.fps;
    }
    return Status::Ok();
  }

  std::string description() const override { return "pngdir " + folder_; }
  const Camera& depth_camera() const override { return camera_; }

  Status Next(Frame* frame) override {
    if (finished()) return Status::Ok();
    const auto deadline = DeadlineAfter(options_.timeout_s);
    std::string pending;  // the next file, not completely written yet
    while (true) {
      if (closed_) return Finish("closed");
      std::vector<NumberedFile> files;
      GH_RETURN_IF_ERROR(ListFilesByNumber(folder_, ".png", &files).WithContext("pngdir"));
      const NumberedFile* next = nullptr;
      for (const NumberedFile& file : files) {
        if (file.number > last_number_) {
          next = &file;
          break;
        }
      }
      if (next != nullptr && EndsWithPngEnd(next->path)) return Take(*next, frame);
      pending = next != nullptr ? next->path : "";
      std::error_code ec;
      if (next == nullptr &&
          std::filesystem::exists(std::filesystem::path(folder_) / kEndMarker, ec))
        return Finish(std::string("the writer ended (") + kEndMarker + " in the folder)");
      if (std::chrono::steady_clock::now() >= deadline) break;
      std::this_thread::sleep_for(kPollInterval);
    }
    if (!pending.empty())
      return Status::Error(pending + ": still not completely written after " +
                           SecondsText(options_.timeout_s) + " (no PNG end chunk)");
    return Status::Error(
        "pngdir " + folder_ + ": no new frame within " + SecondsText(options_.timeout_s) +
        (last_number_ < 0 ? std::string(" (none yet)")
                          : " after frame number " + std::to_string(last_number_)));
  }

  void Close() override { closed_ = true; }

 private:
  Status Take(const NumberedFile& file, Frame* frame) {
    DepthImage depth;
    GH_RETURN_IF_ERROR(
        ReadDepthPng(file.path, camera_.depth_unit_m, &depth, camera_.width, camera_.height));
    if (last_number_ >= 0) {
      AddDropped(file.number - last_number_ - 1);
    } else {
      first_number_ = file.number;
    }
    last_number_ = file.number;
    Deliver(static_cast<double>(file.number - first_number_) / fps_, camera_, std::move(depth),
            frame);
    return Status::Ok();
  }

  std::string folder_;
  FrameSourceOptions options_;
  Camera camera_;
  double fps_ = 30.0;
  long long first_number_ = 0;
  long long last_number_ = -1;  // the number of the last file delivered; -1 before
  bool closed_ = false;
};

}  // namespace

Status OpenPngDirSource(const std::string& folder, const FrameSourceOptions& options,
                        std::unique_ptr<FrameSource>* source) {
  return OpenAs<PngDirSource>(source, folder, options);
}

}  // namespace sources_internal
}  // namespace gausshand
