// Progress for long CLI work: a bar rewritten in place on a terminal, and one plain line
// per tenth of the work otherwise (logs stay short). Writes to stderr.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace lm::cli {

// "[#########.....]": `done` of `total` as a bar `width` characters wide.
inline std::string bar_text(int done, int total, int width = 30) {
    const int filled = total > 0 ? width * done / total : 0;
    return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
}

// "m:ss", or "h:mm:ss" from an hour on.
inline std::string clock_text(double seconds) {
    const long s = long(std::lround(seconds > 0 ? seconds : 0.0));
    char text[32];
    if (s >= 3600)
        std::snprintf(text, sizeof(text), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    else
        std::snprintf(text, sizeof(text), "%ld:%02ld", s / 60, s % 60);
    return text;
}

class ProgressLine {
  public:
    ProgressLine(std::string what, int total)
        : what_(std::move(what)), total_(total), tty_(::isatty(2)) {}
    void step(int done) {
        if (total_ <= 0) return;
        if (tty_) {
            std::fprintf(stderr, "\r%s %s %d/%d", what_.c_str(), bar_text(done, total_).c_str(),
                         done, total_);
            if (done == total_) std::fprintf(stderr, "\n");
        } else if (done == total_ || (done * 10 / total_) != ((done - 1) * 10 / total_)) {
            std::fprintf(stderr, "%s: %d/%d\n", what_.c_str(), done, total_);
        }
        std::fflush(stderr);
    }

  private:
    std::string what_;
    int total_;
    bool tty_;
};

}  // namespace lm::cli
