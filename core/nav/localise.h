// Localising a view on the map: the training frame that shows the same place, for starts and
// goals the tour has not seen (`benchmark --novel`). Three ways, compared side by side:
//   latent      the nearest encoder mean (the learned representation);
//   euclidean   the nearest frame in pixels;
//   appearance  the nearest frame in small colour thumbnails (block means) and in grids of
//               gradient-orientation histograms, each allowing the view a small image shift:
//               a turn or a tilt of a few degrees moves the whole image, which pixel distance
//               punishes as if the place were different; the histograms add the layout of
//               edges, which a step to the side changes less than it changes colours.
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

// Histograms of gradient orientation of the grey image (the channels' mean), one per cell of
// cell × cell pixels: `bins` unsigned orientations over [0°, 180°), each pixel's central
// difference gradient voting its magnitude into its bin; every cell's histogram scaled to unit
// length (a flat cell stays zero). Laid out like a CHW image with the bins as channels:
// bins × (height / cell) × (width / cell) per row, partial cells dropped.
// requires: 1 <= cell <= width, height; bins >= 1.
MatrixRf gradient_histograms(const MatrixRf& images, int width, int height, int channels, int cell,
                             int bins);

struct ShiftMatchOptions {
    int block = 1;    // thumbnail pixel = mean of block × block image pixels
    int shift_x = 0;  // thumbnail pixels left and right (a turn)
    int shift_y = 0;  // thumbnail pixels up and down (a tilt)
    int cell = 0;     // gradient histogram cell in pixels; 0: thumbnails alone
    int bins = 9;     // orientations per histogram
    int cell_shift_x = 0, cell_shift_y = 0;  // histogram shifts, in cells
};

// The options for images of this size: thumbnails about 15 pixels wide (the largest block that
// divides both sides and leaves at least 15), shifts of a third of the width (a turn of about
// 20° at the houses' 62° field of view) and a seventh of the height; histogram cells of a
// twelfth of the width (at least 2 pixels), shifted by the same fractions in cells.
ShiftMatchOptions shift_match_options(int width, int height);

// For every row of `views`, the row of `frames` that matches it best (ties to the lower row).
// The difference of two images is the mean squared difference of their thumbnails over the
// best shift (mean over the overlap); with a cell, it adds that of their gradient histograms,
// each difference first divided by its median over the frames, so both count alike whatever
// their scales. Both: CHW rows of width × height × channels. requires: width and height
// divisible by block, shifts smaller than the thumbnail and the histogram grid.
std::vector<int> nearest_shifted(const MatrixRf& frames, const MatrixRf& views, int width,
                                 int height, int channels, const ShiftMatchOptions& options);

}  // namespace lm
