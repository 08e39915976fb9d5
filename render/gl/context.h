// An offscreen OpenGL context (OSMesa, llvmpipe), owned RAII-style. One per thread;
// `make_current` binds it with its own RGBA8 colour buffer. GL headers stay in .cpp files:
// callers that issue GL calls include <GL/gl.h> themselves.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/common/image.h"

namespace lm {

class GlContext {
  public:
    // Creates a core-profile context of at least GL 3.3 with a width x height buffer.
    // throws std::runtime_error when OSMesa cannot create one.
    GlContext(int width, int height);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    int width() const { return width_; }
    int height() const { return height_; }
    // Resizes the default framebuffer (re-binds the context).
    void resize(int width, int height);
    void make_current();
    // Reads the default framebuffer, top row first, RGBA8.
    Image8 read_pixels() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int width_ = 0, height_ = 0;
};

// Makes llvmpipe rasterise in the calling thread (LP_NUM_THREADS=0 unless the user set it).
// GlContext calls it before its first context; code that creates contexts on several threads
// calls it first, before those threads start (setenv must not race with getenv).
void rasterise_in_calling_thread();

// Resolves GL entry points (core profile functions beyond GL 1.1) through OSMesa.
// Call after a context is current; returns nullptr when absent.
void* gl_proc_address(const char* name);

}  // namespace lm
