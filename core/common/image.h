// Plain image containers shared by every layer (no OpenCV, no PNG here).
//  - Image:  float pixels in [0,1], interleaved HWC (row-major, channel fastest).
//  - Image8: 8-bit pixels, interleaved HWC; what PNG files hold.
// The network works in CHW order; `to_chw` / `from_chw` convert one image.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lm {

struct Image {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<float> data;  // size width*height*channels

    Image() = default;
    Image(int w, int h, int c, float fill = 0.f)
        : width(w), height(h), channels(c), data(std::size_t(w) * h * c, fill) {}
    float& at(int x, int y, int c) { return data[(std::size_t(y) * width + x) * channels + c]; }
    float at(int x, int y, int c) const {
        return data[(std::size_t(y) * width + x) * channels + c];
    }
    bool empty() const { return data.empty(); }
};

struct Image8 {
    int width = 0;
    int height = 0;
    int channels = 0;  // 1, 3 or 4
    std::vector<std::uint8_t> data;

    Image8() = default;
    Image8(int w, int h, int c, std::uint8_t fill = 0)
        : width(w), height(h), channels(c), data(std::size_t(w) * h * c, fill) {}
    std::uint8_t& at(int x, int y, int c) {
        return data[(std::size_t(y) * width + x) * channels + c];
    }
    std::uint8_t at(int x, int y, int c) const {
        return data[(std::size_t(y) * width + x) * channels + c];
    }
};

Image to_float(const Image8& image);
Image8 to_8bit(const Image& image);  // rounds and clamps to [0,255]

// CHW flat vector <-> HWC image.
std::vector<float> to_chw(const Image& image);
Image from_chw(const float* chw, int width, int height, int channels);

}  // namespace lm
