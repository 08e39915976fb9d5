// Third-party decoders (libpng inside OpenCV, FFmpeg, GStreamer) print their own complaints
// on stderr for a damaged file; the user should see our one line instead. While an object of
// this type lives, file descriptor 2 points to /dev/null; it is restored on destruction.
// Not thread-safe: use only around single-threaded decode calls.
#pragma once

namespace lm {

class SilencedStderr {
  public:
    SilencedStderr();
    ~SilencedStderr();
    SilencedStderr(const SilencedStderr&) = delete;
    SilencedStderr& operator=(const SilencedStderr&) = delete;

  private:
    int saved_;
};

}  // namespace lm
