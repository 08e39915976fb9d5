// Float32 NCHW tensors for the network layers. A Tensor owns n*c*h*w floats laid out
// batch-major, then channel, row, column; dense activations use h = w = 1. Between two
// convolutions a network may lay them out channel-blocked instead (Tensor::channel_blocks).
// `matrix()` views it as an Eigen row-major (n x c*h*w) matrix for element-wise work.
#pragma once

#include <algorithm>
#include <cstddef>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace lm::nn {

// Storage for FloatBuffer: 64-byte aligned; buffers of 2 MB and more are 2 MB aligned and
// asked to live on transparent huge pages (madvise), for fewer page faults on the large
// activations and weights.
void* allocate_buffer(std::size_t bytes);
void free_buffer(void* p, std::size_t bytes) noexcept;

// 64-byte aligned storage: oneDNN's GEMM kernels round differently on differently aligned
// buffers, and identical inputs must give bit-identical outputs.
template <class T>
struct AlignedAllocator {
    using value_type = T;
    AlignedAllocator() = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U>&) {}
    T* allocate(std::size_t n) { return static_cast<T*>(allocate_buffer(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) { free_buffer(p, n * sizeof(T)); }
    // resize(n) and FloatBuffer(n) leave new floats uninitialised: every tensor is written
    // before it is read, and zero-filling cost a memset of tens of MB whenever a batch grew.
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const AlignedAllocator<U>&) const {
        return true;
    }
};
using FloatBuffer = std::vector<float, AlignedAllocator<float>>;

using MatrixMap = Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using ConstMatrixMap =
    Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

// Shape of one image (or one dense activation: c = width, h = w = 1).
struct Shape {
    int c = 0, h = 1, w = 1;
    int size() const { return c * h * w; }
    bool operator==(const Shape&) const = default;
    std::vector<int> dims() const;  // {c,h,w}, or {c} when h = w = 1
    std::string str() const;        // "32x30x30" or "256"
};

struct Tensor {
    int n = 0;
    Shape shape;
    FloatBuffer data;
    // false: NCHW. true: oneDNN's nChw16c (channels in blocks of 16, the 16 innermost), set by a
    // convolution told to block it (see nn::block_conv_chains) and passed on by element-wise
    // layers; requires shape.c % 16 == 0, so the same values fill the same number of floats.
    bool channel_blocks = false;

    Tensor() = default;
    Tensor(int batch, Shape s, float fill = 0.f)
        : n(batch), shape(s), data(std::size_t(batch) * s.size(), fill) {}

    // Keeps the buffer when the size does not change (contents then unspecified).
    void resize(int batch, Shape s) {
        n = batch;
        shape = s;
        data.resize(std::size_t(batch) * s.size());
    }
    std::size_t size() const { return data.size(); }
    float* ptr() { return data.data(); }
    const float* ptr() const { return data.data(); }
    MatrixMap matrix() { return MatrixMap(data.data(), n, shape.size()); }
    ConstMatrixMap matrix() const { return ConstMatrixMap(data.data(), n, shape.size()); }
    ArrayMap array() { return ArrayMap(data.data(), Eigen::Index(data.size())); }
    ConstArrayMap array() const { return ConstArrayMap(data.data(), Eigen::Index(data.size())); }
    void zero() { std::fill(data.begin(), data.end(), 0.f); }
};

}  // namespace lm::nn
