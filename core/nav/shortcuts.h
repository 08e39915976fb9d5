// Shortcuts verified before they are trusted (docs/design.md "Planners", `graph-verified`).
// A shortcut joins two frames far apart in the tour that show the same place. Look-alike
// places (plain walls, twin rooms) match single frames as well as true revisits do, so a pair
// i–j is trusted only when the match holds over a window, in order, both ways (sequence matching,
// as SeqSLAM-style loop closure does): for most offsets q in −w..w, frame j+q is among the few
// nearest far frames of i+q and i+q among those of j+q, each within `slack` tour steps (a far
// frame counts only when nearer than the tour's own frames just past `min_gap`). The
// frames are compared as patch-normalised grey images, in which a plain wall matches nothing
// in particular, at the best of small image shifts: a revisit passes a few decimetres beside
// or behind the first visit, which moves the whole image. With a model trained with
// --temporal, the learned proximity must also say "near": ‖μi − μj‖ at most half the term's
// margin.
// Frame indices are 0-based rows in tour order.
#pragma once

#include <utility>
#include <vector>

#include "core/nav/latent_decoder.h"

namespace lm {

struct ShortcutOptions {
    int window = 6;          // w: frames i−w..i+w against j−w..j+w
    int neighbours = 2;      // a frame's matches: its nearest frames more than min_gap steps away
    int slack = 3;           // a match within this many tour steps of j+q counts for offset q
    double agreement = 0.6;  // share of the window's offsets that must match both ways
    int min_gap = 20;        // tour steps; nearer frames are the tour's own business
    int patch = 10;          // side of the normalised patches, pixels
    int pool = 0;  // feature pixel = mean of pool × pool; 0: about a twentieth of the width
    double shift_x = 0.2;   // shifts compared, as shares of the feature image's width ...
    double shift_y = 0.05;  // ... and height (rounded down): a turn and a tilt of a few degrees
    double near_latent = 0;  // > 0: also require ‖μi − μj‖ ≤ this (a temporal model's "near")
};

// One single-channel image per row, row-major height × width.
struct FeatureImages {
    MatrixRf rows;
    int width = 0, height = 0;
};

// The pooling `options.pool` asks for at this image width: itself, or for 0 the largest block
// that leaves at least 20 feature pixels across (at least 1).
int feature_pool(const ShortcutOptions& options, int width);

// Grey images (channel mean), each patch × patch block shifted to mean 0 and scaled to unit
// spread (SeqSLAM's patch normalisation), then averaged over pool × pool blocks, one row per
// frame. frames: CHW rows of width × height × channels. requires: patch >= 2, 1 <= pool <=
// width, height. ensures: width / pool × height / pool feature pixels.
FeatureImages appearance_features(const MatrixRf& frames, int width, int height, int channels,
                                  int patch, int pool = 1);

// The verified shortcuts (a < b, sorted). features: one image per frame, in tour order
// (appearance_features); a frame's distance to another is the least mean squared difference
// over the shifts the options give. latents: encoder means, one row per frame, read only when
// options.near_latent > 0. requires: sane options (checked).
std::vector<std::pair<int, int>> verified_shortcuts(const FeatureImages& features,
                                                    const MatrixRf& latents,
                                                    const ShortcutOptions& options);

}  // namespace lm
