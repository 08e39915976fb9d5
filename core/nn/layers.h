// Network layers over NCHW (or channel-blocked) Tensors. Each layer is built for a fixed
// per-image input shape and any batch size. forward(x) → y; backward(x, y, dy) → dx and
// (optionally) the parameter gradients, overwriting Param::grad; tangent(x, y, dx) → dy is
// the exact forward-mode derivative (Jacobian–vector product) at the point of the last forward.
// Conv2D, ConvTranspose2D and Dense run on oneDNN; the rest on Eigen.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/nn/rng.h"
#include "core/nn/tensor.h"

namespace lm::nn {

struct Param {
    std::string name;  // e.g. "weight", "bias"; the model prefixes the layer name
    Shape shape;       // logical shape; weights of convolutions are {out, in, k, k} flattened
    std::vector<int> dims;
    Tensor value, grad;  // grad is sized by the first backward with parameter gradients

    // grad, sized on first use: inference never pays for it (14.8 M floats in the thesis VAE).
    Tensor& gradient() {
        if (grad.size() != value.size()) grad.resize(1, shape);
        return grad;
    }
};

enum class Padding { same, valid };
enum class Activation { none, relu, sigmoid };

// Mode of one forward pass: training enables dropout, drawing its masks from rng.
struct Pass {
    bool train = false;
    Rng* rng = nullptr;
};

class Layer {
  public:
    explicit Layer(Shape input) : input_(input) {}
    virtual ~Layer() = default;
    Layer(const Layer&) = delete;
    Layer& operator=(const Layer&) = delete;

    virtual std::string kind() const = 0;      // "conv2d", "dense", "relu", ...
    virtual std::string describe() const = 0;  // one line, e.g. "Conv2D 3→32 k2 s2 same"
    const Shape& input_shape() const { return input_; }
    const Shape& output_shape() const { return output_; }

    virtual void forward(const Tensor& x, Tensor& y, const Pass& pass) = 0;
    // dx may be null when the input gradient is not needed.
    virtual void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                          bool param_grads) = 0;
    virtual void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) = 0;

    virtual std::vector<Param*> parameters() { return {}; }
    std::int64_t parameter_count();
    // Glorot-uniform weights, zero biases (Keras defaults).
    virtual void initialise(Rng&) {}

  protected:
    Shape input_, output_;
};

// 'same': output ceil(in/stride), TF-style padding (the odd pixel goes right/bottom).
// 'valid': output (in - k)/stride + 1.
class Conv2D : public Layer {
  public:
    Conv2D(Shape input, int filters, int kernel, int stride, Padding padding);
    ~Conv2D() override;
    std::string kind() const override { return "conv2d"; }
    std::string describe() const override;
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;
    std::vector<Param*> parameters() override { return {&weight_, &bias_}; }
    void initialise(Rng& rng) override;
    int kernel() const { return kernel_; }
    int stride() const { return stride_; }
    Padding padding() const { return padding_; }
    int pad_top() const { return pad_t_; }
    int pad_left() const { return pad_l_; }
    // Output (and the gradient it gets back) channel-blocked; see block_conv_chains.
    // requires: filters % 16 == 0 when on.
    void set_blocked_output(bool on);
    bool blocked_output() const { return blocked_output_; }
    // The oneDNN kernel of the forward pass at this batch, e.g. "jit_wino_4x3:avx512_core".
    std::string kernel_name(int batch);

    struct Engine;

  private:
    int kernel_, stride_;
    Padding padding_;
    int pad_t_, pad_b_, pad_l_, pad_r_;
    bool blocked_output_ = false;
    Param weight_, bias_;  // weight {filters, in_channels, k, k}
    std::unique_ptr<Engine> engine_;
    // Set when filters x k x k <= 16 at stride 1 (the decoder's last layer, 32→3 k2): one 1x1
    // convolution to the filters x k x k tap planes, then a shifted sum of the planes.
    struct Taps;
    std::unique_ptr<Taps> taps_;
};

// Keras Conv2DTranspose: 'valid' output (in-1)*stride + k; 'same' output in*stride.
// Computed as the backward-data pass of the matching convolution (output → input).
class ConvTranspose2D : public Layer {
  public:
    ConvTranspose2D(Shape input, int filters, int kernel, int stride, Padding padding);
    ~ConvTranspose2D() override;
    std::string kind() const override { return "conv2d_transpose"; }
    std::string describe() const override;
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;
    std::vector<Param*> parameters() override { return {&weight_, &bias_}; }
    void initialise(Rng& rng) override;
    int kernel() const { return kernel_; }
    int stride() const { return stride_; }
    Padding padding() const { return padding_; }
    int pad_top() const { return pad_t_; }
    int pad_left() const { return pad_l_; }
    void set_blocked_output(bool on);  // as Conv2D's
    bool blocked_output() const { return blocked_output_; }
    std::string kernel_name(int batch);  // as Conv2D's
    // forward, then a ReLU into `activated`, adding the bias on the way: one pass over the
    // output instead of two. y keeps its shape and layout but not the bias, which no later step
    // reads (the ReLU's backward and tangent read only its output). Equal, bit for bit, to
    // forward followed by ReLU::forward.
    void forward_relu(const Tensor& x, Tensor& y, Tensor& activated);

  private:
    void convolve(const Tensor& x, Tensor& y);          // the transposed convolution, no bias
    void add_bias(Tensor& y, Tensor* activated) const;  // activated: max(y + b, 0) there instead
    int kernel_, stride_;
    Padding padding_;
    int pad_t_, pad_b_, pad_l_, pad_r_;
    bool blocked_output_ = false;
    Param weight_, bias_;  // weight {in_channels, filters, k, k}: the matching convolution's layout
    std::unique_ptr<Conv2D::Engine> engine_;
};

// y = W x + b on the flattened input; W is {units, inputs}, row-major.
class Dense : public Layer {
  public:
    Dense(Shape input, int units);
    ~Dense() override;
    std::string kind() const override { return "dense"; }
    std::string describe() const override;
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;
    std::vector<Param*> parameters() override { return {&weight_, &bias_}; }
    void initialise(Rng& rng) override;

    // An inference copy of the weights, transposed ({inputs, units}): oneDNN's forward GEMM
    // reads that layout faster than the stored {units, inputs} from batch 4 up (the decoder's
    // 256→28800 layer most of all). ensure_inference_weights makes it unless it exists; forward
    // and tangent use it while it exists; backward does not. requires: the weights do not change
    // while it exists (Vae makes it for its inference calls and drops it at every access that
    // may change them).
    void ensure_inference_weights();
    void drop_inference_weights();
    const float* inference_weights() const {
        return transposed_.empty() ? nullptr : transposed_.data();
    }

    struct Engine;

  private:
    Param weight_, bias_;
    FloatBuffer transposed_;  // {inputs, units} while the inference copy exists, else empty
    std::unique_ptr<Engine> engine_;
};

class ReLU : public Layer {
  public:
    explicit ReLU(Shape input) : Layer(input) { output_ = input; }
    std::string kind() const override { return "relu"; }
    std::string describe() const override { return "ReLU"; }
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;
};

// max(x, slope·x): the discriminator's activation (a ReLU that passes a little of the negative
// side, so the generator's gradient never vanishes on a whole region). requires: 0 <= slope < 1.
class LeakyReLU : public Layer {
  public:
    LeakyReLU(Shape input, float slope);
    std::string kind() const override { return "leaky_relu"; }
    std::string describe() const override;
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;
    float slope() const { return slope_; }

  private:
    float slope_;
};

class Sigmoid : public Layer {
  public:
    explicit Sigmoid(Shape input) : Layer(input) { output_ = input; }
    std::string kind() const override { return "sigmoid"; }
    std::string describe() const override { return "sigmoid"; }
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;
};

// Inverted dropout (Keras): in training each value is zeroed with probability `rate` and
// the rest scaled by 1/(1-rate); identity in evaluation.
class Dropout : public Layer {
  public:
    Dropout(Shape input, float rate) : Layer(input), rate_(rate) { output_ = input; }
    std::string kind() const override { return "dropout"; }
    std::string describe() const override;
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;
    float rate() const { return rate_; }

  private:
    float rate_;
    bool last_train_ = false;
    std::vector<float> mask_;  // 0 or 1/(1-rate) per value of the last training pass
};

// Flatten and Reshape: the same values under another per-image shape.
class Reshape : public Layer {
  public:
    Reshape(Shape input, Shape output, bool flatten);
    std::string kind() const override { return flatten_ ? "flatten" : "reshape"; }
    std::string describe() const override;
    void forward(const Tensor& x, Tensor& y, const Pass& pass) override;
    void backward(const Tensor& x, const Tensor& y, const Tensor& dy, Tensor* dx,
                  bool param_grads) override;
    void tangent(const Tensor& x, const Tensor& y, const Tensor& dx, Tensor& dy) override;

  private:
    bool flatten_;
};

// Lays out the activations between consecutive convolutions of a layer list channel-blocked:
// sets blocked output on every Conv2D or ConvTranspose2D with a multiple of 16 filters whose
// output reaches another of them through ReLU, LeakyReLU and sigmoid layers only. (Not through
// dropout: its training masks follow buffer order, so a blocked layout would drop other values.)
// Values are unchanged, bit for bit: the same oneDNN kernels run on the same numbers, minus
// the layout conversions around each convolution. Every other layer output, and so the list's
// input and output, stay NCHW.
void block_conv_chains(const std::vector<std::unique_ptr<Layer>>& layers);

// Number of threads used by the layers (OpenMP for oneDNN and Eigen).
void set_threads(int threads);
int threads();

}  // namespace lm::nn
