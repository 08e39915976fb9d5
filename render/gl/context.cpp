#include "render/gl/context.h"

#include <GL/gl.h>
#include <GL/osmesa.h>

#include <stdlib.h>

#include <stdexcept>
#include <string>

namespace lm {

struct GlContext::Impl {
    OSMesaContext context = nullptr;
    std::vector<std::uint8_t> buffer;
    ~Impl() {
        if (context) OSMesaDestroyContext(context);
    }
};

// llvmpipe rasterises a context's scenes on helper threads, and Mesa's checks of whether a scene
// still uses a resource read scenes those threads may be retiring; figures draw on two threads
// at once, each with its own context. Rasterising in the calling thread takes that concurrency
// out of Mesa and gives the same pixels.
void rasterise_in_calling_thread() {
    static const bool set = [] { return ::setenv("LP_NUM_THREADS", "0", 0) == 0; }();
    (void)set;
}

GlContext::GlContext(int width, int height) : impl_(std::make_unique<Impl>()) {
    rasterise_in_calling_thread();
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              8,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    impl_->context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!impl_->context) throw std::runtime_error("OSMesa: cannot create a GL 3.3 core context");
    resize(width, height);
}

GlContext::~GlContext() = default;

void GlContext::resize(int width, int height) {
    width_ = width;
    height_ = height;
    impl_->buffer.assign(size_t(width) * height * 4, 0);
    make_current();
}

void GlContext::make_current() {
    if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_))
        throw std::runtime_error("OSMesa: cannot make the context current");
    // OSMesa's default is bottom row first; we want top row first in the buffer.
    OSMesaPixelStore(OSMESA_Y_UP, 0);
}

Image8 GlContext::read_pixels() const {
    glFinish();
    Image8 out(width_, height_, 4);
    out.data = impl_->buffer;
    return out;
}

void* gl_proc_address(const char* name) {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

}  // namespace lm
