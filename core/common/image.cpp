#include "core/common/image.h"

#include <algorithm>
#include <cmath>

namespace lm {

Image to_float(const Image8& image) {
    Image out(image.width, image.height, image.channels);
    for (size_t i = 0; i < image.data.size(); ++i) out.data[i] = image.data[i] / 255.f;
    return out;
}

Image8 to_8bit(const Image& image) {
    Image8 out(image.width, image.height, image.channels);
    for (size_t i = 0; i < image.data.size(); ++i)
        out.data[i] =
            static_cast<std::uint8_t>(std::lround(std::clamp(image.data[i], 0.f, 1.f) * 255.f));
    return out;
}

std::vector<float> to_chw(const Image& image) {
    std::vector<float> out(image.data.size());
    const size_t plane = size_t(image.width) * image.height;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            for (int c = 0; c < image.channels; ++c)
                out[c * plane + size_t(y) * image.width + x] = image.at(x, y, c);
    return out;
}

Image from_chw(const float* chw, int width, int height, int channels) {
    Image out(width, height, channels);
    const size_t plane = size_t(width) * height;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < channels; ++c)
                out.at(x, y, c) = chw[c * plane + size_t(y) * width + x];
    return out;
}

}  // namespace lm
