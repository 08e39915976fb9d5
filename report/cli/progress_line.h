// Progress for long CLI work: a bar rewritten in place on a terminal, and one plain line
// per tenth of the work otherwise (logs stay short). Writes to stderr.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <string>

namespace lm::cli {

class ProgressLine {
  public:
    ProgressLine(std::string what, int total)
        : what_(std::move(what)), total_(total), tty_(::isatty(2)) {}
    void step(int done) {
        if (total_ <= 0) return;
        if (tty_) {
            const int width = 30, filled = width * done / total_;
            std::fprintf(stderr, "\r%s [%s%s] %d/%d", what_.c_str(),
                         std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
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
