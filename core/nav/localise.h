// Localising a view on the map: the training frame that shows the same place, for starts and
// goals the tour has not seen (`benchmark --novel`). Three ways, compared side by side:
//   latent      the nearest encoder mean (the learned representation);
//   euclidean   the nearest frame in pixels;
//   appearance  the nearest frame in small colour thumbnails (block means), allowing the view
//               a small image shift: a turn or a tilt of a few degrees moves the whole image,
//               which pixel distance punishes as if the place were different.
#pragma once

#include <string>
#include <vector>

#include "core/nav/latent_decoder.h"

namespace lm {

enum class Localiser { latent, euclidean, appearance };
Localiser parse_localiser(const std::string& name);  // throws InputError("--localise: ...")
std::string localiser_name(Localiser localiser);
std::vector<Localiser> all_localisers();

// Block means of CHW images: channels × (height / block) × (width / block) per row, rows and
// columns past the last whole block dropped. requires: 1 <= block <= width, height.
MatrixRf block_means(const MatrixRf& images, int width, int height, int channels, int block);

struct ShiftMatchOptions {
    int block = 1;    // thumbnail pixel = mean of block × block image pixels
    int shift_x = 0;  // thumbnail pixels left and right (a turn)
    int shift_y = 0;  // thumbnail pixels up and down (a tilt)
};

// The options for images of this size: thumbnails about 15 pixels wide (the largest block that
// divides both sides and leaves at least 15), shifts of a third of the width (a turn of about
// 20° at the houses' 62° field of view) and a seventh of the height.
ShiftMatchOptions shift_match_options(int width, int height);

// For every row of `views`, the row of `frames` with the least mean squared difference of
// thumbnails over the best shift (mean over the overlap; ties to the lower row). Both: CHW
// rows of width × height × channels. requires: width and height divisible by block, shifts
// smaller than the thumbnail.
std::vector<int> nearest_shifted(const MatrixRf& frames, const MatrixRf& views, int width,
                                 int height, int channels, const ShiftMatchOptions& options);

}  // namespace lm
