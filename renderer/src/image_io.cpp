#include "penumbra/renderer/image_io.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace penumbra {

float srgb_encode(float linear) {
  const float c = std::clamp(std::isfinite(linear) ? linear : 0.0f, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

namespace {

bool is_exr(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".exr";
}

}  // namespace

void create_parent_directories(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
  }
}

double relative_mse(const Image& a, const Image& ref) {
  auto luminance = [](const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; };
  double se = 0, s2 = 0;
  for (size_t i = 0; i < ref.rgb.size(); i += 3) {
    const double lr = luminance(&ref.rgb[i]), d = luminance(&a.rgb[i]) - lr;
    se += d * d;
    s2 += lr * lr;
  }
  return s2 > 0 ? se / s2 : 0;
}

void write_image(const Image& image, const std::string& path) {
  create_parent_directories(path);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": cannot write: " + OIIO::geterror());
  if (is_exr(path)) {
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    spec.attribute("Software", "Penumbra");
    if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data()))
      throw std::runtime_error(path + ": cannot write: " + out->geterror());
  } else {
    std::vector<unsigned char> bytes(image.rgb.size());
    for (size_t i = 0; i < bytes.size(); ++i)
      bytes[i] = (unsigned char)std::lround(255.0f * srgb_encode(image.rgb[i]));
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, bytes.data()))
      throw std::runtime_error(path + ": cannot write: " + out->geterror());
  }
  out->close();
}

Image read_image(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> all(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
    throw std::runtime_error(path + ": cannot read: " + in->geterror());
  Image img(spec.width, spec.height);
  for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i)
    for (int c = 0; c < 3; ++c) img.rgb[3 * i + c] = all[i * spec.nchannels + std::min(c, spec.nchannels - 1)];
  in->close();
  return img;
}

}  // namespace penumbra
