#include "gausshand/io/png.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gausshand/core/file_util.h"

namespace gausshand {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::string DepthName(int cv_depth) {
  switch (cv_depth) {
    case CV_8U: return "8-bit";
    case CV_16U: return "16-bit";
    default: return "unsupported bit depth";
  }
}

// At most 4096 x 4096 pixels (a 4K colour camera fits).
constexpr uint64_t kMaxPixels = 4096ull * 4096ull;

struct PngHeader {
  uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
};

uint32_t BigEndian32(const std::string& bytes, size_t at) {
  return (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at])) << 24) |
         (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 1])) << 16) |
         (static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 2])) << 8) |
         static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + 3]));
}

Status ParseHeader(const std::string& path, const std::string& bytes, PngHeader* header) {
  if (bytes.size() < 33 || bytes.compare(12, 4, "IHDR") != 0)
    return Status::Error(path + ": truncated PNG (no IHDR header)");
  header->width = BigEndian32(bytes, 16);
  header->height = BigEndian32(bytes, 20);
  header->bit_depth = static_cast<uint8_t>(bytes[24]);
  header->colour_type = static_cast<uint8_t>(bytes[25]);
  return Status::Ok();
}

// Reads and decodes `path` unchanged (bit depth and channels as stored).
Status DecodePngFile(const std::string& path, cv::Mat* mat) {
  std::string bytes;
  GH_RETURN_IF_ERROR(ReadFile(path, &bytes));
  if (bytes.size() < sizeof(kPngSignature) ||
      std::memcmp(bytes.data(), kPngSignature, sizeof(kPngSignature)) != 0)
    return Status::Error(path + ": not a PNG file");
  // The IHDR chunk comes first: check the size before decoding, so that a corrupt or
  // hostile header cannot make the decoder allocate gigabytes.
  PngHeader header;
  GH_RETURN_IF_ERROR(ParseHeader(path, bytes, &header));
  if (header.width == 0 || header.height == 0 ||
      static_cast<uint64_t>(header.width) * header.height > kMaxPixels)
    return Status::Error(path + ": PNG size " + std::to_string(header.width) + "x" +
                         std::to_string(header.height) + " is empty or too large");
  // PNG ends with an IEND chunk; a missing one means the file was cut short. OpenCV's
  // decoder may otherwise return a partly decoded image without complaint.
  static const std::string kIend = "IEND";
  if (bytes.size() < 45 || bytes.rfind(kIend) == std::string::npos ||
      bytes.rfind(kIend) < 33)
    return Status::Error(path + ": truncated PNG (no IEND chunk at the end)");
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                       const_cast<char*>(bytes.data()));
  try {
    *mat = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return Status::Error(path + ": cannot decode PNG: " + e.what());
  }
  if (mat->empty()) return Status::Error(path + ": cannot decode PNG (corrupt or truncated)");
  return Status::Ok();
}

Status CheckSize(const std::string& path, const cv::Mat& mat, int expected_width,
                 int expected_height) {
  if ((expected_width > 0 && mat.cols != expected_width) ||
      (expected_height > 0 && mat.rows != expected_height))
    return Status::Error(path + ": size is " + std::to_string(mat.cols) + "x" +
                         std::to_string(mat.rows) + ", expected " +
                         std::to_string(expected_width) + "x" + std::to_string(expected_height));
  return Status::Ok();
}

// Decodes `path`, which must be a one-channel PNG of `cv_depth` (CV_8U or CV_16U); `kind`
// ("depth", "label") names the image in errors.
Status DecodeGreyPng(const std::string& path, const char* kind, int cv_depth, int expected_width,
                     int expected_height, cv::Mat* mat) {
  GH_RETURN_IF_ERROR(DecodePngFile(path, mat));
  if (mat->channels() != 1)
    return Status::Error(path + ": " + kind + " PNG has " + std::to_string(mat->channels()) +
                         " channels, expected 1 (" + DepthName(cv_depth) + " grey)");
  if (mat->depth() != cv_depth)
    return Status::Error(path + ": " + kind + " PNG is " + DepthName(mat->depth()) + ", expected " +
                         DepthName(cv_depth));
  return CheckSize(path, *mat, expected_width, expected_height);
}

Status EncodePng(const cv::Mat& mat, std::string* png_bytes) {
  std::vector<uchar> buffer;
  try {
    if (!cv::imencode(".png", mat, buffer, {cv::IMWRITE_PNG_COMPRESSION, 3}))
      return Status::Error("PNG encoding failed");
  } catch (const cv::Exception& e) {
    return Status::Error(std::string("PNG encoding failed: ") + e.what());
  }
  png_bytes->assign(buffer.begin(), buffer.end());
  return Status::Ok();
}

Status EncodeAndWrite(const std::string& path, const cv::Mat& mat) {
  std::string bytes;
  const Status s = EncodePng(mat, &bytes);
  if (!s.ok()) return s.WithContext(path);
  return WriteFileAtomically(path, bytes, Durability::kNoFsync);
}

}  // namespace

Status ReadDepthPng(const std::string& path, double depth_unit_m, DepthImage* depth,
                    int expected_width, int expected_height) {
  GH_CHECK(depth_unit_m > 0 && std::isfinite(depth_unit_m), "depth_unit_m must be positive");
  cv::Mat mat;
  GH_RETURN_IF_ERROR(DecodeGreyPng(path, "depth", CV_16U, expected_width, expected_height, &mat));
  *depth = DepthImage(mat.cols, mat.rows, 0.0f);
  for (int y = 0; y < mat.rows; ++y) {
    const uint16_t* row = mat.ptr<uint16_t>(y);
    float* out = depth->data.data() + static_cast<size_t>(y) * mat.cols;
    for (int x = 0; x < mat.cols; ++x)
      out[x] = static_cast<float>(static_cast<double>(row[x]) * depth_unit_m);
  }
  return Status::Ok();
}

Status EncodeDepthPng(const DepthImage& depth, double depth_unit_m, std::string* png_bytes) {
  if (!(depth_unit_m > 0 && std::isfinite(depth_unit_m)))
    return Status::Error("depth_unit_m must be positive and finite");
  if (depth.empty() || depth.data.size() != static_cast<size_t>(depth.width) * depth.height)
    return Status::Error("depth image is empty or its data does not match its size");
  cv::Mat mat(depth.height, depth.width, CV_16UC1);
  for (int y = 0; y < depth.height; ++y) {
    uint16_t* row = mat.ptr<uint16_t>(y);
    const float* in = depth.data.data() + static_cast<size_t>(y) * depth.width;
    for (int x = 0; x < depth.width; ++x) {
      const double v = static_cast<double>(in[x]) / depth_unit_m;
      row[x] = (std::isfinite(v) && v > 0) ? static_cast<uint16_t>(std::min(65535.0, std::round(v)))
                                           : uint16_t{0};
    }
  }
  return EncodePng(mat, png_bytes);
}

Status WriteDepthPng(const std::string& path, const DepthImage& depth, double depth_unit_m) {
  std::string bytes;
  const Status s = EncodeDepthPng(depth, depth_unit_m, &bytes);
  if (!s.ok()) return s.WithContext(path);
  return WriteFileAtomically(path, bytes, Durability::kNoFsync);
}

Status ReadLabelPng(const std::string& path, LabelImage* labels, int expected_width,
                    int expected_height) {
  cv::Mat mat;
  GH_RETURN_IF_ERROR(DecodeGreyPng(path, "label", CV_8U, expected_width, expected_height, &mat));
  *labels = LabelImage(mat.cols, mat.rows, 0);
  for (int y = 0; y < mat.rows; ++y)
    std::memcpy(labels->data.data() + static_cast<size_t>(y) * mat.cols, mat.ptr<uint8_t>(y),
                static_cast<size_t>(mat.cols));
  return Status::Ok();
}

Status WriteLabelPng(const std::string& path, const LabelImage& labels) {
  if (labels.empty() || labels.data.size() != static_cast<size_t>(labels.width) * labels.height)
    return Status::Error(path + ": label image is empty or its data does not match its size");
  cv::Mat mat(labels.height, labels.width, CV_8UC1, const_cast<uint8_t*>(labels.data.data()));
  return EncodeAndWrite(path, mat);
}

Status ReadColorPng(const std::string& path, ColorImage* image, int expected_width,
                    int expected_height) {
  cv::Mat mat;
  GH_RETURN_IF_ERROR(DecodePngFile(path, &mat));
  if (mat.depth() != CV_8U)
    return Status::Error(path + ": colour PNG is " + DepthName(mat.depth()) +
                         ", expected 8-bit");
  GH_RETURN_IF_ERROR(CheckSize(path, mat, expected_width, expected_height));
  cv::Mat rgb;
  switch (mat.channels()) {
    case 1: cv::cvtColor(mat, rgb, cv::COLOR_GRAY2RGB); break;
    case 3: cv::cvtColor(mat, rgb, cv::COLOR_BGR2RGB); break;
    case 4: cv::cvtColor(mat, rgb, cv::COLOR_BGRA2RGB); break;
    default:
      return Status::Error(path + ": colour PNG has " + std::to_string(mat.channels()) +
                           " channels, expected 3 (RGB)");
  }
  *image = ColorImage(rgb.cols, rgb.rows);
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* row = rgb.ptr<uint8_t>(y);
    Rgb* out = image->data.data() + static_cast<size_t>(y) * rgb.cols;
    for (int x = 0; x < rgb.cols; ++x) out[x] = Rgb{row[3 * x], row[3 * x + 1], row[3 * x + 2]};
  }
  return Status::Ok();
}

Status WriteColorPng(const std::string& path, const ColorImage& image) {
  if (image.empty() || image.data.size() != static_cast<size_t>(image.width) * image.height)
    return Status::Error(path + ": colour image is empty or its data does not match its size");
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    uint8_t* row = bgr.ptr<uint8_t>(y);
    const Rgb* in = image.data.data() + static_cast<size_t>(y) * image.width;
    for (int x = 0; x < image.width; ++x) {
      row[3 * x] = in[x].b;
      row[3 * x + 1] = in[x].g;
      row[3 * x + 2] = in[x].r;
    }
  }
  return EncodeAndWrite(path, bgr);
}

}  // namespace gausshand
