#include "gausshand/image/skin_model.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "image/mask_filter.h"

namespace gausshand {
namespace {

constexpr const char* kFormat = "gausshand-skin-model";
constexpr int kVersion = 1;
constexpr int kLevels = 64;  // table levels per channel (the top 6 bits)

// The histogram bin of a colour (channels in [0, 1]); -1 when it is too dark.
int BinOf(double r, double g, double b, int bins, double min_intensity) {
  const double sum = r + g + b;
  if (!(sum >= min_intensity) || sum <= 0.0) return -1;
  const int rb = std::min(bins - 1, static_cast<int>(r / sum * bins));
  const int gb = std::min(bins - 1, static_cast<int>(g / sum * bins));
  return rb * bins + gb;
}

// Separable Gaussian blur of a bins x bins histogram (sigma in bins; zero outside).
void Blur(int bins, double sigma, std::vector<double>* h) {
  if (sigma <= 0.0) return;
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> kernel(2 * radius + 1);
  for (int k = -radius; k <= radius; ++k) kernel[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<double> tmp(h->size(), 0.0);
  for (int i = 0; i < bins; ++i)
    for (int j = 0; j < bins; ++j) {
      double s = 0.0;
      for (int k = -radius; k <= radius; ++k)
        if (j + k >= 0 && j + k < bins) s += kernel[k + radius] * (*h)[i * bins + j + k];
      tmp[i * bins + j] = s;
    }
  for (int i = 0; i < bins; ++i)
    for (int j = 0; j < bins; ++j) {
      double s = 0.0;
      for (int k = -radius; k <= radius; ++k)
        if (i + k >= 0 && i + k < bins) s += kernel[k + radius] * tmp[(i + k) * bins + j];
      (*h)[i * bins + j] = s;
    }
}

// Counts the certain skin and background pixels of `samples` into the two histograms
// (bins x bins): pixels within boundary_px of the mask's edge are left out.
Status Accumulate(const std::vector<SkinSamples>& samples, const SkinModelOptions& o,
                  std::vector<double>* skin, std::vector<double>* background) {
  if (samples.empty()) return Status::Error("skin model: no sample images");
  skin->assign(static_cast<size_t>(o.bins) * o.bins, 0.0);
  background->assign(skin->size(), 0.0);
  Image<uint8_t> sure_skin, maybe_skin;
  std::vector<uint8_t> scratch;
  for (size_t k = 0; k < samples.size(); ++k) {
    const SkinSamples& s = samples[k];
    const std::string where = "skin model: samples[" + std::to_string(k) + "]";
    if (s.image == nullptr || s.skin_mask == nullptr) return Status::Error(where + ": image or mask is null");
    const ColorImage& im = *s.image;
    if (im.empty() || im.data.size() != static_cast<size_t>(im.width) * im.height)
      return Status::Error(where + ": empty or inconsistent image");
    auto same_size = [&](const Image<uint8_t>& m) {
      return m.width == im.width && m.height == im.height && m.data.size() == im.data.size();
    };
    if (!same_size(*s.skin_mask))
      return Status::Error(where + ": mask is " + std::to_string(s.skin_mask->width) + "x" +
                           std::to_string(s.skin_mask->height) + ", image " + std::to_string(im.width) +
                           "x" + std::to_string(im.height));
    if (s.valid_mask != nullptr && !same_size(*s.valid_mask))
      return Status::Error(where + ": valid mask does not match the image size");
    image_internal::FilterMask(*s.skin_mask, o.boundary_px, false, &scratch, &sure_skin);
    image_internal::FilterMask(*s.skin_mask, o.boundary_px, true, &scratch, &maybe_skin);
    for (size_t i = 0; i < im.data.size(); ++i) {
      if (s.valid_mask != nullptr && s.valid_mask->data[i] == 0) continue;
      const bool is_skin = sure_skin.data[i] != 0;
      if (!is_skin && maybe_skin.data[i] != 0) continue;  // near the boundary
      const Rgb c = im.data[i];
      const int bin = BinOf(c.r / 255.0, c.g / 255.0, c.b / 255.0, o.bins, o.min_intensity);
      if (bin < 0) continue;
      (is_skin ? *skin : *background)[bin] += 1.0;
    }
  }
  return Status::Ok();
}

double Total(const std::vector<double>& h) {
  double t = 0.0;
  for (double v : h) t += v;
  return t;
}

template <typename T>
std::vector<double> ToDoubles(const std::vector<T>& v) {
  return std::vector<double>(v.begin(), v.end());
}

Status JsonError(const std::string& where, const std::string& field, const std::string& problem) {
  return Status::Error(where + ": " + field + ": " + problem);
}

Status ReadNumber(const nlohmann::json& obj, const std::string& key, const std::string& where,
                  double* out) {
  const auto it = obj.find(key);
  if (it == obj.end()) return JsonError(where, key, "missing");
  if (!it->is_number()) return JsonError(where, key, "must be a number");
  *out = it->get<double>();
  if (!std::isfinite(*out)) return JsonError(where, key, "must be finite");
  return Status::Ok();
}

Status ReadHistogram(const nlohmann::json& obj, const std::string& key, int bins,
                     const std::string& where, std::vector<double>* out) {
  const auto it = obj.find(key);
  if (it == obj.end()) return JsonError(where, key, "missing");
  const size_t n = static_cast<size_t>(bins) * bins;
  if (!it->is_array() || it->size() != n)
    return JsonError(where, key, "must be an array of bins * bins = " + std::to_string(n) + " numbers");
  out->resize(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& v = (*it)[i];
    const std::string field = key + "[" + std::to_string(i) + "]";
    if (!v.is_number()) return JsonError(where, field, "must be a number");
    (*out)[i] = v.get<double>();
    if (!std::isfinite((*out)[i]) || (*out)[i] < 0.0) return JsonError(where, field, "must be finite and >= 0");
  }
  if (!(Total(*out) > 0.0)) return JsonError(where, key, "sums to 0");
  return Status::Ok();
}

}  // namespace

bool SkinModelOptions::IsValid(std::string* error) const {
  if (bins < 4 || bins > 256) return Invalid(error, "skin model options: bins must be in [4, 256]");
  if (!(smoothing_bins >= 0.0 && smoothing_bins <= 8.0))
    return Invalid(error, "skin model options: smoothing_bins must be in [0, 8]");
  if (!(skin_prior > 0.0 && skin_prior < 1.0)) return Invalid(error, "skin model options: skin_prior must be in (0, 1)");
  if (!(min_intensity >= 0.0 && min_intensity < 3.0))
    return Invalid(error, "skin model options: min_intensity must be in [0, 3)");
  if (boundary_px < 0 || boundary_px > 64) return Invalid(error, "skin model options: boundary_px must be in [0, 64]");
  if (!(floor_fraction > 0.0 && floor_fraction <= 1.0))
    return Invalid(error, "skin model options: floor_fraction must be in (0, 1]");
  return true;
}

SkinModel::SkinModel() {
  const Status s = CreateGeneric(SkinModelOptions(), SkinPrior(), this);
  GH_CHECK(s.ok(), s.message());
}

Status SkinModel::CreateGeneric(const SkinModelOptions& options, const SkinPrior& prior, SkinModel* model) {
  GH_CHECK(model != nullptr, "skin model output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!(prior.sigma_along > 0 && prior.sigma_across > 0 && prior.axis.norm() > 0 && prior.mean.allFinite() &&
        prior.skin_prior > 0 && prior.skin_prior < 1))
    return Status::Error("skin prior: sigmas and axis must be positive, skin_prior in (0, 1)");
  const int n = options.bins;
  const Eigen::Vector2d along = prior.axis.normalized(), across(-along.y(), along.x());
  std::vector<double> skin(static_cast<size_t>(n) * n), background(skin.size(), 1.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d d = Eigen::Vector2d((i + 0.5) / n, (j + 0.5) / n) - prior.mean;
      const double a = d.dot(along) / prior.sigma_along, c = d.dot(across) / prior.sigma_across;
      skin[i * n + j] = std::exp(-0.5 * (a * a + c * c));
    }
  model->options_ = options;
  model->SetHistograms(std::move(skin), std::move(background), prior.skin_prior, true);
  return Status::Ok();
}

Status SkinModel::Learn(const std::vector<SkinSamples>& samples, const SkinModelOptions& options,
                        SkinModel* model) {
  GH_CHECK(model != nullptr, "skin model output is null");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  std::vector<double> skin, background;
  GH_RETURN_IF_ERROR(Accumulate(samples, options, &skin, &background));
  if (Total(skin) == 0.0) return Status::Error("skin model: no skin pixels in the samples (all masks empty or too dark)");
  if (Total(background) == 0.0) return Status::Error("skin model: no background pixels in the samples");
  Blur(options.bins, options.smoothing_bins, &skin);
  Blur(options.bins, options.smoothing_bins, &background);
  model->options_ = options;
  model->SetHistograms(std::move(skin), std::move(background), options.skin_prior, true);
  return Status::Ok();
}

Status SkinModel::Adapt(const std::vector<SkinSamples>& samples, double rate) {
  if (!(rate > 0.0 && rate <= 1.0)) return Status::Error("skin model: adaptation rate must be in (0, 1]");
  std::vector<double> skin, background;
  GH_RETURN_IF_ERROR(Accumulate(samples, options_, &skin, &background));
  auto mix = [&](std::vector<double>* fresh, const std::vector<float>& old) {
    const double total = Total(*fresh);
    if (total == 0.0) {
      *fresh = ToDoubles(old);
      return;
    }
    Blur(options_.bins, options_.smoothing_bins, fresh);
    const double blurred = Total(*fresh);
    for (size_t i = 0; i < fresh->size(); ++i) (*fresh)[i] = (1.0 - rate) * old[i] + rate * (*fresh)[i] / blurred;
  };
  mix(&skin, skin_);
  mix(&background, background_);
  SetHistograms(std::move(skin), std::move(background), skin_prior_, true);
  return Status::Ok();
}

void SkinModel::SetHistograms(std::vector<double> skin, std::vector<double> background, double skin_prior,
                              bool add_floor) {
  const size_t n = skin.size();
  auto normalise = [&](const std::vector<double>& h, std::vector<float>* out) {
    const double total = Total(h);
    const double floor = add_floor ? options_.floor_fraction / static_cast<double>(n) : 0.0;
    if (!add_floor && std::abs(total - 1.0) < 1e-6) {  // a saved model: keep its values bit for bit
      out->assign(h.begin(), h.end());
      return;
    }
    out->resize(n);
    double sum = 0.0;
    for (size_t i = 0; i < n; ++i) sum += h[i] / total + floor;
    for (size_t i = 0; i < n; ++i) (*out)[i] = static_cast<float>((h[i] / total + floor) / sum);
  };
  normalise(skin, &skin_);
  normalise(background, &background_);
  skin_prior_ = skin_prior;
  RebuildTable();
}

double SkinModel::SkinProbabilityExact(double r, double g, double b) const {
  const int bin = BinOf(r, g, b, options_.bins, options_.min_intensity);
  if (bin < 0) return 0.0;
  const double s = skin_prior_ * skin_[bin], bg = (1.0 - skin_prior_) * background_[bin];
  return s / (s + bg);
}

void SkinModel::RebuildTable() {
  lut_.resize(static_cast<size_t>(kLevels) * kLevels * kLevels);
  // Each entry is the probability at the centre of its 4 x 4 x 4 block of 8-bit colours.
  for (int r = 0; r < kLevels; ++r)
    for (int g = 0; g < kLevels; ++g)
      for (int b = 0; b < kLevels; ++b) {
        const double p = SkinProbabilityExact((4 * r + 1.5) / 255.0, (4 * g + 1.5) / 255.0, (4 * b + 1.5) / 255.0);
        lut_[(static_cast<size_t>(r) << 12) | (g << 6) | b] = static_cast<uint8_t>(std::lround(255.0 * p));
      }
}

void SkinModel::ProbabilityImage(const ColorImage& image, Image<float>* out) const {
  GH_CHECK(out != nullptr, "probability output is null");
  out->width = image.width;
  out->height = image.height;
  out->data.resize(image.data.size());
  for (size_t i = 0; i < image.data.size(); ++i) out->data[i] = SkinProbability(image.data[i]);
}

std::string SkinModel::ToJson() const {
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["bins"] = options_.bins;
  j["skin_prior"] = skin_prior_;
  j["min_intensity"] = options_.min_intensity;
  j["skin"] = skin_;
  j["background"] = background_;
  return j.dump() + "\n";
}

Status SkinModel::FromJson(const std::string& text, const std::string& where, SkinModel* model) {
  GH_CHECK(model != nullptr, "skin model output is null");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return Status::Error(where + ": invalid JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) return Status::Error(where + ": must be a JSON object");
  const auto format = j.find("format");
  if (format == j.end()) return JsonError(where, "format", "missing");
  if (!format->is_string() || format->get<std::string>() != kFormat)
    return JsonError(where, "format", std::string("must be \"") + kFormat + "\"");
  double version = 0, bins = 0, prior = 0, min_intensity = 0;
  GH_RETURN_IF_ERROR(ReadNumber(j, "version", where, &version));
  if (version != kVersion) return JsonError(where, "version", "unsupported (this program reads 1)");
  GH_RETURN_IF_ERROR(ReadNumber(j, "bins", where, &bins));
  GH_RETURN_IF_ERROR(ReadNumber(j, "skin_prior", where, &prior));
  GH_RETURN_IF_ERROR(ReadNumber(j, "min_intensity", where, &min_intensity));
  SkinModelOptions options;
  options.bins = static_cast<int>(bins);
  options.skin_prior = prior;
  options.min_intensity = min_intensity;
  if (bins != options.bins) return JsonError(where, "bins", "must be an integer");
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(where + ": " + error);
  std::vector<double> skin, background;
  GH_RETURN_IF_ERROR(ReadHistogram(j, "skin", options.bins, where, &skin));
  GH_RETURN_IF_ERROR(ReadHistogram(j, "background", options.bins, where, &background));
  SkinModel m;
  m.options_ = options;
  m.SetHistograms(std::move(skin), std::move(background), prior, false);
  *model = std::move(m);
  return Status::Ok();
}

Status SkinModel::Save(const std::string& path) const {
  return WriteFileAtomically(path, ToJson()).WithContext(path);
}

Status SkinModel::Load(const std::string& path, SkinModel* model) {
  std::string text;
  GH_RETURN_IF_ERROR(ReadFile(path, &text));
  return FromJson(text, path, model);
}

}  // namespace gausshand
